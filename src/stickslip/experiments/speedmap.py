"""Speed map over actuation frequency × voltage, both directions (Fig.2.8, 2.10; §2.2.3).

Every point is a steady-state run (batch kernel, parallel, resumable through the sweep engine).
From the map: the voltage threshold per frequency (§2.2.3.2), the resonance region (the pattern
frequency inside the half-power band of a stuck mode) and the partial-slip region (the inertial
force of the moving mass in the slow phase above static friction, Fig.2.7 c/d), and the
asymmetry between directions (§2.2.3.3).
"""

from __future__ import annotations

import functools
import hashlib
from typing import TYPE_CHECKING

import numpy as np

from .. import metrics
from ..compile import linear_part, stuck_contact_force, stuck_system
from ..errors import AmplifierLimitError, ConfigError, unknown_name
from ..limits import CASES, guard
from ..motor import Motor
from ..signals import signal_from_dict
from .batch import steady_speeds
from .steady import steady_continuation, steady_walk
from .sweep import run_cases

if TYPE_CHECKING:
    import xarray as xr

MOVING_FRACTION = 0.05  # a point "moves" above this fraction of the frequency's largest speed


def drive_at(motor: Motor, frequency: float, voltage: float, direction: int,
             dead_time: float | None = None) -> Motor:
    """The motor with its own signal shape at another frequency, voltage, direction."""
    settings = motor.drive.to_dict()
    settings.update(frequency=frequency, amplitude=voltage, direction=direction)
    if dead_time is not None:
        settings["dead_time"] = dead_time
    return motor.with_drive(signal_from_dict(settings))


STEADY_METHODS = ("continuation", "brute-force", "shooting")


def _evaluate(motor: Motor, dead_time, cases: list[dict], method: str = "brute-force") -> list[dict]:
    motors = [drive_at(motor, c["frequency"], c["voltage"], c["direction"], dead_time)
              for c in cases]
    # Continuation and shooting walk the chunk's cases in order (voltage fastest): each starts
    # from its neighbour's orbit (experiments.steady).
    solve = {"continuation": steady_continuation, "shooting": steady_walk,
             "brute-force": steady_speeds}[method]
    return [{"mean_speed": r.mean_speed, "step_size": r.step_size, "steady": r.steady,
             "status": r.status} for r in solve(motors)]


def motor_fingerprint(motor: Motor) -> str:
    """Identity of a motor description (its full repr), for resumable stores."""
    return hashlib.sha1(repr(motor).encode()).hexdigest()


