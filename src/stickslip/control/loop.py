"""The closed loop: a controller chooses each next drive from what a sensor measures.

A :class:`Plant` is a motor that advances action by action from the state the last action left
(positions, velocities, contact and friction state, the amplifier's voltage: the kernel runs on,
there is no restart transient, so pattern-by-pattern stepping is the same run as one long one).
Actions are the drive a motor's electronics can give:

* :class:`Stepping`: N patterns of a stepping signal in a direction (signal, frequency,
  peak-to-peak voltage and dead time may change; None keeps the motor's own);
* :class:`Scanning`: the scanning mode of §2.2.5 — a slow raised-cosine ramp of the applied
  voltage to a level, then a hold, which the moving mass follows stuck (fine positioning);
* :class:`Wait`: hold the applied voltage for a time.

After each action a :class:`Sensor` (encoder resolution, white noise, delay) reads the moving
mass' position; the controller sees the :class:`Reading` and returns the next action, or None
when it is done. :func:`run_loop` runs the loop, bounded in actions and simulated time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ConfigError
from ..motor import Motor
from ..units import non_negative, positive

if TYPE_CHECKING:
    import xarray as xr

RAMP_SAMPLES = 33  # samples of a scanning ramp (a raised cosine, tabulated)
MAX_ACTIONS = 5_000  # default bound of one loop
MAX_LOOP_TIME = 60.0  # [s] default bound of the simulated time of one loop
OUTPUT_STRIDE = 16  # kernel steps per stored sample when the series is not recorded


@dataclass(frozen=True)
class Sensor:
    """A position sensor on the moving mass: ``resolution`` [m] (encoder count, readings are
    whole counts), rms ``noise`` [m] (white, from a generator seeded with ``seed``) and
    ``delay`` [s] (the reading is the position ``delay`` before the read)."""

    resolution: float = 1e-9
    noise: float = 0.0
    delay: float = 0.0
    seed: int = 0

    def __post_init__(self):
        positive(self.resolution, "sensor.resolution")
        non_negative(self.noise, "sensor.noise")
        non_negative(self.delay, "sensor.delay")
        if self.resolution > 1e-3:
            raise ConfigError(f"sensor.resolution: {self.resolution:g} m is coarser than 1 mm")

    def measure(self, position: float, rng: np.random.Generator) -> float:
        """A reading of ``position`` [m]: noise added, rounded to whole counts."""
        noisy = position + (rng.normal(0.0, self.noise) if self.noise > 0 else 0.0)
        return round(noisy / self.resolution) * self.resolution


@dataclass(frozen=True)
class Stepping:
    """``periods`` patterns of the stepping drive in ``direction`` (+1/-1); ``signal``,
    ``frequency`` [Hz], ``voltage`` [V peak-to-peak], ``dead_time`` [s]: None keeps the
    motor's."""

    periods: int
    direction: int = 1
    signal: str | None = None
    frequency: float | None = None
    voltage: float | None = None
    dead_time: float | None = None

    def __post_init__(self):
        if isinstance(self.periods, bool) or not isinstance(self.periods, (int, np.integer)) \
                or self.periods < 1:
            raise ConfigError(f"stepping: periods must be an integer >= 1, got {self.periods!r}")
        if self.direction not in (1, -1) or isinstance(self.direction, bool):
            raise ConfigError(f"stepping: direction must be +1 or -1, got {self.direction!r}")


@dataclass(frozen=True)
class Scanning:
    """Ramp the applied voltage to ``voltage`` [V] over ``ramp`` [s] (a raised cosine, so the
    moving mass follows stuck), then hold it for ``hold`` [s] (the structure settles)."""

    voltage: float
    ramp: float
    hold: float

    def __post_init__(self):
        if not math.isfinite(self.voltage):
            raise ConfigError(f"scanning: voltage must be finite, got {self.voltage!r}")
        positive(self.ramp, "scanning.ramp")
        positive(self.hold, "scanning.hold")


@dataclass(frozen=True)
class Wait:
    """Hold the applied voltage for ``duration`` [s]."""

    duration: float

    def __post_init__(self):
        positive(self.duration, "wait.duration")


