"""Experiment protocols: steps run one after the other on one motor (as PyBaMM's ``Experiment``).

    protocol = Protocol([Step.drive(10), Step.reverse(10), Step.hold("2 ms"),
                         Step.load(10, "constant", force="-0.1 N"), Step.scan(2, "20 Hz")])
    dataset = run_protocol(load_preset("SPA35XS"), protocol)

Each step continues from the state the previous one left (positions, velocities, contact force
and friction state, the amplifier's output voltage): the kernel runs on, there is no restart
transient, so ten periods and ten more are the same run as twenty. Kinds of step:

* ``drive``: N periods of the current drive, after changing its signal (a name, or a signal
  file .toml/.json/.csv), frequency, voltage, dead time or direction; the changes stay for the
  steps after it;
* ``reverse``: N periods with the direction flipped (it stays flipped);
* ``hold``: a constant voltage (``voltage``, default the last applied one) for a ``duration``;
* ``load``: change the load on the moving mass (``none``, ``constant`` force, ``gravity`` at an
  angle, ``spring``; as :class:`stickslip.motor.Load`), then N periods of the current drive;
* ``scan``: N periods of the scanning-mode sine (§2.2.5) of ``frequency`` and ``voltage``
  (default the actuator's maximum); the stepping drive is kept for the steps after it.

The file format (TOML) is described in ``docs/protocols.md``; :func:`load_protocol` reads it.
"""

from __future__ import annotations

import dataclasses
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from .errors import ConfigError, FileFormatError, unknown_name
from .limits import STEPS, guard
from .motor import LOAD_KINDS, Load, Motor
from .units import non_negative, positive, quantity

STEP_KINDS = ("drive", "reverse", "hold", "load", "scan")
# Keys each kind of step takes in a protocol file (besides "kind").
STEP_KEYS = {
    "drive": ("periods", "signal", "frequency", "voltage", "delay", "direction"),
    "reverse": ("periods",),
    "hold": ("duration", "voltage"),
    "load": ("periods", "load", "force", "angle", "stiffness", "position"),
    "scan": ("periods", "frequency", "voltage"),
}
PROTOCOL_KEYS = ("name", "preset", "config", "time_step", "steps")
MAX_STEPS = 10_000


