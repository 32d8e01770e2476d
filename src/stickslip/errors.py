"""Exceptions raised for user mistakes and failed simulations.

Every message is one line: the CLI prints it as ``stickslip: error: <message>`` and exits 2.
"""


class StickslipError(Exception):
    """Base class of every error stickslip raises on purpose."""


class ConfigError(StickslipError, ValueError):
    """A value, name or file given by the user is not acceptable."""


class UnitError(ConfigError):
    """A quantity string does not parse or has the wrong dimension."""


class UnknownNameError(ConfigError):
    """A preset, signal, friction law, material, ... name that does not exist."""


class FileFormatError(ConfigError):
    """A file is missing, unreadable or not what it claims to be."""


class AmplifierLimitError(ConfigError):
    """A drive the amplifier cannot follow (current limit into the piezo capacitance)."""


class OutputExistsError(ConfigError):
    """An output path exists and overwriting was not asked for."""


class ResourceLimitError(ConfigError):
    """A run, grid, mesh or file read would exceed a memory/time limit (raised before allocating)."""


class OutputBusyError(ConfigError):
    """Another process holds the lock of an output file or store."""


class SimulationError(StickslipError, RuntimeError):
    """A simulation could not produce a finite, trustworthy result."""


def unknown_name(kind: str, name: str, known) -> UnknownNameError:
    """Build the error for an unknown ``kind`` called ``name``, listing the known ones."""
    return UnknownNameError(f"unknown {kind} {name!r}; known: {', '.join(sorted(known))}")


class SpecificationError(ConfigError):
    """A design specification no catalogue actuator can meet (names the limiting milestone)."""


class SchedulerError(ConfigError):
    """A Dask scheduler address that is malformed or where no scheduler answers in time."""
