"""Experiments: functions of (motor, parameters) -> results. They call the simulator, never the
kernel's internals; sweeps go through :mod:`stickslip.experiments.sweep`.

The main function of each experiment is importable from here (``from stickslip.experiments
import load_capacity``); the modules load on first use, so importing the package stays cheap.
The frequency response ``frf`` is ``stickslip.experiments.frf.frf``: its module has the name.
"""

from __future__ import annotations

import importlib

# Exported name -> the module of this package that defines it.
_EXPORTS = {
    "steady_speeds": "batch",
    "compare_signals": "compare", "plot_tradeoff": "compare", "plot_signal_spectra": "compare",
    "headline_numbers": "datasheet", "write_datasheet": "datasheet",
    "frequency_response": "frf", "linear_model": "frf",
    "static_displacement_per_volt": "frf", "resonance_peaks": "frf", "plot_frf": "frf",
    "impact_study": "impact",
    "load_curve": "loadcurve", "load_curves": "loadcurve", "load_capacity": "loadcurve",
    "spring_independence": "loadcurve", "plot_load_curves": "loadcurve",
    "optimise_signals": "optimise", "evaluate_signal": "optimise", "plot_front": "optimise",
    "scan": "scanning", "amplitude_limit": "scanning", "frequency_limit": "scanning",
    "inertial_frequency_limit": "scanning",
    "speed_map": "speedmap", "threshold_voltages": "speedmap", "resonance_region": "speedmap",
    "partial_slip_region": "speedmap", "plot_speed_map": "speedmap",
    "plot_speed_curves": "speedmap",
    "periodic_orbit": "steady", "steady_walk": "steady", "steady_continuation": "steady",
    "run_cases": "sweep",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    if name not in _EXPORTS:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{_EXPORTS[name]}"), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
