"""Steady-state speed of many motors at once through the batch kernel.

Each motor runs from rest, one drive period at a time, for five decay times of its slowest stuck
mode and then ``measure_periods`` more (the settling bound); with ``converged_spread`` (e.g.
:data:`CONVERGED_SPREAD`) it stops earlier, as soon as the moving mass' steps of its last
``measure_periods`` periods agree within that fraction (its per-pattern step has converged).
Only the moving mass' position at period boundaries is kept, so thousands of design points cost
little memory. The motors may differ in anything (structure, masses, drive), not only in the
drive settings.

The preparation is shared across the batch instead of compiling each motor on its own
(:func:`stickslip.compile.compile_motor`): the time grid and the applied voltage are computed
over three periods once per drive and grid (the grid is periodic; the first two periods hold
the amplifier's start from 0 V, every later one is the third), and the exact discretisations of
all the cases of one topology come from one stacked call
(:func:`stickslip.compile.discretise_stack`). The kernel is the fixed-step stepper of
:func:`stickslip.simulate.simulate` (``kernel.integrator._run``) chained period by period from
each period's end state, which is the same run to rounding (a run continues exactly), so a
case's positions equal ``simulate(motor, periods)``'s at the period ends; cases run in numba's
threads (``prange``, ``NUMBA_NUM_THREADS``), and the next chunk of :data:`CHUNK` cases is
prepared while the kernel, which releases the GIL, runs this one. Threads rather than the sweep
engine's processes: a worker process costs seconds to start and load the compiled kernels, more
than a thousand cases take in all.

What is left is the kernel (``benchmarks/bench_scale.py --only batch``): SPA35XS settles in
9 periods of 600 automatic steps, ≈ 5300 steps a case; its steps never agree within 0.2 %
earlier, so stopping on convergence rarely saves a period there.
"""

from __future__ import annotations

import concurrent.futures
import math
import numbers
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from ..compile import (_segments, automatic_step, check_amplifier, discretise_stack,
                       drive_voltage, input_corners, linear_part, stuck_poles, stuck_system,
                       time_grid, topology_key)
from ..errors import AmplifierLimitError, ConfigError
from ..kernel import integrator
from ..kernel.cache import drop_stale_cache
from ..kernel.integrator import OK, _run
from ..limits import CASES, STEPS, guard
from ..motor import Motor
from ..threads import one_blas_thread
from ..units import expect

drop_stale_cache(__file__, integrator.__file__)

MEASURE_PERIODS = 3
SETTLING_DECAY_TIMES = 5.0
# The slip's own transient is no stuck mode: from rest SPA35XS (casing Q 2, its stuck modes
# decayed within 3 patterns) still steps 0.3 % short after 3 + 3 patterns, within 0.1 % after
# 6 + 3 (against 60-pattern runs). So a run settles for at least this many patterns.
MIN_SETTLING_PERIODS = 6
MAX_PERIODS = 200
STEADY_SPREAD = 0.05  # relative spread of the measured steps that still counts as steady
# A spread of the last ``measure_periods`` steps that stops a case early (opt-in: the
# default runs every case to its settling bound, so that both senses of a symmetric motor stop
# at the same period). Their mean is then within 0.1 % of a long run's step (SPA-noise under
# x² at 800 Hz: 0.06 % at 0.2 %, 0.16 % at 0.5 %, 0.44 % at 1 % against 80 periods).
CONVERGED_SPREAD = 0.002
# Periods whose applied voltage is tabulated on their own: the amplifier's start from 0 V
# (initial slew windows) reaches into the second period at most; every later period is the
# third one's.
LEAD_PERIODS = 2


@dataclass(frozen=True)
class SteadySpeed:
    """Steady speed of one motor of a batch, and how the run went."""

    mean_speed: float  # [m/s], signed, NaN when the run failed
    step_size: float  # [m] per period, signed
    steady: bool  # the measured steps agree within STEADY_SPREAD
    periods: int  # periods simulated
    status: str  # "ok", "amplifier" (cannot follow), or the simulation error


def settling_periods(motor: Motor) -> int:
    """Periods to settle from rest: five decay times of the slowest stuck mode, at least
    :data:`MIN_SETTLING_PERIODS`."""
    return _settling(stuck_poles(motor), motor.drive.period)


def _settling(poles: np.ndarray, period: float) -> int:
    decaying = -poles.real[poles.real < 0]
    slowest = 1.0 / decaying.min() if decaying.size else 0.0
    return max(MIN_SETTLING_PERIODS, math.ceil(SETTLING_DECAY_TIMES * slowest / period))


