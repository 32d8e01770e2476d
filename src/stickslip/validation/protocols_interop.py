"""Protocols and interop: continuation without restart, sampled waveforms, linear models."""

from __future__ import annotations

import numpy as np

from ..config import load_preset
from ..experiments.frf import frequency_response
from ..protocols import Protocol, Step, run_protocol
from ..signals import TabulatedSignal, make_signal
from ..simulate import simulate
from . import check


@check("protocol-continuation", quantity="SPA35XS: largest |x_MM| difference between a 2×10-"
       "period protocol and one 20-period run, over the stroke", source="closed form: a "
       "continued run is the same run (kernel state carried over)", reference=0.0, unit="",
       abs_tol=1e-9)
def _():
    motor = load_preset("SPA35XS")
    joined = run_protocol(motor, Protocol([Step.drive(10), Step.drive(10)]))
    single = simulate(motor, periods=20).dataset
    x, y = joined["moving_displacement"].values, single["moving_displacement"].values
    return float(np.max(np.abs(x - y)) / np.max(np.abs(y)))


@check("tabulated-sawtooth", quantity="SPA35XS mean speed: sawtooth sampled at its corners "
       "over the analytic sawtooth − 1", source="closed form: a piecewise-linear waveform "
       "sampled at its corners is the same waveform", reference=0.0, unit="", abs_tol=1e-9)
def _():
    motor = load_preset("SPA35XS")
    a, b = 1 / 2000, 0.5e-3
    sawtooth = make_signal("sawtooth", frequency=2000, amplitude=150, dead_time=b)
    table = TabulatedSignal(times=(0, 0.9 * a, a, a + b), voltages=(0, 150, 0, 0))
    speeds = [simulate(motor.with_drive(s), periods=4, step=1e-6).metrics()["mean_speed"]
              for s in (table, sawtooth)]
    return speeds[0] / speeds[1] - 1


_SPA35XS = load_preset("SPA35XS").actuator


@check("linear-model-dc-gain", quantity="SPA35XS stuck moving-mass displacement per volt at "
       "DC, −C A⁻¹ B of the scipy.signal model", source="Eq.1.6: free stroke / max voltage",
       reference=_SPA35XS.free_stroke / _SPA35XS.max_voltage, unit="m/V", rel_tol=1e-9)
def _():
    system = load_preset("SPA35XS").linear_model("scipy")
    row = system.output_names.index("moving_displacement")
    return float(-(system.C @ np.linalg.solve(system.A, system.B))[row, 0])


@check("linear-model-vs-frf", quantity="SPA35XS: largest relative difference of |v/V| between "
       "the python-control model and stickslip frf, 10 Hz–20 kHz", source="the same "
       "linearisation (Fig.5.7) through another library", reference=0.0, unit="", abs_tol=1e-9,
       quick=False)
def _():
    import control

    motor = load_preset("SPA35XS")
    frequency = np.geomspace(10, 20e3, 200)
    model = motor.linear_model()
    response = control.frequency_response(model, 2 * np.pi * frequency)
    velocity = response.magnitude[model.output_labels.index("oscillating_velocity"), 0]
    reference = np.abs(frequency_response(motor, frequency, "oscillating_velocity"))
    return float(np.max(np.abs(velocity - reference) / reference))
