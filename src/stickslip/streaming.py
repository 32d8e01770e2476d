"""Long runs in constant memory: the run is cut into chunks of patterns chained by their
``RunState`` (the kernel continues exactly, no restart transient), the per-pattern metrics are
taken on the fly, and full-rate samples are kept only where ``record`` asks:

* ``"all"``: every sample (the plain :func:`stickslip.simulate` run, no streaming);
* ``"none"``: no time series, the per-pattern metrics only;
* ``"every:N"``: the full-rate samples of one pattern in N (patterns 0, N, 2N, ...);
* ``"window:START:STOP"``: the full-rate samples of patterns START to STOP-1 (counted from 0).

Per pattern k (the period [kT, (k+1)T) of this run) the result keeps the moving mass' position
at its start (``pattern_displacement``, one more value at the run's end), the largest current
into the piezo (``pattern_peak_current``) and the largest force into the housing
(``pattern_peak_housing_force``). The metrics of a streamed run are those of the same run kept
whole (:func:`stickslip.metrics.summary` reads the per-pattern variables). Memory is that of one
chunk (``CHUNK_STEPS`` time steps) plus what is recorded.
"""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass

import numpy as np

from . import metrics
from .compile import CompiledMotor, RunState, compile_motor
from .errors import ConfigError
from .threads import one_blas_thread

CHUNK_STEPS = 50_000  # time steps per chunk: ≈ 10 MB of kernel output and set-up arrays
RECORD_SYNTAX = "all, none, every:N or window:START:STOP (patterns, counted from 0)"


@dataclass(frozen=True)
class Record:
    """Which patterns keep their full-rate samples (see the module)."""

    kind: str  # "all", "none", "every", "window"
    every: int = 1
    start: int = 0
    stop: int = 0

    def __str__(self) -> str:
        if self.kind == "every":
            return f"every:{self.every}"
        if self.kind == "window":
            return f"window:{self.start}:{self.stop}"
        return self.kind

    def recorded(self, patterns: np.ndarray) -> np.ndarray:
        """Whether each of the pattern indices ``patterns`` is recorded at full rate."""
        if self.kind == "all":
            return np.ones(patterns.shape, dtype=bool)
        if self.kind == "every":
            return patterns % self.every == 0
        if self.kind == "window":
            return (patterns >= self.start) & (patterns < self.stop)
        return np.zeros(patterns.shape, dtype=bool)


_EVERY = re.compile(r"every:(\d+)")
_WINDOW = re.compile(r"window:(\d+):(\d+)")


def parse_record(record, name: str = "record") -> Record:
    """A :class:`Record` from its text (``RECORD_SYNTAX``) or a Record; ConfigError otherwise."""
    if isinstance(record, Record):
        return record
    if not isinstance(record, str):
        raise ConfigError(f"{name}: expected {RECORD_SYNTAX}, got {record!r:.60}")
    text = record.strip().lower()
    if text in ("all", "none"):
        return Record(text)
    if match := _EVERY.fullmatch(text):
        every = int(match.group(1))
        if every < 1:
            raise ConfigError(f"{name}: every:N needs N >= 1, got {record!r}")
        return Record("every", every=every)
    if match := _WINDOW.fullmatch(text):
        start, stop = int(match.group(1)), int(match.group(2))
        if stop <= start:
            raise ConfigError(f"{name}: window:START:STOP needs STOP > START, got {record!r}")
        return Record("window", start=start, stop=stop)
    raise ConfigError(f"{name}: expected {RECORD_SYNTAX}, got {record!r:.60}")