@dataclass(frozen=True)
class Step:
    """One step of a protocol, in SI (build it with the class methods, which take units).

    ``voltage`` is the drive's peak-to-peak voltage (drive, scan) or the voltage held (hold,
    None: the last applied one); ``signal`` a signal name or file (drive); ``new_load`` the
    load a load step puts on the moving mass.
    """

    kind: str
    periods: int = 0
    duration: float = 0.0
    signal: str | None = None
    frequency: float | None = None
    voltage: float | None = None
    delay: float | None = None
    direction: int | None = None
    new_load: Load | None = None

    def __post_init__(self):
        if self.kind not in STEP_KINDS:
            raise unknown_name("step kind", str(self.kind), STEP_KINDS)
        if self.kind == "hold":
            positive(self.duration, "duration")
        else:
            if isinstance(self.periods, bool) or not isinstance(self.periods, (int, np.integer)):
                raise ConfigError(f"periods: expected an integer, got {self.periods!r}")
            if self.periods < 1:
                raise ConfigError(f"periods: must be >= 1, got {self.periods}")
        if self.frequency is not None:
            positive(self.frequency, "frequency")
        if self.delay is not None:
            non_negative(self.delay, "delay")
        if self.kind != "hold" and self.voltage is not None:
            positive(self.voltage, "voltage")
        if self.direction is not None and (isinstance(self.direction, bool)
                                           or self.direction not in (1, -1)):
            raise ConfigError(f"direction: must be +1 or -1, got {self.direction!r}")
        if self.kind == "scan" and self.frequency is None:
            raise ConfigError("scan: frequency is required")
        if self.kind == "load" and not isinstance(self.new_load, Load):
            raise ConfigError("load: the new load is required")

    @classmethod
    def drive(cls, periods: int, signal: str | None = None, *, frequency=None, voltage=None,
              delay=None, direction: int | None = None) -> "Step":
        """N periods of the drive with the given changes (kept for the next steps)."""
        return cls("drive", periods=periods, signal=signal,
                   frequency=_optional(frequency, "Hz", "frequency"),
                   voltage=_optional(voltage, "V", "voltage"),
                   delay=_optional(delay, "s", "delay"), direction=direction)

    @classmethod
    def reverse(cls, periods: int) -> "Step":
        """N periods with the drive's direction flipped (kept for the next steps)."""
        return cls("reverse", periods=periods)

    @classmethod
    def hold(cls, duration, voltage=None) -> "Step":
        """A constant ``voltage`` (None: the last applied one) for ``duration``."""
        return cls("hold", duration=quantity(duration, "s", "duration"),
                   voltage=_optional(voltage, "V", "voltage"))

    @classmethod
    def load(cls, periods: int, kind: str = "constant", *, force=0.0, angle=0.0, stiffness=0.0,
             position=0.0) -> "Step":
        """Change the load on the moving mass (:class:`stickslip.motor.Load`), drive N periods."""
        if kind not in LOAD_KINDS:
            raise unknown_name("load kind", str(kind), LOAD_KINDS)
        load = Load(kind, force=quantity(force, "N", "force"),
                    angle=quantity(angle, "rad", "angle"),
                    stiffness=quantity(stiffness, "N/m", "stiffness"),
                    position=quantity(position, "m", "position"))
        return cls("load", periods=periods, new_load=load)

    @classmethod
    def scan(cls, periods: int, frequency, voltage=None) -> "Step":
        """N periods of the scanning-mode sine (§2.2.5) at ``frequency``, ``voltage`` peak to
        peak (None: the actuator's maximum)."""
        return cls("scan", periods=periods, frequency=quantity(frequency, "Hz", "frequency"),
                   voltage=_optional(voltage, "V", "voltage"))

    def describe(self) -> str:
        """One line saying what the step does."""
        if self.kind == "hold":
            held = "the last voltage" if self.voltage is None else f"{self.voltage:g} V"
            return f"hold {held} for {self.duration:g} s"
        changes = []
        if self.signal is not None:
            changes.append(Path(self.signal).name)
        for name, unit in (("frequency", "Hz"), ("voltage", "V"), ("delay", "s")):
            if getattr(self, name) is not None:
                changes.append(f"{getattr(self, name):g} {unit}")
        if self.direction is not None:
            changes.append(f"direction {self.direction:+d}")
        if self.new_load is not None:
            load = self.new_load
            changes.append({"none": "no load", "constant": f"{load.force:g} N",
                            "gravity": f"gravity at {load.angle:g} rad",
                            "spring": f"spring {load.stiffness:g} N/m"}[load.kind])
        return f"{self.kind} {self.periods} periods" + (f" ({', '.join(changes)})"
                                                         if changes else "")


@dataclass(frozen=True)
class Protocol:
    """A sequence of :class:`Step`; ``preset``/``config`` name the motor a file asks for and
    ``time_step`` [s] fixes the integration step (None: automatic, per step)."""

    steps: tuple
    name: str = ""
    preset: str | None = None
    config: str | None = None
    time_step: float | None = None

    def __post_init__(self):
        steps = tuple(self.steps)
        if not steps:
            raise ConfigError("protocol: no steps")
        if len(steps) > MAX_STEPS:
            raise ConfigError(f"protocol: {len(steps)} steps, at most {MAX_STEPS}")
        for index, item in enumerate(steps):
            if not isinstance(item, Step):
                raise ConfigError(f"steps[{index}]: expected a Step, got {type(item).__name__}")
        object.__setattr__(self, "steps", steps)
        if self.time_step is not None:
            positive(self.time_step, "time_step")

    def motor(self) -> Motor:
        """The motor the protocol names (its preset or config; SPA35XS when it names none)."""
        from .config import load_motor

        return load_motor(preset=self.preset, config=self.config)


