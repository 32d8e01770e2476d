"""The model side of each target kind, through the project's own experiments.

* ``speed``, ``step``, ``speed_map``: steady state of the batch kernel
  (:func:`stickslip.experiments.batch.steady_speeds`, all such targets of one motor in one call);
* ``no_load_speed``, ``blocked_force``: the hanging-mode load curve
  (:func:`stickslip.experiments.loadcurve.load_curve`), magnitudes;
* ``resonance``: the n-th peak of the stuck FRF (:func:`stickslip.experiments.frf.frf`);
* ``antiresonance``, ``resonance_admittance``: extrema of the BVD admittance
  (:func:`stickslip.electrical.bvd_from_motor`), or with ``lossless`` Eq.1.10's f_r, f_a;
* ``free_oscillation``: the loudest stuck mode (:func:`stickslip.compile.free_oscillation`);
* ``threshold_voltage``: a voltage sweep at the target's frequency and
  :func:`stickslip.experiments.speedmap.threshold_voltages`;
* ``curve``: :func:`stickslip.simulate` from rest, interpolated at the measured times.
"""

from __future__ import annotations

import math

import numpy as np

from ..compile import free_oscillation, linear_part
from ..motor import Motor
from ..signals import Signal, signal_from_dict
from .targets import Target

THRESHOLD_VOLTAGES = 40  # points of the voltage sweep of a threshold target
FRF_POINTS = 4000  # log-spaced points of the FRF searched for resonances
FRF_SPAN = (0.05, 3.0)  # FRF from / to this share of the lowest / highest stuck mode


def target_drive(motor: Motor, target: Target, frequency: float | None = None,
                 voltage: float | None = None, direction: int | None = None) -> Signal:
    """The motor's drive with the target's signal, frequency, voltage, dead time, direction."""
    drive = motor.drive
    if isinstance(target.signal, Signal):
        settings = target.signal.to_dict()
    elif target.signal is not None and target.signal != drive.name:
        settings = {"type": target.signal, "frequency": drive.frequency,
                    "amplitude": drive.amplitude, "dead_time": drive.dead_time if
                    target.dead_time is None else target.dead_time}
    else:
        settings = drive.to_dict()
    for key, value in (("frequency", frequency or target.frequency),
                       ("amplitude", voltage or target.voltage),
                       ("dead_time", target.dead_time)):
        if value is not None:
            settings[key] = value
    sign = direction if direction is not None else target.direction
    if sign is not None:
        settings["direction"] = int(sign)
    return signal_from_dict(settings)


def _speed_motors(motor: Motor, target: Target) -> list[Motor]:
    """Motors whose steady state a speed-like target needs."""
    if target.kind == "speed_map":
        table = target.table
        directions = table.get("direction", np.ones(table["speed"].size))
        return [motor.with_drive(target_drive(motor, target, f, v, int(d)))
                for f, v, d in zip(table["frequency"], table["voltage"], directions)]
    if target.kind == "threshold_voltage":
        top = motor.actuator.max_voltage
        return [motor.with_drive(target_drive(motor, target, voltage=v))
                for v in np.linspace(top / THRESHOLD_VOLTAGES, top, THRESHOLD_VOLTAGES)]
    return [motor.with_drive(target_drive(motor, target))]


STEADY_KINDS = ("speed", "step", "speed_map", "threshold_voltage")


def evaluate(motor: Motor, targets) -> list[np.ndarray]:
    """Model values of every target (SI), each as an array shaped like ``target.measured``.

    A failed run (a SimulationError, an amplifier that cannot follow, a parameter set the model
    refuses) raises: the caller records it.
    """
    from ..experiments.batch import steady_speeds

    steady = [t for t in targets if t.kind in STEADY_KINDS]
    batches = [_speed_motors(motor, t) for t in steady]
    flat = steady_speeds([m for batch in batches for m in batch]) if steady else []
    results, position = {}, 0
    for target, batch in zip(steady, batches):
        results[id(target)] = _steady_value(target, flat[position:position + len(batch)], batch)
        position += len(batch)
    return [results[id(t)] if id(t) in results else _value(motor, t) for t in targets]


def _steady_value(target: Target, speeds, motors) -> np.ndarray:
    from ..errors import SimulationError
    from ..experiments.speedmap import threshold_voltages

    failed = [s.status for s in speeds if s.status != "ok"]
    if failed and target.kind != "threshold_voltage":
        raise SimulationError(f"{target.label}: steady run failed ({failed[0]})")
    if target.kind == "step":
        return np.array([speeds[0].step_size])
    if target.kind == "threshold_voltage":
        voltages = np.array([m.drive.amplitude for m in motors])
        speed = np.array([s.mean_speed for s in speeds])[None, None, :]
        threshold = float(threshold_voltages(speed, voltages)[0, 0])
        if not math.isfinite(threshold):
            raise SimulationError(f"{target.label}: no voltage threshold in 0..{voltages[-1]:g} V")
        return np.array([threshold])
    return np.array([s.mean_speed for s in speeds])


def _value(motor: Motor, target: Target) -> np.ndarray:
    kind = target.kind
    if kind in ("no_load_speed", "blocked_force"):
        from ..experiments.loadcurve import load_curve

        curve = load_curve(motor.with_drive(target_drive(motor, target)))
        return np.array([curve.no_load_speed if kind == "no_load_speed" else curve.blocked_force])
    if kind == "resonance":
        return np.array([resonance(motor, target.mode)])
    if kind in ("antiresonance", "resonance_admittance"):
        from ..electrical import bvd_from_motor

        bvd = bvd_from_motor(motor)
        f_r, f_a = ((bvd.resonance_frequency, bvd.antiresonance_frequency) if target.lossless
                    else bvd.admittance_extrema())  # Eq.1.10, or the measured peak and dip
        return np.array([f_a if kind == "antiresonance" else f_r])
    if kind == "free_oscillation":
        return np.array([free_oscillation(motor, linear_part(motor))])
    if kind == "curve":
        return curve_values(motor, target)
    raise AssertionError(kind)  # every kind of KINDS is handled above


def resonance(motor: Motor, mode: int) -> float:
    """The ``mode``-th peak [Hz] of the stuck FRF (velocity per volt, Fig.5.7)."""
    from ..errors import SimulationError
    from ..experiments.frf import frf
    from ..experiments.speedmap import stuck_mode_frequencies

    modes = stuck_mode_frequencies(motor)
    grid = np.geomspace(FRF_SPAN[0] * modes.min(), FRF_SPAN[1] * modes.max(), FRF_POINTS)
    peaks = frf(motor, grid).attrs["resonances"]
    if peaks.size < mode:
        raise SimulationError(f"{motor.name}: the FRF has {peaks.size} resonances, mode {mode} "
                              f"asked")
    return float(peaks[mode - 1])


def curve_simulation(motor: Motor, target: Target):
    """The run behind a curve target: from rest, long enough to cover the measured times."""
    from ..simulate import simulate

    driven = motor.with_drive(target_drive(motor, target))
    periods = max(1, math.ceil(float(target.table["time"][-1]) / driven.drive.period
                               * (1 + 1e-9)))
    return simulate(driven, periods).dataset


def curve_values(motor: Motor, target: Target) -> np.ndarray:
    """The model's curve columns at the target's sample times, concatenated."""
    dataset = curve_simulation(motor, target)
    time = dataset["time"].values
    return np.concatenate([np.interp(target.table["time"], time, dataset[c].values)
                           for c in target.curve_columns])
