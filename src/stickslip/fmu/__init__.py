"""The motor as an FMI 2.0 co-simulation FMU (``stickslip fmu export``, ``docs/fmu.md``).

:mod:`.runner` advances the motor to the importer's communication points on the kernel's own
steps; :mod:`.slave` is the FMI face of it (pythonfmu); :func:`export_fmu` builds the ``.fmu``.
"""

from .runner import COMMANDS, OUTPUTS, CoSimulation, with_force_input

__all__ = ["COMMANDS", "OUTPUTS", "CoSimulation", "export_fmu", "with_force_input"]


def __getattr__(name):  # the exporter needs pythonfmu (the `fmu` extra): imported on use
    if name == "export_fmu":
        from .export import export_fmu

        return export_fmu
    raise AttributeError(name)