ACTIONS = (Stepping, Scanning, Wait)


@dataclass(frozen=True)
class Reading:
    """What a controller sees after an action: the time [s], the measured position [m], the
    applied voltage [V] (the electronics know it), the action just done and the patterns
    stepped so far."""

    time: float
    position: float
    voltage: float
    action: object
    patterns: int


class Plant:
    """A motor advancing action by action from its last state.

    ``step`` [s] fixes the integration step (None: automatic). ``record`` keeps the full-rate
    series of every action (time, both masses' displacement, applied voltage) for plots.
    """

    def __init__(self, motor: Motor, step: float | None = None, record: bool = False):
        if not isinstance(motor, Motor):
            raise ConfigError(f"motor: expected a Motor, got {type(motor).__name__}")
        self.motor = motor
        self.step = step
        self.state = None
        self.time = 0.0
        self.position = 0.0
        self.voltage = 0.0
        self.patterns = 0
        self.record = record
        self.series: list[xr.Dataset] = []
        self._recent = (np.zeros(1), np.zeros(1))  # (time, position) of the last action
        self._automatic = None

    def _smooth_step(self) -> float:
        """The step of the scanning ramps and holds: the given one, else the automatic step of
        the motor's own drive (a slow ramp needs no finer step; the automatic step of a ramp of
        a few mV would resolve an amplifier slew that does not happen)."""
        if self.step is not None:
            return self.step
        if self._automatic is None:
            from ..compile import automatic_step, linear_part

            self._automatic = automatic_step(self.motor, linear_part(self.motor))
        return self._automatic

    def _advance(self, driven: Motor, periods: int, step: float | None = None):
        from ..simulate import simulate

        # The final state is exact whatever the output stride; thin the series unless recorded.
        result = simulate(driven, periods, self.step if step is None else step, start=self.state,
                          output_every=1 if self.record else OUTPUT_STRIDE)
        dataset = result.dataset
        time = dataset["time"].values + (0.0 if self.state is None else self.state.time)
        moving = dataset["moving_displacement"].values
        self._recent = (np.concatenate([self._recent[0], time]),
                        np.concatenate([self._recent[1], moving]))
        if self.record:
            kept = dataset[["moving_displacement", "oscillating_displacement", "voltage"]]
            self.series.append(kept.assign_coords(time=time))
        self.state = result.final_state
        names = self.state.state_names
        self.position = (float(self.state.state[names.index("moving_displacement")])
                         if "moving_displacement" in names else float(moving[-1]))
        self.time, self.voltage = self.state.time, self.state.voltage
        return result

    def apply(self, action) -> None:
        """Run one action (:class:`Stepping`, :class:`Scanning` or :class:`Wait`)."""
        from ..signals import TabulatedSignal, changed_signal

        if isinstance(action, Stepping):
            drive = changed_signal(self.motor.drive, action.signal, frequency=action.frequency,
                                   amplitude=action.voltage, dead_time=action.dead_time,
                                   direction=action.direction)
            self._advance(self.motor.with_drive(drive), action.periods)
            self.patterns += action.periods
        elif isinstance(action, Scanning):
            actuator = self.motor.actuator
            if not actuator.min_voltage <= action.voltage <= actuator.max_voltage:
                raise ConfigError(
                    f"scanning: {action.voltage:.4g} V is outside the actuator's "
                    f"{actuator.min_voltage:g}..{actuator.max_voltage:g} V")
            # Raised cosine from the applied voltage: zero slope at both ends (no jerk).
            phase = np.linspace(0.0, 1.0, RAMP_SAMPLES)
            levels = self.voltage + (action.voltage - self.voltage) * 0.5 * (1 - np.cos(np.pi * phase))
            times = np.append(phase * action.ramp, action.ramp + action.hold)
            table = TabulatedSignal(times=tuple(times), voltages=tuple(np.append(levels, levels[-1])))
            self._advance(self.motor.with_drive(table), 1, self._smooth_step())
        elif isinstance(action, Wait):
            held = TabulatedSignal(times=(0.0, action.duration), voltages=(self.voltage,) * 2)
            self._advance(self.motor.with_drive(held), 1, self._smooth_step())
        else:
            raise ConfigError(f"action: expected Stepping, Scanning or Wait, got "
                              f"{type(action).__name__}")

    def position_at(self, time: float) -> float:
        """The moving mass' position at ``time`` [s] within the last action (earlier: its
        start)."""
        times, positions = self._recent
        return float(np.interp(time, times, positions))

    def keep_recent(self, window: float) -> None:
        """Forget the positions older than ``window`` [s] before now (bounded memory)."""
        times, positions = self._recent
        keep = times >= self.time - window
        keep[-1] = True
        first = max(0, int(np.argmax(keep)) - 1)  # one sample before the window for interp
        self._recent = (times[first:], positions[first:])

    def recorded(self) -> xr.Dataset | None:
        """The full-rate series of all actions (``record=True``), one Dataset over time."""
        import xarray as xr

        if not self.series:
            return None
        pieces = [self.series[0]] + [piece.isel(time=slice(1, None)) for piece in self.series[1:]]
        return xr.concat(pieces, dim="time", data_vars="all", combine_attrs="drop")


