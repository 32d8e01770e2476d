"""The FMU of a motor (``stickslip fmu export``): the co-simulation runs the kernel's own steps.

A communication step off the kernel's grid must not change the trajectory (the FMU runs each
kernel step to its end and interpolates inside it), and the exported FMU simulated by FMPy
must give ``stickslip simulate``'s trajectory (issue 16: 1e-6 relative on the slider position).
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from ..config import load_preset
from ..fmu import CoSimulation
from ..simulate import simulate
from . import check


def _deviation(times, values, dataset) -> float:
    """Largest |FMU − direct| slider position over the run, relative to its largest |x_MM|."""
    reference = np.interp(times, dataset["time"].values, dataset["moving_displacement"].values)
    return float(np.max(np.abs(np.asarray(values) - reference)) / np.max(np.abs(reference)))


@check("fmu-cosimulation-off-grid-step", quantity="SPA35XS: largest slider-position difference "
       "between the FMU's stepper at a communication step of 1/7.3 period and stickslip "
       "simulate, 5 periods, relative to the stroke", source="closed form: the FMU keeps the "
       "kernel's steps whatever the communication step (issue 16)", reference=0.0, unit="",
       abs_tol=1e-9)
def _():
    motor = load_preset("SPA35XS")
    period = motor.drive.period
    times = np.arange(1, int(5 * 7.3) + 1) * (period / 7.3)
    co = CoSimulation(motor)
    positions = [co.advance(float(t))["slider_position"] for t in times]
    return _deviation(times, positions, simulate(motor, 5).dataset)


@check("fmu-fmpy-bare-simulation", quantity="SPA35XS FMU simulated by FMPy with its inputs at "
       "their defaults for 0.01 s: largest slider-position difference from stickslip simulate "
       "(10 periods), relative to the stroke", source="issue 16 acceptance: 1e-6 relative",
       reference=0.0, unit="", abs_tol=1e-6, quick=False)
def _():
    import fmpy

    from ..fmu import export_fmu

    motor = load_preset("SPA35XS")
    with tempfile.TemporaryDirectory() as folder:
        path = export_fmu(motor, Path(folder) / "SPA35XS.fmu")
        result = fmpy.simulate_fmu(str(path), stop_time=0.01)
    return _deviation(result["time"], result["slider_position"], simulate(motor, 10).dataset)