@njit(parallel=True, cache=True, nogil=True)
def _run_periods(step_set, steps_per_period, tables, h_values, Phi, Gp0, Gp1, Gc0, G_hold, Ge,
                 Cv, Cx, piezo, x0, law_ids, params, normal_force, normal_source, position,
                 limit, measure, converged_spread, positions, periods, status, failed):
    """Each case (prange) one period at a time from rest (``_run`` chained by its end state),
    the moving mass' position at each period's end into ``positions``, until its last
    ``measure`` steps agree within ``converged_spread`` or ``limit`` periods are run."""
    count, n = x0.shape
    nc = law_ids.shape[1]
    for c in prange(count):
        per = steps_per_period[c]
        contact_state = np.zeros((4, nc))
        stuck = np.ones(nc, dtype=np.bool_)
        x = x0[c].copy()
        x_end = np.empty(n)
        x_out = np.empty((2, n))
        force_out = np.empty((2, nc))
        z_out = np.empty((2, nc))
        done = np.zeros(1, dtype=np.int64)
        positions[c, 0] = x[position[c]]
        for p in range(limit[c]):
            table = min(p, tables[c] - 1)
            outcome, k = _run(step_set[c, :per], per, h_values[c], Phi[c], Gp0[c], Gp1[c],
                              Gc0[c], G_hold[c], Ge[c], Cv[c], Cx[c], piezo[c, table, :per + 1],
                              x, law_ids[c], params[c], normal_force[c], normal_source[c], per,
                              x_out, force_out, z_out, contact_state, stuck, x_end, done)
            if outcome != OK:
                status[c] = outcome
                failed[c] = p * per + k
                break
            x[:] = x_end
            positions[c, p + 1] = x[position[c]]
            periods[c] = p + 1
            if p + 1 > measure:  # the first period (from rest) is never measured
                low, high, total = np.inf, -np.inf, 0.0
                for j in range(p + 1 - measure, p + 1):
                    step = positions[c, j + 1] - positions[c, j]
                    low, high, total = min(low, step), max(high, step), total + step
                if high - low < converged_spread * max(abs(total / measure), 1e-15):
                    break


def _hashable(key):
    try:
        hash(key)
    except TypeError:
        return None
    return key


class _Shared:
    """What cases of one drive share: amplifier check, segments of a period, grid and voltage
    tables."""

    def __init__(self):
        self.amplifier, self.segments, self.tables = {}, {}, {}

    def check_amplifier(self, motor: Motor) -> None:
        key = _hashable((motor.drive, motor.amplifier, motor.actuator.capacitance))
        if key is None:
            return check_amplifier(motor)
        if key not in self.amplifier:
            try:
                check_amplifier(motor)
                self.amplifier[key] = None
            except AmplifierLimitError as error:
                self.amplifier[key] = error
        if self.amplifier[key] is not None:
            raise self.amplifier[key]

    def step_counts(self, motor: Motor, h: float):
        """(drive key, input corners, steps of each segment of a period at step ``h``), as
        compile.time_grid counts them."""
        drive = motor.drive
        key = _hashable((drive, motor.amplifier, motor.actuator.capacitance,
                         motor.actuator.contraction_force_ratio))
        known = self.segments.get(key) if key is not None else None
        if known is None:
            corners = input_corners(motor)
            known = corners, _segments(drive, drive.period, corners)[0]
            if key is not None:
                self.segments[key] = known
        corners, lengths = known
        return key, corners, np.maximum(1.0, np.ceil(lengths / h - 1e-9))  # as _segments

    def grid_and_voltage(self, motor: Motor, h: float, periods: int, key, corners, counts):
        """The time grid over ``periods`` periods at step ``h`` and the applied voltage on it
        (compile.time_grid, compile.drive_voltage), shared by the cases of one drive whose
        segments get the same step counts (then their grids are the same)."""
        key = None if key is None else (key, periods, counts.tobytes())
        shared = self.tables.get(key) if key is not None else None
        if shared is None:
            grid = time_grid(motor.drive, periods, h, corners)
            shared = grid, drive_voltage(motor, grid)[1]
            if key is not None:
                self.tables[key] = shared
        return shared


@dataclass
class _Case:
    index: int
    motor: Motor
    part: object
    grid: object
    inputs: np.ndarray  # (tables, steps per period + 1, driving inputs)
    limit: int


def _settling_limits(motors, parts, measure_periods: int) -> list[int]:
    """Periods each case may run: :func:`settling_periods` + ``measure_periods`` (at most
    MAX_PERIODS), the stuck systems' eigenvalues of each state size in one stacked call."""
    systems = [stuck_system(motor, part) for motor, part in zip(motors, parts)]
    limits = [0] * len(motors)
    for size in {a.shape[0] for a in systems}:
        members = [i for i, a in enumerate(systems) if a.shape[0] == size]
        poles = np.linalg.eigvals(np.stack([systems[i] for i in members]))
        for row, i in enumerate(members):
            limits[i] = min(MAX_PERIODS, _settling(poles[row], motors[i].drive.period)
                            + measure_periods)
    return limits


