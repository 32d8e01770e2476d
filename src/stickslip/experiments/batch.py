"""Steady-state speed of many motors at once through the batch kernel.

Each motor runs from rest for enough periods to settle (five decay times of its slowest stuck
mode) and then ``measure_periods`` more; only the moving mass' position at period boundaries is
kept, so thousands of design points cost little memory. The motors may differ in anything
(structure, masses, drive), not only in the drive settings.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..compile import CompiledMotor, linear_part_key, compile_motor, linear_part, stuck_system
from ..errors import AmplifierLimitError, ConfigError
from ..kernel.integrator import OK, integrate_batch
from ..motor import Motor
from ..threads import one_blas_thread

MEASURE_PERIODS = 3
SETTLING_DECAY_TIMES = 5.0
MAX_PERIODS = 200
STEADY_SPREAD = 0.05  # relative spread of the measured steps that still counts as steady


@dataclass(frozen=True)
class SteadySpeed:
    """Steady speed of one motor of a batch, and how the run went."""

    mean_speed: float  # [m/s], signed, NaN when the run failed
    step_size: float  # [m] per period, signed
    steady: bool  # the measured steps agree within STEADY_SPREAD
    periods: int  # periods simulated
    status: str  # "ok", "amplifier" (cannot follow), or the simulation error


def settling_periods(motor: Motor) -> int:
    """Periods to settle from rest: five decay times of the slowest stuck mode, at least 1."""
    poles = _stuck_poles(motor)
    decaying = -poles.real[poles.real < 0]
    slowest = 1.0 / decaying.min() if decaying.size else 0.0
    return max(1, math.ceil(SETTLING_DECAY_TIMES * slowest / motor.drive.period))


_POLES: dict = {}


def _stuck_poles(motor: Motor) -> np.ndarray:
    """Eigenvalues of the stuck system (the drive does not enter: kept per linear part)."""
    key = linear_part_key(motor)
    poles = _POLES.get(key) if key is not None else None
    if poles is None:
        with one_blas_thread():
            poles = np.linalg.eigvals(stuck_system(motor, linear_part(motor)))
        if key is not None:
            if len(_POLES) >= 32:
                _POLES.clear()
            _POLES[key] = poles
    return poles


def _stack(compiled: list[CompiledMotor]) -> dict:
    """Pad the compiled cases to common shapes (extra steps are never run)."""
    count = len(compiled)
    n = max(c.part.A.shape[0] for c in compiled)
    nc = max(c.part.law_ids.size for c in compiled)
    sets = max(c.grid.h_values.size for c in compiled)
    steps = max(c.grid.step_set.size for c in compiled)
    inputs = max(c.inputs.reshape(c.inputs.shape[0], -1).shape[1] for c in compiled)
    cases = {
        "step_set": np.zeros((count, steps), dtype=np.int64),
        "n_steps": np.zeros(count, dtype=np.int64),
        "h_values": np.ones((count, sets)),
        "Phi": np.zeros((count, sets, n, n)),
        "Gp0": np.zeros((count, sets, n, inputs)),
        "Gp1": np.zeros((count, sets, n, inputs)),
        "Gc0": np.zeros((count, sets, n, nc)),
        "G_hold": np.zeros((count, sets, n, nc)),
        "Ge": np.zeros((count, sets, n)),
        "Cv": np.zeros((count, nc, n)),
        "Cx": np.zeros((count, nc, n)),
        "piezo": np.zeros((count, steps + 1, inputs)),
        "x0": np.zeros((count, n)),
        "law_ids": np.zeros((count, nc), dtype=np.int64),
        "params": np.zeros((count, nc, compiled[0].part.law_params.shape[1])),
        "normal_force": np.ones((count, nc)),
        "normal_source": np.full((count, nc), -1, dtype=np.int64),
        "stride": np.zeros(count, dtype=np.int64),
    }
    for i, c in enumerate(compiled):
        ni, nci = c.part.A.shape[0], c.part.law_ids.size
        si, ki = c.grid.h_values.size, c.grid.step_set.size
        cases["step_set"][i, :ki] = c.grid.step_set
        cases["n_steps"][i] = ki
        cases["h_values"][i, :si] = c.grid.h_values
        Phi, Gp0, Gp1, Gc0, G_hold, Ge = c.matrices
        cases["Phi"][i, :si, :ni, :ni] = Phi
        qi = c.inputs.reshape(ki + 1, -1).shape[1]  # piezo force (+ external slider force)
        cases["Gp0"][i, :si, :ni, :qi] = Gp0.reshape(si, ni, qi)
        cases["Gp1"][i, :si, :ni, :qi] = Gp1.reshape(si, ni, qi)
        cases["Gc0"][i, :si, :ni, :nci] = Gc0
        cases["G_hold"][i, :si, :ni, :nci] = G_hold
        cases["Ge"][i, :si, :ni] = Ge
        cases["Cv"][i, :nci, :ni] = c.part.C_relative
        cases["Cx"][i, :nci, :ni] = c.part.C_relative_position
        cases["x0"][i, :ni] = c.part.initial_state
        cases["normal_source"][i, :nci] = c.part.normal_source
        cases["piezo"][i, :ki + 1, :qi] = c.inputs.reshape(ki + 1, qi)
        cases["law_ids"][i, :nci] = c.part.law_ids
        cases["params"][i, :nci] = c.part.law_params
        cases["normal_force"][i, :nci] = c.part.normal_force
        cases["stride"][i] = c.grid.steps_per_period
    return cases


def steady_speeds(motors: list[Motor], measure_periods: int = MEASURE_PERIODS) -> list[SteadySpeed]:
    """Steady-state mean speed of each motor (one batch-kernel call for all)."""
    results: list[SteadySpeed | None] = [None] * len(motors)
    compiled, where, periods = [], [], []
    for index, motor in enumerate(motors):
        total = min(MAX_PERIODS, settling_periods(motor) + measure_periods)
        try:
            compiled.append(compile_motor(motor, total))
        except AmplifierLimitError:
            results[index] = SteadySpeed(math.nan, math.nan, False, 0, "amplifier")
            continue
        except ConfigError as error:
            results[index] = SteadySpeed(math.nan, math.nan, False, 0, str(error))
            continue
        where.append(index)
        periods.append(total)
    if compiled:
        rows = max(periods) + 1
        x, _, _, status, _ = integrate_batch(_stack(compiled), rows)
        for k, index in enumerate(where):
            c = compiled[k]
            if status[k] != OK:
                results[index] = SteadySpeed(math.nan, math.nan, False, periods[k],
                                             "simulation failed")
                continue
            moving = c.part.state_names.index("moving_displacement")  # not the last states
            position = x[k, : periods[k] + 1, moving]
            steps = np.diff(position[-measure_periods - 1:])
            mean_step = float(np.mean(steps))
            spread = float(np.ptp(steps)) / max(abs(mean_step), 1e-15)
            results[index] = SteadySpeed(mean_step / motors[index].drive.period, mean_step,
                                         bool(spread < STEADY_SPREAD), periods[k], "ok")
    return results