def protocol_from_dict(content: dict, base: Path | None = None) -> Protocol:
    """A :class:`Protocol` from the content of a protocol file; paths relative to ``base``."""
    if not isinstance(content, dict):
        raise ConfigError(f"protocol: expected a table, got {type(content).__name__}")
    for key in content:
        if key not in PROTOCOL_KEYS:
            raise ConfigError(f"protocol: unknown key {key!r}; known: {', '.join(PROTOCOL_KEYS)}")
    raw_steps = content.get("steps")
    if not isinstance(raw_steps, list) or not raw_steps:
        raise ConfigError("protocol: no [[steps]] (each with a kind: "
                          f"{', '.join(STEP_KINDS)})")
    if len(raw_steps) > MAX_STEPS:
        raise ConfigError(f"protocol: {len(raw_steps)} steps, at most {MAX_STEPS}")
    steps = []
    for index, raw in enumerate(raw_steps):
        try:
            steps.append(_step_from_dict(raw, base))
        except ConfigError as error:
            kind = raw.get("kind") if isinstance(raw, dict) else None
            label = f"steps[{index}]" + (f" ({kind})" if isinstance(kind, str) else "")
            raise type(error)(f"{label}: {error}") from None
    config = content.get("config")
    if config is not None:
        config = str(_path(config, "config", base))
    name, preset = content.get("name", ""), content.get("preset")
    for key, value in (("name", name), ("preset", preset)):
        if value is not None and not isinstance(value, str):
            raise ConfigError(f"protocol: {key} must be a string, got {value!r}")
    if preset is not None and config is not None:
        raise ConfigError("protocol: give preset or config, not both")
    time_step = content.get("time_step")
    return Protocol(tuple(steps), name=name, preset=preset, config=config,
                    time_step=None if time_step is None else quantity(time_step, "s",
                                                                      "time_step"))


def load_protocol(path) -> Protocol:
    """Read a protocol TOML file (docs/protocols.md); errors are one line naming the file."""
    source = Path(path)
    try:
        text = source.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise FileFormatError(f"{source}: no such file") from None
    except IsADirectoryError:
        raise FileFormatError(f"{source}: is a folder, expected a protocol .toml file") from None
    except (OSError, UnicodeDecodeError) as error:
        raise FileFormatError(f"{source}: cannot read ({error})") from None
    try:
        content = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise FileFormatError(f"{source}: not valid TOML ({error})") from None
    try:
        return protocol_from_dict(content, source.parent)
    except ConfigError as error:
        raise type(error)(f"{source}: {error}") from None


