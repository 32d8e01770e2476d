"""Resource guards: a run, grid, mesh or file read is sized from its inputs and refused, before
anything is allocated, when it would exceed a limit. Each limit is an environment variable, so a
user with a bigger machine raises it instead of meeting a MemoryError or a hang.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

from .errors import ConfigError, ResourceLimitError


@dataclass(frozen=True)
class Limit:
    """A size limit: ``default`` of ``what``, raised or lowered by the environment ``variable``."""

    variable: str  # environment variable that overrides the default
    default: float
    what: str  # what is counted, for the message

    @property
    def value(self) -> float:
        """The limit in force: the environment variable when set (a number > 0), else the default."""
        text = os.environ.get(self.variable)
        if text is None or not text.strip():
            return self.default
        try:
            number = float(text)
        except ValueError:
            raise ConfigError(f"{self.variable}: expected a number, got {text!r}") from None
        if not number > 0:
            raise ConfigError(f"{self.variable}: must be > 0, got {text!r}")
        return number


# Time steps of one simulated run (periods × steps per period): each step keeps ~20 float64
# values of state, forces and outputs, so the default is about 1.6 GB.
STEPS = Limit("STICKSLIP_MAX_STEPS", 1e7, "time steps")
# Points of one frequency/voltage/force grid given on the command line.
GRID_POINTS = Limit("STICKSLIP_MAX_GRID", 1e6, "grid points")
# Cases of a sweep (frequencies × voltages × directions).
CASES = Limit("STICKSLIP_MAX_CASES", 1e5, "cases")
# Degrees of freedom of an embedded FEM mesh (sparse eigenproblem).
FEM_DOFS = Limit("STICKSLIP_MAX_DOFS", 3e5, "degrees of freedom")
# Bytes of one input file read whole (motor files, modes, decks, result files, logs).
FILE_BYTES = Limit("STICKSLIP_MAX_FILE_BYTES", 256e6, "bytes")


def guard(limit: Limit, count: float, name: str) -> None:
    """Refuse ``count`` (of ``limit.what``) for the input ``name`` when it exceeds the limit."""
    maximum = limit.value
    if not count <= maximum:
        raise ResourceLimitError(
            f"{name}: needs {count:.3g} {limit.what}, over the limit of {maximum:.3g}; "
            f"reduce it or set {limit.variable} to raise the limit")


# Physical ranges of the motor's fields (SI). assumption: generous bounds around every motor of
# the thesis (Table 5.1, §2.2: sub-gram masses, 1e5-1e6 N/m, 0.1-10 µF, 150 V, a few N of
# preload) by many decades; outside them the model's time scales leave what a run can resolve
# (σ2 = 1e300 gave a 2.8e286 Hz free oscillation) and the value is a typing mistake.
PHYSICAL_RANGES = {
    "mass": (1e-9, 1e4, "kg"),
    "stiffness": (1e-3, 1e13, "N/m"),
    "damping": (0.0, 1e7, "N*s/m"),
    "force": (1e-6, 1e5, "N"),
    "stroke": (1e-10, 1.0, "m"),
    "capacitance": (1e-13, 1.0, "F"),
    "voltage": (1e-3, 1e5, "V"),
    "current": (1e-9, 1e4, "A"),
    # Contact geometry (assumption: pins of µm (AFM-tip scale) to metres of radius, and moduli
    # of soft polymers to diamond, Table 3.2's 14-114 GPa well inside).
    "contact_dimension": (1e-6, 10.0, "m"),
    "modulus": (1e5, 1e13, "Pa"),
}


def in_physical_range(value, name: str, kind: str, allow_infinite: bool = False) -> float:
    """``value`` checked against :data:`PHYSICAL_RANGES` [kind] (``allow_infinite``: +inf too,
    for a rigid ground or an ideal amplifier); a one-line ConfigError naming ``name``."""
    from .units import bounded

    low, high, unit = PHYSICAL_RANGES[kind]
    if allow_infinite and value == float("inf"):
        return value
    return bounded(value, name, low, high, unit)
