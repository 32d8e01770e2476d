"""Lifetime tests: read the monitoring log, find running-in, stable band, drops and failure.

Long-term tests log the mean speed in both actuation directions against operating cycles
(§4.1.3.1, Fig.4.16-4.17, 4.23, 4.26); short tests log the friction coefficient (Fig.4.9),
measured from the moving mass' acceleration during slip (Fig.3.13,
:func:`friction_coefficient_from_acceleration`).

Event detection on a monitored level y(c) (speed or friction coefficient):

- **drops**: sudden falls. At each logged cycle c the median of y over the window before c is
  compared with the median over the window after c; where the level falls by more than
  ``drop_fraction`` (and by more than the noise) the centre of the largest fall is a drop (LT1:
  about 15 -> 10 mm/s just before 3e5 cycles). Medians make one outlier harmless; the window is
  short against the test (default 2 % of its cycles) so slow wear trends (LT1: 20 -> 15 mm/s over
  2.5e5 cycles) are not drops.
- **running-in end**: the knee of a continuous two-segment (hinge) least-squares fit of y over
  the phase before the first drop, the cycle where the running-in transient (the rise or fall of
  the 3rd body layer forming, §4.1.3.2) turns into the slow trend of the stable phase. A hinge
  that does not explain the data significantly better than a single line (F-test) means no
  running-in: the end is the first cycle.
- **stable band**: median +/- 2 robust standard deviations (1.4826 MAD) of y from the running-in
  end to the first drop (or the end of the log).
- **failure**: the first cycle where the running median of y falls below ``failure_fraction``
  of the stable level (a stalled motor reads zero speed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..outputs import save_figure
from ..errors import ConfigError, FileFormatError
from ..tabular import header_cell, read_rows
from ..units import positive, quantity

# Known columns and their SI unit ("" for dimensionless).
COLUMNS = {
    "cycles": "",
    "speed": "m/s",
    "speed_forward": "m/s",
    "speed_backward": "m/s",
    "friction_coefficient": "",
    "force": "N",
}


@dataclass(frozen=True)
class LifetimeLog:
    """A monitoring log: operating cycles and the logged quantities, in SI."""

    name: str
    cycles: np.ndarray
    columns: dict[str, np.ndarray] = field(default_factory=dict)

    def level(self, column: str | None = None) -> tuple[str, np.ndarray]:
        """The monitored level to analyse: ``column``, or by default the mean speed.

        The default is the ``speed`` column, else the mean of |speed_forward| and
        |speed_backward| (the backward speed may be logged negative), else the friction
        coefficient.
        """
        if column is not None:
            if column not in self.columns:
                known = ", ".join(sorted(self.columns)) or "none"
                raise ConfigError(f"column: {self.name} has no column {column!r} (has: {known})")
            return column, self.columns[column]
        if "speed" in self.columns:
            return "speed", self.columns["speed"]
        directions = [
            self.columns[c] for c in ("speed_forward", "speed_backward") if c in self.columns
        ]
        if directions:
            return "mean speed", np.mean(np.abs(directions), axis=0)
        if "friction_coefficient" in self.columns:
            return "friction_coefficient", self.columns["friction_coefficient"]
        raise ConfigError(f"{self.name}: no speed or friction_coefficient column to analyse")


# The LT1 monitoring of Fig.4.16 (§4.1.3.2): the mean speed rises from 15 to 20 mm/s over the
# first 3e4 cycles, falls back to 15 mm/s, drops to about 10 mm/s just before 3e5 cycles and
# stays there until 1e6 cycles.
LT1_START_SPEED = 15e-3  # m/s, Fig.4.16
LT1_PEAK_SPEED = 20e-3  # m/s, Fig.4.16
LT1_RUNNING_IN_END = 3e4  # cycles, §4.1.3.2 "in the first 3 10^4 cycles"
LT1_DROP = 2.9e5  # cycles, assumption: "just before 3 10^5 cycles"
LT1_AFTER_DROP_SPEED = 10e-3  # m/s, §4.1.3.2 "around 10mm/s"
LT1_CYCLES = 1e6  # §4.1.3.2, Fig.4.16
LT1_NOISE = 0.4e-3  # m/s, assumption: the scatter of the monitored speed in Fig.4.16
LT1_BACKWARD_SHARE = 0.9  # assumption: the backward speed a little below the forward one
DROP_WIDTH = 2e3  # cycles, assumption: the drop takes a few thousand cycles
SAMPLE_LOG = Path(__file__).resolve().parent.parent / "data" / "lifetime_LT1_synthetic.csv"
SAMPLE_SEED = 0


def synthetic_lt1_speed(cycles, seed: int = SAMPLE_SEED, noise: float = LT1_NOISE,
                        running_in_end: float = LT1_RUNNING_IN_END,
                        drop: float = LT1_DROP) -> np.ndarray:
    """A forward speed [m/s] shaped like the LT1 monitoring of Fig.4.16 at ``cycles``.

    Linear running-in rise 15 -> 20 mm/s until ``running_in_end``, linear wear back to 15 mm/s
    at ``drop``, a tanh drop (width DROP_WIDTH) to 10 mm/s, then stable; Gaussian noise of
    ``noise`` [m/s] from a generator seeded with ``seed``. Not measured data.
    """
    cycles = np.asarray(cycles, dtype=float)
    rng = np.random.default_rng(seed)
    rise = LT1_START_SPEED + (LT1_PEAK_SPEED - LT1_START_SPEED) * cycles / running_in_end
    fall = LT1_PEAK_SPEED - (LT1_PEAK_SPEED - LT1_START_SPEED) * (cycles - running_in_end) / (
        drop - running_in_end)
    trend = np.where(cycles < running_in_end, rise, fall)
    step = 0.5 * (1 + np.tanh((cycles - drop) / DROP_WIDTH))
    return trend * (1 - step) + LT1_AFTER_DROP_SPEED * step + rng.normal(0.0, noise, cycles.size)


def synthetic_lt1_log(seed: int = SAMPLE_SEED, samples: int = 1000, **shape) -> LifetimeLog:
    """A synthetic LT1-like log (:func:`synthetic_lt1_speed`), both directions, 1e3..1e6 cycles."""
    cycles = np.linspace(1e3, LT1_CYCLES, samples)
    speed = synthetic_lt1_speed(cycles, seed, **shape)
    return LifetimeLog(f"LT1-synthetic-{seed}", cycles,
                       {"speed_forward": speed, "speed_backward": -LT1_BACKWARD_SHARE * speed})


def write_sample_log(path=None) -> Path:
    """Write the shipped sample log (:func:`synthetic_lt1_log` with its fixed seed) to ``path``
    (None: SAMPLE_LOG, the copy in the package's data folder)."""
    log = synthetic_lt1_log()
    lines = ["# SYNTHETIC sample lifetime log, not a measurement: generated by",
             "# stickslip.tribology.lifetime.write_sample_log (seed 0) with the shape of the LT1",
             "# monitoring of Fig.4.16: running-in 15 -> 20 mm/s over 3e4 cycles, wear back to",
             "# 15 mm/s, a drop to 10 mm/s just before 3e5 cycles, 0.4 mm/s noise.",
             "cycles,speed_forward[mm/s],speed_backward[mm/s]"]
    forward, backward = log.columns["speed_forward"], log.columns["speed_backward"]
    lines += [f"{c:.0f},{f * 1e3:.4f},{b * 1e3:.4f}"
              for c, f, b in zip(log.cycles, forward, backward)]
    target = SAMPLE_LOG if path is None else Path(path)
    target.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return target


def read_lifetime_log(path) -> LifetimeLog:
    """Read a lifetime-test CSV log.

    Columns: ``cycles`` (required, strictly increasing), ``speed``, ``speed_forward``,
    ``speed_backward`` [m/s], ``friction_coefficient``, ``force`` [N]. A unit in brackets after a
    name (``speed_forward[mm/s]``) is converted to SI. Empty cells are missing values (NaN); lines
    starting with ``#`` are comments; other columns are ignored.
    """
    source, rows = read_rows(path, "a header with a 'cycles' column")
    header_line, header = rows[0]
    wanted = {}  # column index -> (name, factor to SI)
    for index, cell in enumerate(header):
        parsed = header_cell(cell)
        if not parsed or parsed[0] not in COLUMNS:
            continue
        name, unit = parsed
        if name in (n for n, _ in wanted.values()):
            raise FileFormatError(f"{source}:{header_line}: column {name!r} appears twice")
        wanted[index] = (
            name,
            _factor(unit, COLUMNS[name], f"{source}:{header_line}: column {cell.strip()!r}"),
        )
    if "cycles" not in (name for name, _ in wanted.values()):
        raise FileFormatError(f"{source}:{header_line}: no 'cycles' column")
    values = {name: [] for name, _ in wanted.values()}
    for number, row in rows[1:]:
        for index, (name, factor) in wanted.items():
            cell = row[index].strip() if index < len(row) else ""
            if not cell:
                if name == "cycles":
                    raise FileFormatError(f"{source}:{number}: missing value in column 'cycles'")
                values[name].append(math.nan)
                continue
            try:
                values[name].append(float(cell) * factor)
            except ValueError:
                raise FileFormatError(
                    f"{source}:{number}: column {name!r}: {cell!r} is not a number"
                ) from None
    if not values["cycles"]:
        raise FileFormatError(f"{source}: no data rows")
    cycles = np.array(values.pop("cycles"))
    data_lines = [number for number, _ in rows[1:]]
    bad = np.flatnonzero(~(np.diff(cycles) > 0))
    if bad.size:
        line = data_lines[bad[0] + 1]
        raise FileFormatError(f"{source}:{line}: column 'cycles' must be strictly increasing")
    if not np.all(np.isfinite(cycles)) or cycles[0] < 0:
        raise FileFormatError(f"{source}: column 'cycles' must be finite and >= 0")
    return LifetimeLog(
        name=source.stem,
        cycles=cycles,
        columns={name: np.array(column) for name, column in values.items()},
    )


def _factor(unit: str | None, si_unit: str, name: str) -> float:
    if not unit:
        return 1.0
    if not si_unit:
        raise FileFormatError(f"{name}: takes no unit, got [{unit}]")
    return quantity(f"1 {unit}", si_unit, name)


@dataclass(frozen=True)
class LifetimeEvents:
    """Events found in one monitored level of a lifetime test (cycles; level in SI)."""

    name: str
    column: str
    running_in_end: float
    stable_level: float
    stable_low: float
    stable_high: float
    drops: tuple[float, ...]
    failure: float | None
    last_cycle: float

    def as_dict(self) -> dict:
        """Plain JSON content of the events (SI)."""
        return {
            "name": self.name,
            "column": self.column,
            "running_in_end": self.running_in_end,
            "stable_level": self.stable_level,
            "stable_band": [self.stable_low, self.stable_high],
            "drops": list(self.drops),
            "failure": self.failure,
            "last_cycle": self.last_cycle,
        }


def _window_medians(cycles, level, before: float, after: float, min_samples: int = 1):
    """Median of the finite ``level`` over [c - before, c + after) around each logged cycle c."""
    starts = np.searchsorted(cycles, cycles - before, side="left")
    stops = np.searchsorted(cycles, cycles + after, side="left")
    medians = np.full(cycles.size, math.nan)
    for i, (start, stop) in enumerate(zip(starts, stops)):
        values = level[start:stop]
        values = values[np.isfinite(values)]
        if values.size >= min_samples:
            medians[i] = np.median(values)
    return medians


def _drops(cycles, level, window, fraction, min_samples=3):
    """Cycle of each sudden fall of the level by more than ``fraction`` within ``window``.

    The fall must also exceed 3 noise standard deviations (from the sample-to-sample
    differences), so noise around a near-zero level (a stalled motor) makes no drops.
    """
    before = _window_medians(cycles, level, window, 0.0, min_samples)
    after = _window_medians(cycles, level, 0.0, window, min_samples)
    fall = before - after
    steps = np.diff(level[np.isfinite(level)])
    noise = 1.4826 * np.median(np.abs(steps - np.median(steps))) / math.sqrt(2.0)
    falling = (before > 0) & (fall > fraction * before) & (fall > 3.0 * noise)
    edges = np.flatnonzero(np.diff(np.concatenate([[False], falling, [False]]).astype(int)))
    drops = []
    for start, stop in zip(edges[::2], edges[1::2]):
        # Window medians plateau over half a window either side of a sharp step: take the
        # centre of the cycles within 90 % of the run's largest fall.
        run = fall[start:stop]
        drops.append(float(np.mean(cycles[start:stop][run >= 0.9 * run.max()])))
    return drops


def _hinge_knee(cycles, level, candidates=200, f_critical=25.0):
    """Knee of a continuous two-segment least-squares fit, or cycles[0] if not significant."""
    ok = np.isfinite(level)
    x, y = cycles[ok], level[ok]
    if x.size < 8:
        return float(cycles[0])
    line = np.column_stack([np.ones_like(x), x])
    sse_line = np.sum((y - line @ np.linalg.lstsq(line, y, rcond=None)[0]) ** 2)
    knees = np.unique(x[np.linspace(2, x.size - 3, min(candidates, x.size - 4)).astype(int)])
    best_knee, best_sse = x[0], math.inf
    for knee in knees:
        design = np.column_stack([line, np.maximum(x - knee, 0.0)])
        coefficients = np.linalg.lstsq(design, y, rcond=None)[0]
        sse = np.sum((y - design @ coefficients) ** 2)
        if sse < best_sse:
            best_knee, best_sse = knee, sse
    # F-test of the hinge (2 extra parameters: knee and slope change) against one line.
    if best_sse == 0 or (sse_line - best_sse) / 2.0 / (best_sse / (x.size - 4)) > f_critical:
        return float(best_knee)
    return float(x[0])


def detect_events(
    log: LifetimeLog,
    column: str | None = None,
    drop_fraction: float = 0.2,
    drop_window: float | None = None,
    failure_fraction: float = 0.25,
) -> LifetimeEvents:
    """Running-in end, stable band, drops and failure of one log (method in the module docstring).

    ``drop_window`` [cycles] defaults to 2 % of the last logged cycle.
    """
    positive(drop_fraction, "drop_fraction")
    positive(failure_fraction, "failure_fraction")
    name, level = log.level(column)
    cycles = log.cycles
    if np.count_nonzero(np.isfinite(level)) < 8:
        raise ConfigError(f"{log.name}: {name}: fewer than 8 logged values, nothing to detect")
    window = positive(drop_window, "drop_window") if drop_window is not None else 0.02 * cycles[-1]
    drops = _drops(cycles, level, window, drop_fraction)
    # The running-in and the stable phase end half a window before the first drop's centre.
    before_drop = cycles < (drops[0] - window / 2 if drops else math.inf)
    running_in_end = _hinge_knee(cycles[before_drop], level[before_drop])
    stable = (cycles >= running_in_end) & before_drop & np.isfinite(level)
    stable_level = float(np.median(level[stable]))
    spread = 1.4826 * float(np.median(np.abs(level[stable] - stable_level)))
    smoothed = _window_medians(cycles, level, window / 2, window / 2)
    failed = np.flatnonzero(
        (cycles > running_in_end) & (smoothed < failure_fraction * stable_level)
    )
    return LifetimeEvents(
        name=log.name,
        column=name,
        running_in_end=running_in_end,
        stable_level=stable_level,
        stable_low=stable_level - 2.0 * spread,
        stable_high=stable_level + 2.0 * spread,
        drops=tuple(drops),
        failure=float(cycles[failed[0]]) if failed.size else None,
        last_cycle=float(cycles[-1]),
    )


def compare_tests(logs, column: str | None = None, **detection) -> list[LifetimeEvents]:
    """Detect the events of several logs, for a side-by-side table (:func:`comparison_table`)."""
    return [detect_events(log, column=column, **detection) for log in logs]


def _level_unit(column: str) -> tuple[float, str]:
    return (1e3, "mm/s") if "speed" in column else (1.0, "")


def comparison_table(events) -> str:
    """A plain-text table of running-in end, stable level, first drop and failure per test."""
    header = (
        "test",
        "level",
        "running-in end",
        "stable level",
        "stable band",
        "drop",
        "failure",
        "last",
    )
    rows = [header]
    for event in events:
        scale, unit = _level_unit(event.column)
        rows.append(
            (
                event.name,
                f"{event.column}" + (f" [{unit}]" if unit else ""),
                f"{event.running_in_end:.3g}",
                f"{event.stable_level * scale:.3g}",
                f"{event.stable_low * scale:.3g}-{event.stable_high * scale:.3g}",
                ", ".join(f"{d:.3g}" for d in event.drops) or "-",
                f"{event.failure:.3g}" if event.failure is not None else "-",
                f"{event.last_cycle:.3g}",
            )
        )
    widths = [max(len(row[i]) for row in rows) for i in range(len(header))]
    return "\n".join(
        "  ".join(cell.ljust(w) for cell, w in zip(row, widths)).rstrip() for row in rows
    )


def plot_lifetime(logs, events, path, log_x: bool = False) -> Path:
    """The analysed level against cycles with its events; the friction coefficient below it.

    ``events`` are the :class:`LifetimeEvents` of ``logs`` in the same order. The stable band is
    shaded, the running-in end dashed, drops marked with triangles and failures with crosses. A
    second panel shows the logged friction coefficient when the analysed level is a speed.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    logs, events = list(logs), list(events)
    friction_panel = any(
        "friction_coefficient" in log.columns and event.column != "friction_coefficient"
        for log, event in zip(logs, events)
    )
    figure = Figure(figsize=(8, 6 if friction_panel else 4), layout="constrained")
    FigureCanvasAgg(figure)
    axes = figure.subplots(2 if friction_panel else 1, 1, sharex=True, squeeze=False)[:, 0]
    for index, (log, event) in enumerate(zip(logs, events)):
        colour = f"C{index}"
        _, level = log.level(event.column if event.column in log.columns else None)
        scale, unit = _level_unit(event.column)
        axes[0].plot(log.cycles, level * scale, color=colour, lw=1, label=log.name)
        end = event.drops[0] if event.drops else event.last_cycle
        axes[0].fill_between(
            [event.running_in_end, end],
            event.stable_low * scale,
            event.stable_high * scale,
            color=colour,
            alpha=0.15,
            lw=0,
        )
        axes[0].axvline(event.running_in_end, color=colour, ls="--", lw=1)
        for cycle, marker in [(c, "v") for c in event.drops] + [(event.failure, "X")]:
            if cycle is not None:
                value = np.interp(cycle, log.cycles, level) * scale
                axes[0].plot(cycle, value, marker, color=colour, ms=9)
        axes[0].set_ylabel(f"{event.column} [{unit}]" if unit else event.column)
        if friction_panel and "friction_coefficient" in log.columns:
            axes[1].plot(
                log.cycles, log.columns["friction_coefficient"], color=colour, lw=1, label=log.name
            )
    if friction_panel:
        axes[1].set_ylabel("friction coefficient")
    for axis in axes:
        axis.grid(True, alpha=0.3)
        axis.legend(loc="best", fontsize="small")
        if log_x:
            axis.set_xscale("log")
    axes[-1].set_xlabel("operating cycles (dashed: running-in end, v: drop, X: failure)")
    return save_figure(figure, path)


@dataclass(frozen=True)
class FrictionEstimate:
    """Friction coefficient from the slip plateaus of the moving mass' acceleration (Fig.3.13)."""

    friction_coefficient: float  # duration-weighted mean over the plateaus
    plateau_coefficients: np.ndarray
    plateau_starts: np.ndarray  # s
    plateau_ends: np.ndarray  # s


def friction_coefficient_from_acceleration(
    time,
    acceleration,
    moving_mass: float,
    normal_force: float,
    level_fraction: float = 0.5,
    flatness: float = 0.15,
    smoothing: int = 5,
    min_duration: float | None = None,
) -> FrictionEstimate:
    """mu = m |a| / F_N over the slip plateaus of the moving mass' acceleration (Fig.3.13).

    During slip friction is the only tangential force on the moving mass (Eq.1.12), so its
    acceleration is constant at mu_d F_N / m: "as soon as relative displacement occurs between
    OM and MM, acceleration of the MM is considered as constant" (Fig.3.13). Plateaus are the runs
    of one sign where the smoothed |a| (moving average over ``smoothing`` samples) exceeds
    ``level_fraction`` of its 99th percentile, that last at least ``min_duration`` (default 5
    samples) and whose relative spread (robust std / median of the smoothed |a|) is below
    ``flatness``; stick phases, where the moving mass follows the oscillating mass, fall below.
    """
    positive(moving_mass, "moving_mass")
    positive(normal_force, "normal_force")
    time = np.asarray(time, dtype=float)
    acceleration = np.asarray(acceleration, dtype=float)
    if time.ndim != 1 or time.shape != acceleration.shape or time.size < 2 * smoothing:
        raise ConfigError("acceleration: expected 1-D time and acceleration arrays of equal length")
    if not (np.all(np.isfinite(acceleration)) and np.all(np.diff(time) > 0)):
        raise ConfigError("acceleration: needs finite values and strictly increasing time")
    step = float(np.median(np.diff(time)))
    min_duration = 5 * step if min_duration is None else positive(min_duration, "min_duration")
    smoothed = np.convolve(acceleration, np.ones(smoothing) / smoothing, mode="same")
    magnitude = np.abs(smoothed)
    high = magnitude >= level_fraction * np.percentile(magnitude, 99)
    sign = np.sign(smoothed) * high
    boundaries = np.flatnonzero(np.diff(sign) != 0) + 1
    coefficients, starts, ends, durations = [], [], [], []
    for run in np.split(np.arange(time.size), boundaries):
        if sign[run[0]] == 0 or time[run[-1]] - time[run[0]] + step < min_duration:
            continue
        # Drop the smoothing's ramps at both ends before judging flatness.
        core = run[smoothing // 2 : run.size - smoothing // 2] if run.size > smoothing else run
        level = np.median(magnitude[core])
        spread = 1.4826 * np.median(np.abs(magnitude[core] - level))
        if spread > flatness * level:
            continue
        coefficients.append(moving_mass * np.median(np.abs(acceleration[core])) / normal_force)
        starts.append(time[run[0]])
        ends.append(time[run[-1]])
        durations.append(time[run[-1]] - time[run[0]] + step)
    if not coefficients:
        raise ConfigError("acceleration: no slip plateau found (constant-acceleration phase)")
    coefficients = np.array(coefficients)
    return FrictionEstimate(
        friction_coefficient=float(np.average(coefficients, weights=durations)),
        plateau_coefficients=coefficients,
        plateau_starts=np.array(starts),
        plateau_ends=np.array(ends),
    )