def chunk_periods(steps_per_period: int) -> int:
    """Patterns per chunk: CHUNK_STEPS time steps, at least one pattern."""
    return max(1, CHUNK_STEPS // max(1, steps_per_period))


def continued(template: CompiledMotor, start: RunState) -> CompiledMotor:
    """``template`` (patterns compiled from a state on the periodic voltage) run on from
    ``start``: the grid, voltages and matrices of a periodic drive are the same for every such
    chunk, only the state it starts from changes (a load that varies in time is recompiled)."""
    part = dataclasses.replace(template.part, initial_state=np.array(start.state, dtype=float))
    return dataclasses.replace(template, part=part, start=start)


class _Chunks:
    """The compiled chunks of a run. A chunk that starts from where a full chunk of a periodic
    drive ended reuses that chunk's grid, voltages and matrices (the drive repeats them)."""

    def __init__(self, motor, step):
        self.motor, self.step = motor, step
        self.template: CompiledMotor | None = None
        self.reusable = motor.slider.load.kind != "external"  # a load that varies in time

    def compiled(self, start: RunState | None, periods: int, full: bool) -> CompiledMotor:
        template = self.template
        if (self.reusable and full and template is not None
                and template.start.voltage == start.voltage):
            return continued(template, start)
        compiled = compile_motor(self.motor, periods, self.step, start)
        if full and start is not None:
            self.template = compiled
        return compiled


def stream(motor, periods: int, record, step: float | None = None, start: RunState | None = None,
           progress=None, periods_per_chunk: int | None = None):
    """Run ``periods`` patterns in chunks of ``periods_per_chunk`` (None: CHUNK_STEPS time
    steps; see the module): a :class:`stickslip.simulate.Result` whose dataset holds the
    recorded samples (over ``time``, from the start of this run) and the per-pattern variables
    (over ``pattern``)."""
    record = parse_record(record)
    with one_blas_thread():  # the per-chunk products are small: threads only cost
        return _stream(motor, periods, record, step, start, progress, periods_per_chunk)


def _stream(motor, periods, record, step, start, progress, periods_per_chunk):
    from .simulate import Result, run_compiled, structure_outputs, to_dataset

    if motor.contact.active_separation is not None:
        raise ConfigError(f"record={record}: a streamed run does not count contact separations; "
                          "simulate a motor with contact separation with record='all'")
    if record.kind == "window" and record.start >= periods:
        raise ConfigError(f"record={record}: the run has only {periods} patterns (0 to "
                          f"{periods - 1})")
    chunks = _Chunks(motor, step)
    if periods_per_chunk is None:  # sized from one pattern's steps
        periods_per_chunk = chunk_periods(chunks.compiled(start, 1, False).grid.steps_per_period)
    size = int(periods_per_chunk)
    offset = 0.0 if start is None else float(start.time)
    period, capacitance = motor.drive.period, motor.actuator.capacitance
    displacement = np.empty(periods + 1)
    peak_current = np.empty(periods)
    peak_housing = np.empty(periods)
    stuck_share = np.empty(periods)
    pieces, empty = [], None
    previous = None  # (time, voltage) of the last chunk's last sample but one
    state, done = start, 0
    while done < periods:
        count = min(size, periods - done)
        compiled = chunks.compiled(state, count, count == size)
        per = compiled.grid.steps_per_period
        moving = compiled.part.state_names.index("moving_displacement")
        x, force, z, (forces, stuck, x_end) = run_compiled(compiled, 1, None, final_state=True)
        time = compiled.grid.time + done * period  # from the start of this run
        last = done + count == periods
        # C dV/dt as the whole run has it: central differences across the chunk boundaries.
        voltage = compiled.voltage
        if previous is None:
            current = np.gradient(voltage, time)
        else:
            current = np.gradient(np.concatenate([[previous[1]], voltage]),
                                  np.concatenate([[previous[0]], time]))[1:]
        current = capacitance * current
        previous = (time[-2], voltage[-2])
        outputs = structure_outputs(compiled.part, x, compiled.piezo_force, force[:, 0])
        housing = outputs[:, 2]
        moving_velocity = x[:, compiled.part.state_names.index("moving_velocity")]
        stuck_share[done:done + count] = metrics.stuck_shares(
            compiled.grid.time, moving_velocity, outputs[:, 1], period, count)
        displacement[done:done + count] = x[:count * per:per, moving]
        for peaks, values in ((peak_current, current), (peak_housing, housing)):
            per_pattern = np.abs(values[:count * per]).reshape(count, per).max(axis=1)
            if last:  # the run's end sample closes its last pattern
                per_pattern[-1] = max(per_pattern[-1], abs(values[-1]))
            peaks[done:done + count] = per_pattern
        # Recorded: the samples of each recorded pattern, [kT, (k+1)T), and the run's end.
        samples = np.arange(count * per + (1 if last else 0))
        recorded = record.recorded(done + np.minimum(samples // per, count - 1))
        if recorded.any():
            dataset = to_dataset(compiled, x, force, z).isel(time=samples[recorded])
            dataset["current"].values[:] = current[samples[recorded]]
            pieces.append(dataset.assign_coords(time=dataset["time"].values + done * period))
        elif empty is None:
            empty = to_dataset(compiled, x, force, z).isel(time=slice(0, 0))
        state = RunState(offset + done * period + float(compiled.grid.time[-1]), x_end,
                         (forces, stuck), float(voltage[-1]), tuple(compiled.part.state_names))
        done += count
        if progress is not None:
            progress(done * per, periods * per)
    displacement[periods] = state.state[moving]
    import xarray as xr

    series = (xr.concat(pieces, dim="time", data_vars="minimal", coords="minimal",
                        compat="override", combine_attrs="override") if pieces else empty)
    series.attrs.update(periods=periods, start_time=offset, record=str(record))
    pattern_vars = {
        "pattern_displacement": (("pattern_boundary",), displacement,
                                 {"units": "m", "long_name": "moving mass at each period start"}),
        "pattern_peak_current": (("pattern",), peak_current,
                                 {"units": "A", "long_name": "largest |current| per pattern"}),
        "pattern_peak_housing_force": (("pattern",), peak_housing,
                                       {"units": "N",
                                        "long_name": "largest |housing force| per pattern"}),
        "pattern_stuck_fraction": (("pattern",), stuck_share,
                                   {"units": "1", "long_name": "share of each pattern stuck"}),
    }
    # No coordinate arrays over the patterns (pattern k starts at k·T, attribute ``period``):
    # with their indexes they would double the memory of a 10^6-pattern record.
    return Result(series.assign(pattern_vars), motor, state)
