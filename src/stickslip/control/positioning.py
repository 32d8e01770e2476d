"""Closed-loop positioning: coarse stepping, then the scanning mode to the sensor resolution.

Inertia motors position in two modes (§2.2.5): stepping covers the distance a step at a time
(coarse, the step size sets the error), then the scanning mode moves the moving mass stuck to the
oscillating mass with the applied voltage (fine, the resolution is the electronics' and the
sensor's). :class:`PositioningController` does both:

1. **stepping** while the error is beyond what the scanning range can take from the applied
   voltage: a burst of N patterns towards the target, N from the step size learnt in that
   direction (the first burst is a short probe), aiming short of the target by a margin so that
   an overshoot stays within the scanning range (an overshoot beyond it steps back);
2. **scanning**: the voltage that closes the error through the stuck motor's static
   displacement per volt (``experiments.frf.static_displacement_per_volt``), corrected by a
   secant estimate of the gain after each move (integral action on the measured error); a ramp
   slow enough for the moving mass to stay stuck (m·a ≤ a fraction of the static friction left
   by the load) and a hold of several decay times of the slowest stuck mode;
3. **settled** when ``settle_readings`` successive readings are within ``tolerance`` (default
   the sensor resolution).

The summary reports ``final_error`` [m] (true position − target), ``resolution`` [m],
``time_to_target`` [s] (simulated time when settled), ``patterns`` stepped, ``actions``,
``scan_voltage`` [V] held at the end, and ``converged``.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ConfigError, SimulationError
from ..limits import PHYSICAL_RANGES
from ..units import positive, real
from .loop import Scanning, Stepping, Wait

RAMP_ACCELERATION_SHARE = 0.1  # the ramp's peak acceleration uses this share of the friction
MIN_RAMP = 0.5e-3  # [s]
SETTLE_DECAYS = 5.0  # hold for this many decay times of the slowest stuck mode
MAX_HOLD = 20e-3  # [s]
PROBE_PERIODS = 4  # the first burst in a direction measures the step size
MAX_BURST = 500  # patterns in one burst
BURST_GROWTH = 8  # a burst is at most this many times the last one in its direction
STEP_MARGIN = 1.5  # stepping stops this many steps short of the target
SCAN_ITERATIONS = 30  # scanning moves before giving up
MAX_TARGET = PHYSICAL_RANGES["stroke"][1]  # [m] the longest stroke a motor file may have


def scan_timing(motor) -> tuple[float, float]:
    """(per-volt ramp constant [s/√V], hold [s]) of the scanning moves of ``motor``.

    A raised-cosine ramp of ΔV over T peaks at a = g·ΔV·π²/(2T²), g the static displacement per
    volt; it keeps the moving mass stuck when m·a ≤ share·(μs·F_N − |F_load|): T = c·√ΔV with
    c = π·√(g·m / (2·share·F_avail)). The hold is SETTLE_DECAYS decay times of the slowest
    oscillating stuck mode (at most MAX_HOLD).
    """
    from ..experiments.frf import static_displacement_per_volt, stuck_transfer

    gain = abs(static_displacement_per_volt(motor))
    friction = motor.contact.friction.static_coefficient * motor.contact.normal_force
    available = friction - abs(motor.slider.constant_force())
    if available <= 0:
        raise ConfigError(f"{motor.name}: the load ({abs(motor.slider.constant_force()):.3g} N) "
                          f"exceeds the static friction ({friction:.3g} N); the moving mass "
                          "cannot be held")
    constant = math.pi * math.sqrt(gain * motor.slider.mass
                                   / (2 * RAMP_ACCELERATION_SHARE * available))
    poles = np.linalg.eigvals(stuck_transfer(motor)[0])
    decays = -poles.real[(poles.imag > 0) & (poles.real < 0)]
    hold = MAX_HOLD if decays.size == 0 else min(MAX_HOLD, SETTLE_DECAYS / float(decays.min()))
    return constant, hold


class PositioningController:
    """Reach ``target`` [m] (moving-mass position) by stepping then scanning (see the module).

    ``tolerance`` [m]: settled within it (None: the sensor resolution); ``settle_readings``
    successive readings must be; ``max_burst`` bounds a stepping burst; ``stepping`` gives the
    stepping drive's settings (``signal``, ``frequency``, ``voltage``, ``dead_time``; None keeps
    the motor's). ``stroke`` [m]: the mechanism's travel from the start, a target beyond it is
    refused (None: unbounded, a rotary or long stage).
    """

    def __init__(self, target: float, tolerance: float | None = None, settle_readings: int = 2,
                 max_burst: int = MAX_BURST, stepping: dict | None = None,
                 stroke: float | None = None):
        self.target = real(target, "target")
        if not abs(self.target) <= MAX_TARGET:
            raise ConfigError(f"target: |{self.target:g}| m is beyond {MAX_TARGET:g} m")
        if stroke is not None and abs(self.target) > positive(stroke, "stroke"):
            raise ConfigError(f"target: {self.target * 1e3:.4g} mm is beyond the "
                              f"{stroke * 1e3:.4g} mm stroke")
        self.tolerance = None if tolerance is None else positive(tolerance, "tolerance")
        if isinstance(settle_readings, bool) or not isinstance(settle_readings, int) \
                or settle_readings < 1:
            raise ConfigError(f"settle_readings: must be an integer >= 1, got {settle_readings!r}")
        if isinstance(max_burst, bool) or not isinstance(max_burst, int) or max_burst < 1:
            raise ConfigError(f"max_burst: must be an integer >= 1, got {max_burst!r}")
        self.settle_readings, self.max_burst = settle_readings, max_burst
        self.stepping = dict(stepping or {})
        unknown = set(self.stepping) - {"signal", "frequency", "voltage", "dead_time"}
        if unknown:
            raise ConfigError(f"stepping: unknown settings {', '.join(sorted(unknown))}")

    def start(self, plant, sensor) -> None:
        """Read the motor once: its static gain, scanning timing and voltage range."""
        from ..experiments.frf import static_displacement_per_volt

        motor = plant.motor
        self.resolution = sensor.resolution
        if self.tolerance is None:
            # A reading within half a count of the target puts the true position within one.
            self.tolerance = 0.5 * sensor.resolution
        self.gain = abs(static_displacement_per_volt(motor))  # [m/V], learnt on
        self.ramp_constant, self.hold = scan_timing(motor)
        self.voltage_range = (motor.actuator.min_voltage, motor.actuator.max_voltage)
        self.step_size = {1: None, -1: None}  # [m per pattern] learnt per direction
        self.burst = {1: PROBE_PERIODS, -1: PROBE_PERIODS}  # the last burst per direction
        self.settled, self.settled_at, self.mode = 0, None, "stepping"
        self.scans = 0
        self._last = None  # (kind, measured before, voltage before, periods, direction)

    def _learn(self, reading) -> None:
        if self._last is None:
            return
        kind, before, voltage_before, periods, direction = self._last
        moved = reading.position - before
        if kind == "stepping":
            per_pattern = moved * direction / periods
            if per_pattern > 0:
                self.step_size[direction] = per_pattern
        elif kind == "scanning":
            change = reading.voltage - voltage_before
            # Secant update of the gain when the move is well above the resolution.
            if abs(change) > 0 and abs(moved) > 20 * self.resolution and moved * change > 0:
                self.gain = moved / change

    def _scan_move(self, reading, voltage: float):
        change = abs(voltage - reading.voltage)
        ramp = max(MIN_RAMP, self.ramp_constant * math.sqrt(max(change, 1e-12)))
        self._last = ("scanning", reading.position, reading.voltage, 0, 0)
        return Scanning(voltage, ramp, self.hold)

    def decide(self, reading):
        """The next action after ``reading`` (None: settled)."""
        if isinstance(reading.action, Stepping):
            # A burst ends with the structure ringing: the moving mass rides on the oscillating
            # mass until it settles, so the position is read after a hold.
            return Wait(self.hold)
        self._learn(reading)
        error = self.target - reading.position
        if abs(error) <= self.tolerance:
            self.settled += 1
            if self.settled >= self.settle_readings:
                self.settled_at = reading.time
                return None
            self._last = None
            return Wait(self.hold)
        self.settled = 0
        low, high = self.voltage_range
        wanted = reading.voltage + error / self.gain
        if low <= wanted <= high and self.scans < SCAN_ITERATIONS:
            self.mode = "scanning"
            self.scans += 1
            return self._scan_move(reading, wanted)
        # Beyond the scanning range from here: step towards the target.
        self.mode, self.scans = "stepping", 0
        direction = 1 if error > 0 else -1
        size = self.step_size[direction]
        reach = self.gain * ((high - reading.voltage) if direction > 0 else
                             (reading.voltage - low))
        if size is None:
            periods = PROBE_PERIODS
        else:
            # Stop short of the target by a margin the scanning range can close; a burst at
            # most BURST_GROWTH times the last one in this direction (a probe's step size
            # includes the start transient).
            remaining = abs(error) - min(STEP_MARGIN * size, 0.5 * max(reach, 0.0))
            periods = int(np.clip(math.floor(remaining / size), 1,
                                  min(self.max_burst, BURST_GROWTH * self.burst[direction])))
        self.burst[direction] = periods
        self._last = ("stepping", reading.position, reading.voltage, periods, direction)
        return Stepping(periods, direction, **self.stepping)

    def summary(self, plant, readings) -> dict:
        """The run's result (module docstring)."""
        final = plant.position - self.target
        converged = self.settled_at is not None
        return {
            "target": self.target,
            "final_position": plant.position,
            "final_error": final,
            "measured_error": readings[-1].position - self.target,
            "resolution": self.resolution,
            "tolerance": self.tolerance,
            "converged": converged,
            "time_to_target": self.settled_at if converged else math.nan,
            "patterns": plant.patterns,
            "actions": len(readings) - 1,
            "scan_voltage": plant.voltage,
            "step_size_forward": self.step_size[1],
            "step_size_backward": self.step_size[-1],
        }


def position(motor, target: float, sensor=None, *, tolerance: float | None = None,
             load=None, stroke: float | None = None, record: bool = False,
             max_time: float = 10.0, **settings):
    """Position ``motor``'s moving mass at ``target`` [m] in closed loop; returns the
    :class:`~stickslip.control.loop.LoopResult` (``summary`` as :class:`PositioningController`).

    ``load``: a :class:`stickslip.motor.Load` put on the moving mass (a constant force or gravity);
    ``settings``: of :class:`PositioningController` (``settle_readings``, ``max_burst``,
    ``stepping``).
    """
    import dataclasses

    from .loop import run_loop

    if load is not None:
        motor = motor.replace(slider=dataclasses.replace(motor.slider, load=load))
    controller = PositioningController(target, tolerance, stroke=stroke, **settings)
    result = run_loop(motor, controller, sensor, record=record, max_time=max_time)
    if not math.isfinite(result.summary["final_error"]):
        raise SimulationError(f"{motor.name}: positioning ended at a non-finite position")
    return result