@dataclass
class LoopResult:
    """The history of a closed loop: one row per action (``history``, a Dataset over
    ``action``), the controller's ``summary`` and the full-rate ``series`` if recorded."""

    history: xr.Dataset
    summary: dict
    series: xr.Dataset | None = None
    plant: Plant | None = field(default=None, repr=False)


def _action_row(action) -> tuple[str, int, int, float]:
    if isinstance(action, Stepping):
        return "stepping", action.periods, action.direction, math.nan
    if isinstance(action, Scanning):
        return "scanning", 0, 0, action.voltage
    return "wait", 0, 0, math.nan


def run_loop(motor: Motor, controller, sensor: Sensor | None = None, *, step: float | None = None,
             record: bool = False, max_actions: int = MAX_ACTIONS,
             max_time: float = MAX_LOOP_TIME) -> LoopResult:
    """Run ``controller`` on ``motor`` until it returns None, or ``max_actions`` actions or
    ``max_time`` [s] of simulated time have passed.

    The controller has ``decide(reading) -> action | None`` (called first with the reading at
    rest, ``action`` None) and ``summary(plant, readings) -> dict``; it may have
    ``start(plant, sensor)``, called once before the first reading.
    """
    sensor = Sensor() if sensor is None else sensor
    if not isinstance(sensor, Sensor):
        raise ConfigError(f"sensor: expected a Sensor, got {type(sensor).__name__}")
    if isinstance(max_actions, bool) or not isinstance(max_actions, int) or max_actions < 1:
        raise ConfigError(f"max_actions: must be an integer >= 1, got {max_actions!r}")
    positive(max_time, "max_time")
    plant = Plant(motor, step, record)
    rng = np.random.default_rng(sensor.seed)
    if hasattr(controller, "start"):
        controller.start(plant, sensor)
    readings: list[Reading] = []
    rows = []
    action = None
    for _ in range(max_actions + 1):
        measured = sensor.measure(plant.position_at(plant.time - sensor.delay), rng)
        reading = Reading(plant.time, measured, plant.voltage, action, plant.patterns)
        readings.append(reading)
        rows.append((plant.time, plant.position, measured, plant.voltage, *_action_row(action)))
        if plant.time >= max_time or len(rows) > max_actions:
            break
        action = controller.decide(reading)
        if action is None:
            break
        plant.apply(action)
        plant.keep_recent(sensor.delay)
    import xarray as xr

    columns = list(zip(*rows))
    units = ("s", "m", "m", "V", "", "1", "1", "V")
    names = ("time", "true_position", "measured_position", "voltage", "kind", "periods",
             "direction", "scan_voltage")
    history = xr.Dataset({name: ("action", np.array(values), {"units": unit} if unit else {})
                          for name, values, unit in zip(names, columns, units)})
    history.attrs = {"motor": motor.name, "sensor_resolution": sensor.resolution,
                     "sensor_noise": sensor.noise, "sensor_delay": sensor.delay}
    return LoopResult(history, controller.summary(plant, readings), plant.recorded(), plant)