def run_protocol(motor: Motor, protocol, step: float | None = None,
                 progress=None) -> xr.Dataset:
    """Run every step of ``protocol`` (a :class:`Protocol`, or the path of a protocol file) on
    ``motor``, each from the previous one's final state.

    Returns one Dataset over ``time`` (from 0 at the start of the first step) with the variables
    of :func:`stickslip.simulate` and ``step``, the index of the step each sample belongs to (a
    step boundary belongs to the step that ends there). Per-step results are variables over
    ``protocol_step``: ``step_kind``, ``step_description``, ``step_signal``, ``step_frequency``,
    ``step_amplitude``, ``step_direction``, ``step_periods``, ``step_start``, ``step_duration``,
    ``step_distance`` (moving mass), ``step_mean_speed``, ``step_size`` (mean displacement per
    period once steady, or over the last quarter) and ``step_peak_current``. ``step`` [s] fixes
    the integration step (None: the protocol's ``time_step``, else automatic). ``progress``:
    a ``report(done, total)`` callback, called after each step.

    Each step's run is bounded by :data:`stickslip.limits.STEPS`, and so are the samples of all
    steps together, before they are joined into one Dataset.
    """
    from .simulate import simulate

    if not isinstance(motor, Motor):
        raise ConfigError(f"motor: expected a Motor, got {type(motor).__name__}")
    if isinstance(protocol, (str, Path)):
        protocol = load_protocol(protocol)
    if not isinstance(protocol, Protocol):
        raise ConfigError(f"protocol: expected a Protocol or a file, got {type(protocol).__name__}")
    step = protocol.time_step if step is None else positive(step, "step")
    current, state = motor, None
    pieces, rows, samples = [], [], 0
    for index, item in enumerate(protocol.steps):
        try:
            current, driven, periods = _apply(item, current, state)
            result = simulate(driven, periods, step, start=state)
        except ConfigError as error:
            raise type(error)(f"steps[{index}] ({item.kind}): {error}") from None
        start = 0.0 if state is None else state.time
        dataset = result.dataset.assign_coords(time=result.dataset["time"].values + start)
        if index > 0:
            dataset = dataset.isel(time=slice(1, None))  # the boundary is the last step's end
        dataset["step"] = ("time", np.full(dataset.sizes["time"], index, dtype=np.int64),
                           {"long_name": "index of the protocol step", "units": "1"})
        dataset.attrs = {}
        pieces.append(dataset)
        samples += dataset.sizes["time"]
        guard(STEPS, samples, f"protocol steps 0..{index}")
        rows.append(_step_row(item, driven, result, start))
        state = result.final_state
        if progress is not None:
            progress(index + 1, len(protocol.steps))
    combined = xr.concat(pieces, dim="time", data_vars="all", combine_attrs="drop")
    for key, (unit, long_name) in _ROW_VARIABLES.items():
        combined[key] = ("protocol_step", np.array([row[key] for row in rows]),
                         {"long_name": long_name} | ({"units": unit} if unit else {}))
    combined = combined.assign_coords(protocol_step=("protocol_step", np.arange(len(rows)),
                                                     {"units": "1"}))
    combined.attrs = {"motor": motor.name, "protocol": protocol.name, "steps": len(rows),
                      "friction_law": motor.contact.friction.name}
    return combined


def step_metrics(dataset: xr.Dataset) -> dict:
    """Per-step metrics of a :func:`run_protocol` Dataset as a flat dict ``step<k>_<name>``."""
    metrics = {}
    for k in range(dataset.sizes["protocol_step"]):
        for key in _ROW_VARIABLES:
            value = dataset[key].values[k]
            metrics[f"step{k}_{key.removeprefix('step_')}"] = (
                value.item() if hasattr(value, "item") else value)
    return metrics


_ROW_VARIABLES = {
    "step_kind": ("", "kind of step"),
    "step_description": ("", "what the step does"),
    "step_signal": ("", "drive signal"),
    "step_frequency": ("Hz", "drive pattern frequency"),
    "step_amplitude": ("V", "drive peak-to-peak voltage"),
    "step_direction": ("1", "drive direction"),
    "step_periods": ("1", "drive periods"),
    "step_start": ("s", "start time of the step"),
    "step_duration": ("s", "duration of the step"),
    "step_distance": ("m", "moving-mass travel over the step"),
    "step_mean_speed": ("m/s", "moving-mass travel over the step per second"),
    "step_size": ("m", "moving-mass displacement per period (steady, or the last quarter)"),
    "step_peak_current": ("A", "peak current into the piezo over the step"),
}