def _prepare(motors, measure_periods: int, results: list) -> list[_Case]:
    """Linear part, step, grid and input tables of each case; a case that cannot run gets its
    result in ``results`` here (amplifier, configuration)."""
    shared, ready = _Shared(), []
    for index, motor in enumerate(motors):
        expect(motor, Motor, f"motors[{index}]")
        try:
            shared.check_amplifier(motor)
            ready.append((index, motor, linear_part(motor)))
        except AmplifierLimitError:
            results[index] = SteadySpeed(math.nan, math.nan, False, 0, "amplifier")
        except ConfigError as error:
            results[index] = SteadySpeed(math.nan, math.nan, False, 0, str(error))
    if not ready:
        return []
    indices, motors, parts = zip(*ready)
    cases = []
    for index, motor, part, limit in zip(indices, motors, parts,
                                         _settling_limits(motors, parts, measure_periods)):
        try:
            h = automatic_step(motor, part)
            key, corners, counts = shared.step_counts(motor, h)
            guard(STEPS, limit * float(counts.sum()),  # = compile.planned_steps
                  f"motors[{index}]: {limit} periods at a step of {h:.3g} s")
            external = part.B_external is not None
            # A time-varying external load is not periodic: each period gets its own table.
            tables = limit if external else LEAD_PERIODS + 1
            grid, voltage = shared.grid_and_voltage(motor, h, tables, key, corners, counts)
            piezo = motor.actuator.piezo_force(voltage, motor.drive.amplitude)
            inputs = piezo[:, None]
            if external:
                inputs = np.column_stack([piezo, motor.slider.load.external_force(grid.time)])
        except ConfigError as error:
            results[index] = SteadySpeed(math.nan, math.nan, False, 0, str(error))
            continue
        per = grid.steps_per_period
        rows = np.arange(tables)[:, None] * per + np.arange(per + 1)[None, :]
        cases.append(_Case(index, motor, part, grid, inputs[rows], limit))
    return cases


def _stack(cases: list[_Case]) -> dict:
    """Arrays of cases of one topology (compile.topology_key), padded to common step counts,
    step sets and tables (never used), with their discretisations from one stacked call."""
    count = len(cases)
    n, nc = cases[0].part.A.shape[0], cases[0].part.law_ids.size
    sets = max(c.grid.h_values.size for c in cases)
    per = max(c.grid.steps_per_period for c in cases)
    tables = max(c.inputs.shape[0] for c in cases)
    q = cases[0].inputs.shape[2]
    arrays = {
        "step_set": np.zeros((count, per), dtype=np.int64),
        "steps_per_period": np.zeros(count, dtype=np.int64),
        "tables": np.zeros(count, dtype=np.int64),
        "h_values": np.ones((count, sets)),
        "Cv": np.zeros((count, nc, n)),
        "Cx": np.zeros((count, nc, n)),
        "piezo": np.zeros((count, tables, per + 1, q)),
        "x0": np.zeros((count, n)),
        "law_ids": np.zeros((count, nc), dtype=np.int64),
        "params": np.zeros((count, nc, cases[0].part.law_params.shape[1])),
        "normal_force": np.ones((count, nc)),
        "normal_source": np.full((count, nc), -1, dtype=np.int64),
        "position": np.zeros(count, dtype=np.int64),
        "limit": np.zeros(count, dtype=np.int64),
    }
    for i, c in enumerate(cases):
        ki, ti = c.grid.steps_per_period, c.inputs.shape[0]
        arrays["step_set"][i, :ki] = c.grid.step_set[:ki]
        arrays["steps_per_period"][i] = ki
        arrays["tables"][i] = ti
        arrays["h_values"][i, :c.grid.h_values.size] = c.grid.h_values
        arrays["Cv"][i] = c.part.C_relative
        arrays["Cx"][i] = c.part.C_relative_position
        arrays["x0"][i] = c.part.initial_state
        arrays["piezo"][i, :ti, :ki + 1] = c.inputs
        arrays["law_ids"][i] = c.part.law_ids
        arrays["params"][i] = c.part.law_params
        arrays["normal_force"][i] = c.part.normal_force
        arrays["normal_source"][i] = c.part.normal_source
        arrays["position"][i] = c.part.state_names.index("moving_displacement")
        arrays["limit"][i] = c.limit
        # Padded sets repeat the case's first step length (valid, never used).
        arrays["h_values"][i, c.grid.h_values.size:] = c.grid.h_values[0]
    matrices = discretise_stack([c.part for c in cases], arrays["h_values"])
    for name, value in zip(("Phi", "Gp0", "Gp1", "Gc0", "G_hold", "Ge"), matrices):
        arrays[name] = value
    return arrays