def speed_map(motor: Motor, frequencies, voltages, directions=(1, -1), dead_time=None,
              store=None, workers=None, progress: bool = True,
              restart_other: bool = False, sink=None,
              method: str = "continuation") -> xr.Dataset:
    """Mean steady speed over (direction, frequency, voltage) and what follows from it.

    ``store``: resumable record of finished points; one of another map is an error, or
    restarted with ``restart_other``. ``sink``: receives the points as they finish
    (:func:`stickslip.experiments.zarrgrid.speed_map_grid`, a zarr store written meanwhile).
    ``method``: how each point reaches its steady state, ``"continuation"`` (default: each
    point runs on from its neighbour's periodic state along the voltages, scaled to its
    voltage, one pattern at a time until the step per pattern has converged to 1e-4;
    :func:`stickslip.experiments.steady.steady_continuation`), ``"brute-force"`` (settle from
    rest for five decay times of the slowest stuck mode, all points of a chunk in one
    batch-kernel call: near the voltage threshold it is still settling) or ``"shooting"``
    (Newton on the one-pattern map, each point from its neighbour's orbit;
    :mod:`stickslip.experiments.steady`)."""
    if method not in STEADY_METHODS:
        raise unknown_name("method", str(method), STEADY_METHODS)
    frequencies = np.asarray(frequencies, dtype=float)
    voltages = np.asarray(voltages, dtype=float)
    directions = [int(d) for d in directions]
    guard(CASES, len(directions) * frequencies.size * voltages.size,
          f"speed map of {frequencies.size} frequencies × {voltages.size} voltages × "
          f"{len(directions)} directions")
    cases = [{"frequency": float(f), "voltage": float(v), "direction": d}
             for d in directions for f in frequencies for v in voltages]
    spec = {"experiment": "speed_map", "motor": motor_fingerprint(motor),
            "frequencies": frequencies.tolist(), "voltages": voltages.tolist(),
            "directions": directions, "dead_time": dead_time}
    if method != "brute-force":  # a store of the other method is another map
        spec["method"] = method
    # One chunk per (direction, frequency) row of voltages: the row shares its signal's set-up
    # and a shooting walk along it; enough chunks remain to balance the workers. Continuation
    # builds each point on the one before: chunks of whole rows (the same numbers however the
    # sweep is cut into tasks, resumed or spread over a cluster).
    chunk = int(min(max(8, voltages.size), 128))
    multiple = 1
    if method == "continuation":
        multiple = int(voltages.size)
        chunk = multiple * max(1, -(-8 // multiple))
    results = run_cases(functools.partial(_evaluate, motor, dead_time, method=method), cases,
                        store=store, spec=spec, workers=workers, progress=progress,
                        description="speed map", restart_other=restart_other, chunk_size=chunk,
                        sink=sink, chunk_multiple=multiple)
    shape = (len(directions), frequencies.size, voltages.size)
    speed = np.array([r["mean_speed"] for r in results], dtype=float).reshape(shape)
    step = np.array([r["step_size"] for r in results], dtype=float).reshape(shape)
    steady = np.array([r["steady"] for r in results], dtype=bool).reshape(shape)
    limited = np.array([r["status"] == "amplifier" for r in results]).reshape(shape)
    if limited.all():  # a map of NaN only: refuse it rather than write it
        raise AmplifierLimitError(
            f"{motor.name}: every point of the map is beyond the amplifier's current limit "
            f"({motor.amplifier.current_limit:.3g} A into "
            f"{motor.actuator.capacitance * 1e6:.3g} µF); lower the frequencies or voltages or "
            f"lengthen the dead time")
    if not np.isfinite(speed).any():  # no point could be simulated: say why, write nothing
        reason = next(r["status"] for r in results if r["status"] not in ("ok", "amplifier"))
        raise ConfigError(f"{motor.name}: no point of the map could be simulated; {reason}")
    import xarray as xr  # here: the sweep's worker processes, which import this module, need none

    from ..mechanisms import with_coordinate_speed

    dims = ("direction", "frequency", "voltage")
    dataset = xr.Dataset(
        {
            "mean_speed": (dims, speed, {"units": "m/s", "long_name": "steady mean speed"}),
            "step_size": (dims, step, {"units": "m", "long_name": "step per period"}),
            "steady": (dims, steady),
            "amplifier_limited": (dims, limited,
                                  {"long_name": "the amplifier cannot follow this drive"}),
            "threshold_voltage": (("direction", "frequency"),
                                  threshold_voltages(speed, voltages), {"units": "V"}),
            "resonance_region": (("frequency",), resonance_region(motor, frequencies)),
            "partial_slip": (("frequency", "voltage"),
                             partial_slip_region(motor, frequencies, voltages, dead_time)),
        },
        coords={"direction": directions, "frequency": ("frequency", frequencies, {"units": "Hz"}),
                "voltage": ("voltage", voltages, {"units": "V"})},
        attrs={"motor": motor.name, "signal": motor.drive.name,
               "dead_time": motor.drive.dead_time if dead_time is None else dead_time,
               "stuck_modes": stuck_mode_frequencies(motor).tolist()},
    )
    with_coordinate_speed(dataset, motor)  # rad/s, output m/s: the mechanism's coordinate
    if set(directions) == {1, -1}:
        forward = dataset["mean_speed"].sel(direction=1).values
        backward = dataset["mean_speed"].sel(direction=-1).values
        dataset["asymmetry"] = (("frequency", "voltage"),
                                np.vectorize(metrics.asymmetry)(forward, backward))
    return dataset


def threshold_voltages(speed: np.ndarray, voltages: np.ndarray) -> np.ndarray:
    """Lowest voltage at which the motor moves, per (direction, frequency) [V] (§2.2.3.2).

    "Moves" is |speed| above MOVING_FRACTION of that frequency's largest |speed|; the crossing is
    interpolated linearly. NaN where the motor never moves or already moves at the lowest voltage.
    """
    magnitude = np.abs(speed)
    out = np.full(speed.shape[:2], np.nan)
    for d in range(speed.shape[0]):
        for f in range(speed.shape[1]):
            row = magnitude[d, f]
            top = np.nanmax(row) if np.any(np.isfinite(row)) else np.nan
            if not top > 0:
                continue
            level = MOVING_FRACTION * top
            above = np.nonzero(row > level)[0]
            if above.size == 0 or above[0] == 0:
                continue
            i = above[0]
            out[d, f] = np.interp(level, [row[i - 1], row[i]], [voltages[i - 1], voltages[i]])
    return out


def stuck_mode_frequencies(motor: Motor) -> np.ndarray:
    """Frequencies |λ|/2π [Hz] of the oscillatory modes with the contact stuck, ascending."""
    poles = np.linalg.eigvals(stuck_system(motor, linear_part(motor)))
    return np.sort(np.abs(poles[poles.imag > 0])) / (2 * np.pi)


def resonance_region(motor: Motor, frequencies) -> np.ndarray:
    """Pattern frequencies inside the half-power band f_m (1 ± 1/2Q) of a stuck mode."""
    poles = np.linalg.eigvals(stuck_system(motor, linear_part(motor)))
    poles = poles[poles.imag > 0]
    natural = np.abs(poles) / (2 * np.pi)
    quality = np.abs(poles) / (2 * np.maximum(-poles.real, 1e-30))
    f = np.asarray(frequencies, dtype=float)[:, None]
    inside = np.abs(f - natural[None, :]) <= natural[None, :] / (2 * quality[None, :])
    return inside.any(axis=1)


PARTIAL_SLIP_HARMONICS = 200


def partial_slip_region(motor: Motor, frequencies, voltages, dead_time=None) -> np.ndarray:
    """Where the moving mass cannot stay stuck through the slow phase (Fig.2.7 c/d).

    With the contact stuck the motor is linear: the friction force the contact must transmit is
    the drive's Fourier series (Eq.6.8) through the stuck system's response from piezo force to
    contact force, resonances included. Partial slip is where that force exceeds μs·F_N in the
    second half of the slow phase: there the free oscillation left by the previous fast phase
    has died out at low frequency, so what remains is the stick phase's own demand (the last
    5 % is left out, where the truncated series rings before the drop).
    """
    part = linear_part(motor)
    A = stuck_system(motor, part)
    force_row = stuck_contact_force(motor, part)
    limit = motor.contact.friction.static_coefficient * motor.contact.normal_force
    n = np.arange(1, PARTIAL_SLIP_HARMONICS + 1)
    identity = np.eye(A.shape[0])
    region = np.zeros((len(frequencies), len(voltages)), dtype=bool)
    for i, f in enumerate(frequencies):
        signal = drive_at(motor, f, 1.0, 1, dead_time).drive
        _, a_n, b_n = signal.fourier(PARTIAL_SLIP_HARMONICS)
        omega = 2 * np.pi * n / signal.period
        response = np.array([force_row @ np.linalg.solve(1j * w * identity - A, part.B_piezo)
                             for w in omega]) * motor.actuator.force_factor
        slow = signal.slow_phase_fraction * signal.pattern_duration
        t = np.linspace(0.5 * slow, 0.95 * slow, 400)
        phasors = (a_n - 1j * b_n) * response  # V(t) = Σ Re((a_n - j b_n) e^{jnωt})
        force = np.real(phasors[None, :] * np.exp(1j * np.outer(t, omega))).sum(axis=1)
        region[i] = np.max(np.abs(force)) * np.asarray(voltages) > limit
    return region


def plot_speed_map(dataset: xr.Dataset, path) -> None:
    """Heatmap of the mean speed per direction with the threshold voltage (Fig.2.10)."""
    from ..plotting import _pyplot, finish

    from ..mechanisms import coordinate_from_attributes

    plt = _pyplot()
    coordinate = coordinate_from_attributes(dataset.attrs)  # mm/s, mrad/s, output µm/s
    directions = dataset["direction"].values
    figure, axes = plt.subplots(1, len(directions), figsize=(6 * len(directions), 4.5),
                                squeeze=False)
    f = dataset["frequency"].values
    v = dataset["voltage"].values
    for axis, direction in zip(axes[0], directions):
        speed = dataset["mean_speed"].sel(direction=direction).values.T * coordinate.speed_factor
        mesh = axis.pcolormesh(f, v, speed, shading="auto", cmap="viridis")
        figure.colorbar(mesh, ax=axis, label=coordinate.speed_label("mean"))
        axis.plot(f, dataset["threshold_voltage"].sel(direction=direction).values, "w--",
                  label="voltage threshold")
        for mode in dataset.attrs["stuck_modes"]:
            if f.min() <= mode <= f.max():
                axis.axvline(mode, color="r", lw=0.8)
        axis.set_xlabel("frequency [Hz]")
        axis.set_ylabel("voltage [V]")
        axis.set_title(f"{dataset.attrs['motor']}, direction {direction:+d}")
        axis.legend(loc="lower right", fontsize=8)
    return finish(figure, path)


def plot_speed_curves(dataset: xr.Dataset, path, voltages=None) -> None:
    """Speed against frequency at a few voltages, both directions (Fig.2.8)."""
    from ..plotting import _pyplot, finish

    from ..mechanisms import coordinate_from_attributes

    plt = _pyplot()
    coordinate = coordinate_from_attributes(dataset.attrs)
    all_voltages = dataset["voltage"].values
    chosen = all_voltages[np.linspace(0, all_voltages.size - 1, min(4, all_voltages.size)).astype(int)] \
        if voltages is None else np.asarray(voltages)
    figure, axis = plt.subplots(figsize=(7, 4.5))
    for direction, style in zip(dataset["direction"].values, ("-", "--")):
        for voltage in chosen:
            speed = dataset["mean_speed"].sel(direction=direction, voltage=voltage,
                                              method="nearest")
            axis.plot(dataset["frequency"].values,
                      np.abs(speed.values) * coordinate.speed_factor, style,
                      label=f"{voltage:.0f} V, direction {direction:+d}")
    axis.set_xlabel("frequency [Hz]")
    axis.set_ylabel(f"|{coordinate.speed_label('mean')}|")
    axis.grid(alpha=0.3)
    axis.legend(fontsize=8)
    return finish(figure, path)