def _apply(item: Step, motor: Motor, state) -> tuple[Motor, Motor, int]:
    """(motor for the next steps, motor to run this step on, periods) after ``item``."""
    from .signals import TabulatedSignal, changed_signal, load_signal, make_signal

    drive = motor.drive
    if item.kind == "drive":
        if item.signal is not None and _is_file(item.signal):
            drive = load_signal(item.signal)
            name = None
        else:
            name = item.signal
        drive = changed_signal(drive, name, frequency=item.frequency, amplitude=item.voltage,
                               dead_time=item.delay, direction=item.direction)
        motor = motor.with_drive(drive)
        return motor, motor, item.periods
    if item.kind == "reverse":
        motor = motor.with_drive(drive.reversed())
        return motor, motor, item.periods
    if item.kind == "load":
        motor = motor.replace(slider=dataclasses.replace(motor.slider, load=item.new_load))
        return motor, motor, item.periods
    if item.kind == "hold":
        level = item.voltage if item.voltage is not None else (
            0.0 if state is None else state.voltage)
        held = TabulatedSignal(times=(0.0, item.duration), voltages=(level, level))
        return motor, motor.with_drive(held), 1
    amplitude = motor.actuator.max_voltage if item.voltage is None else item.voltage
    sine = make_signal("sine", frequency=item.frequency, amplitude=amplitude)
    return motor, motor.with_drive(sine), item.periods


def _step_row(item: Step, driven: Motor, result, start: float) -> dict:
    dataset = result.dataset
    moving = dataset["moving_displacement"].values
    duration = float(dataset["time"].values[-1])
    summary = result.metrics()
    drive = driven.drive
    return {
        "step_kind": item.kind, "step_description": item.describe(), "step_signal": drive.name,
        "step_frequency": drive.frequency, "step_amplitude": drive.amplitude,
        "step_direction": drive.direction, "step_periods": int(dataset.attrs["periods"]),
        "step_start": start, "step_duration": duration,
        "step_distance": float(moving[-1] - moving[0]),
        "step_mean_speed": float(moving[-1] - moving[0]) / duration,
        "step_size": summary["step_size"], "step_peak_current": summary["peak_current"],
    }


def _step_from_dict(raw, base: Path | None) -> Step:
    if not isinstance(raw, dict):
        raise ConfigError(f"expected a table, got {raw!r}")
    if "kind" not in raw:
        raise ConfigError(f"missing 'kind' (one of: {', '.join(STEP_KINDS)})")
    kind = raw["kind"]
    if kind not in STEP_KINDS:
        raise unknown_name("step kind", str(kind), STEP_KINDS)
    known = STEP_KEYS[kind]
    for key in raw:
        if key != "kind" and key not in known:
            raise ConfigError(f"unknown key {key!r}; a {kind} step takes: {', '.join(known)}")
    values = {key: value for key, value in raw.items() if key != "kind"}
    for key in ("periods",):
        if key in known and key not in values:
            raise ConfigError(f"missing {key!r}")
    if kind == "drive":
        signal = values.get("signal")
        if signal is not None:
            if not isinstance(signal, str):
                raise ConfigError(f"signal: expected a name or a file, got {signal!r}")
            if _is_file(signal):
                signal = str(_path(signal, "signal", base))
        return Step.drive(values["periods"], signal, frequency=values.get("frequency"),
                          voltage=values.get("voltage"), delay=values.get("delay"),
                          direction=values.get("direction"))
    if kind == "reverse":
        return Step.reverse(values["periods"])
    if kind == "hold":
        if "duration" not in values:
            raise ConfigError("missing 'duration'")
        return Step.hold(values["duration"], values.get("voltage"))
    if kind == "load":
        load_kind = values.pop("load", "constant")
        periods = values.pop("periods")
        return Step.load(periods, load_kind, **values)
    if "frequency" not in values:
        raise ConfigError("missing 'frequency'")
    return Step.scan(values["periods"], values["frequency"], values.get("voltage"))


def _is_file(signal: str) -> bool:
    return Path(signal).suffix.lower() in (".toml", ".json", ".csv")


def _path(value, name: str, base: Path | None) -> Path:
    if not isinstance(value, str) or not value:
        raise ConfigError(f"{name}: expected a file name, got {value!r}")
    path = Path(value)
    return path if path.is_absolute() or base is None else base / path


def _optional(value, unit: str, name: str):
    return None if value is None else quantity(value, unit, name)