# Cases prepared (Python, one core) while the kernel runs the previous chunk in its threads.
CHUNK = 200


def _run_chunk(cases: list[_Case], arrays: dict, measure_periods: int,
               converged_spread: float):
    count = len(cases)
    positions = np.full((count, int(arrays["limit"].max()) + 1), np.nan)
    periods = np.zeros(count, dtype=np.int64)
    status = np.zeros(count, dtype=np.int64)
    failed = np.zeros(count, dtype=np.int64)
    _run_periods(arrays["step_set"], arrays["steps_per_period"], arrays["tables"],
                 arrays["h_values"], arrays["Phi"], arrays["Gp0"], arrays["Gp1"], arrays["Gc0"],
                 arrays["G_hold"], arrays["Ge"], arrays["Cv"], arrays["Cx"], arrays["piezo"],
                 arrays["x0"], arrays["law_ids"], arrays["params"], arrays["normal_force"],
                 arrays["normal_source"], arrays["position"], arrays["limit"], measure_periods,
                 converged_spread, positions, periods, status, failed)
    return cases, positions, periods, status


def _batch_runs(motors, measure_periods: int, converged_spread: float, results: list):
    """Yield (cases, positions, periods, status) chunk by chunk; the next chunk is prepared
    while the kernel (which releases the GIL) runs this one."""
    if isinstance(measure_periods, bool) or not isinstance(measure_periods, int) \
            or measure_periods < 1:
        raise ConfigError(f"measure_periods must be an integer >= 1, got {measure_periods!r:.40}")
    if isinstance(converged_spread, bool) or not isinstance(converged_spread, numbers.Real) \
            or not 0.0 <= converged_spread < 1.0:
        raise ConfigError(f"converged_spread must be in [0, 1), got {converged_spread!r:.40}")
    spread = float(converged_spread)
    guard(CASES, len(motors), "motors")
    with concurrent.futures.ThreadPoolExecutor(max_workers=1) as pool:
        running = None
        for first in range(0, len(motors), CHUNK):
            chunk = motors[first:first + CHUNK]
            part_results = [None] * len(chunk)
            with one_blas_thread():
                cases = _prepare(chunk, measure_periods, part_results)
                # One kernel call per topology: padding a contact would run a law on zeros.
                groups: dict = {}
                for case in cases:
                    case.index += first
                    groups.setdefault(topology_key(case.part), []).append(case)
                stacked = [(group, _stack(group)) for group in groups.values()]
            results[first:first + len(chunk)] = part_results
            for group, arrays in stacked:
                if running is not None:
                    yield running.result()
                running = pool.submit(_run_chunk, group, arrays, measure_periods, spread)
        if running is not None:
            yield running.result()


def period_positions(motors: list[Motor], measure_periods: int = MEASURE_PERIODS,
                     converged_spread: float = 0.0) -> list[np.ndarray | None]:
    """The moving mass' position [m] at each period end of each motor's batch run (periods
    run + 1 values from rest, the run stopped as :func:`steady_speeds` stops it), None for a
    motor that could not run or whose run failed."""
    motors = list(motors)
    results: list = [None] * len(motors)
    out: list[np.ndarray | None] = [None] * len(motors)
    for cases, positions, periods, status in _batch_runs(motors, measure_periods,
                                                         converged_spread, results):
        for k, case in enumerate(cases):
            if status[k] == OK:
                out[case.index] = positions[k, :periods[k] + 1].copy()
    return out


def steady_speeds(motors: list[Motor], measure_periods: int = MEASURE_PERIODS,
                  converged_spread: float = 0.0) -> list[SteadySpeed]:
    """Steady-state mean speed of each motor, all in the batch kernel: each runs from rest to
    its settling bound (:func:`settling_periods` + ``measure_periods``), or with
    ``converged_spread`` > 0 (e.g. :data:`CONVERGED_SPREAD`) only until its last
    ``measure_periods`` steps agree within that fraction."""
    motors = list(motors)
    results: list[SteadySpeed | None] = [None] * len(motors)
    for cases, positions, periods, status in _batch_runs(motors, measure_periods,
                                                         converged_spread, results):
        for k, case in enumerate(cases):
            if status[k] != OK:
                results[case.index] = SteadySpeed(math.nan, math.nan, False, int(periods[k]),
                                                  "simulation failed")
                continue
            steps = np.diff(positions[k, periods[k] - measure_periods:periods[k] + 1])
            mean_step = float(np.mean(steps))
            spread = float(np.ptp(steps)) / max(abs(mean_step), 1e-15)
            results[case.index] = SteadySpeed(mean_step / case.motor.drive.period, mean_step,
                                              bool(spread < STEADY_SPREAD), int(periods[k]),
                                              "ok")
    return results
