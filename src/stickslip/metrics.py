"""Motor metrics from a simulated Dataset: small pure functions.

All take the Dataset of :func:`stickslip.simulate` (variables over ``time``, attribute ``period``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import xarray as xr

STEADY_TOLERANCE = 0.02  # relative change of the step size between periods that counts as steady


def period_samples(dataset: xr.Dataset, variable: str = "moving_displacement") -> np.ndarray:
    """``variable`` at each period boundary t = k·T (k = 0..periods); a streamed run
    (:mod:`stickslip.streaming`) has the moving mass' as ``pattern_displacement``."""
    if variable == "moving_displacement" and "pattern_displacement" in dataset:
        return dataset["pattern_displacement"].values
    period = float(dataset.attrs["period"])
    periods = int(dataset.attrs["periods"])
    boundaries = np.arange(periods + 1) * period
    return np.interp(boundaries, dataset["time"].values, dataset[variable].values)


def step_sizes(dataset: xr.Dataset) -> np.ndarray:
    """Signed displacement of the moving mass over each drive period [m]."""
    return np.diff(period_samples(dataset))


def steady_state_start(steps: np.ndarray, tolerance: float = STEADY_TOLERANCE) -> int | None:
    """First period from which every step stays within ``tolerance`` of the final steps' mean.

    None if the last periods themselves are not steady (the run is too short).
    """
    steps = np.asarray(steps, dtype=float)
    if steps.size < 3:
        return None
    reference = np.mean(steps[-max(2, steps.size // 4):])
    scale = max(abs(reference), 1e-12)
    off = np.abs(steps - reference) > tolerance * scale + 1e-12
    if off[-1]:
        return None
    outside = np.nonzero(off)[0]
    return 0 if outside.size == 0 else int(outside[-1] + 1)


def mean_speed(dataset: xr.Dataset) -> float:
    """Mean speed of the moving mass in steady state [m/s] (last quarter if never steady)."""
    steps = step_sizes(dataset)
    start = steady_state_start(steps)
    if start is None or start >= steps.size:
        start = steps.size - max(1, steps.size // 4)
    return float(np.mean(steps[start:]) / float(dataset.attrs["period"]))


def asymmetry(forward_speed: float, backward_speed: float) -> float:
    """(|v+| - |v-|) / ((|v+| + |v-|)/2): 0 for a symmetric motor (§2.2.3.3)."""
    a, b = abs(forward_speed), abs(backward_speed)
    total = a + b
    return 0.0 if total == 0 else 2.0 * (a - b) / total


def peak_current(dataset: xr.Dataset) -> float:
    """Largest |i| drawn by the piezo capacitance [A]."""
    return _peak(dataset, "current")


def _peak(dataset: xr.Dataset, variable: str) -> float:
    """Largest |variable| of the run (a streamed run keeps it per pattern)."""
    if f"pattern_peak_{variable}" in dataset:
        return float(np.max(dataset[f"pattern_peak_{variable}"].values))
    return float(np.max(np.abs(dataset[variable].values)))


def free_oscillation_frequency(dataset: xr.Dataset) -> float:
    """Dominant free-oscillation frequency [Hz]: attribute ``free_oscillation_frequency``.

    It is the mode the oscillating mass rings in while the moving mass sticks (Fig.5.6: about
    2400 Hz on SPA35XS), computed when the run is set up (see
    :func:`stickslip.compile.stuck_modes`).
    """
    return float(dataset.attrs["free_oscillation_frequency"])


SLIP_VELOCITY = 1e-2  # [m/s] relative velocity that marks the stick-to-slip transition


def separations(dataset: xr.Dataset) -> dict:
    """Contact separations of a run with a normal degree of freedom (impact mode, Fig.4.5).

    Per period after the first: the number of separations (the normal force falling to zero),
    and the delay of each period's first separation after its stick-to-slip transition (the
    relative velocity first exceeding SLIP_VELOCITY in the direction of the motion).
    """
    time = dataset["time"].values
    normal = dataset["normal_force"].values
    relative = (dataset["moving_velocity"].values - dataset["oscillating_velocity"].values
                ) * int(dataset.attrs["direction"])
    period = float(dataset.attrs["period"])
    starts = time[1:][(normal[1:] <= 0.0) & (normal[:-1] > 0.0)]
    slips = time[1:][(relative[1:] > SLIP_VELOCITY) & (relative[:-1] <= SLIP_VELOCITY)]
    counts, delays = [], []
    for k in range(1, int(dataset.attrs["periods"])):
        low, high = k * period, (k + 1) * period
        inside = starts[(starts >= low) & (starts < high)]
        counts.append(inside.size)
        slip = slips[(slips >= low) & (slips < high)]
        if inside.size and slip.size:
            delays.append(inside[0] - slip[0])
    return {
        "separations_per_period": float(np.mean(counts)) if counts else 0.0,
        "delay_after_slip": float(np.mean(delays)) if delays else float("nan"),
        "separated_fraction": float(np.mean(normal <= 0.0)),
    }


# |v_rel| below this share of the cycle's peak oscillating-mass velocity counts as stuck: a slip
# that only crosses zero relative velocity spends ~4e-3/2π ≈ 0.06 % of a sine cycle below it.
STUCK_VELOCITY_SHARE = 1e-3


def stuck_shares(time, moving_velocity, oscillating_velocity, period: float,
                 periods: int) -> np.ndarray:
    """Fraction of each of ``periods`` drive periods (from ``time`` 0) during which the moving
    mass sticks to the oscillating mass: |v_MM − v_OM| below STUCK_VELOCITY_SHARE of that
    period's peak |v_OM| at both ends of a step (a sample that only passes through zero relative
    velocity is no stick), time-weighted."""
    time = np.asarray(time)
    relative = np.abs(np.asarray(moving_velocity) - np.asarray(oscillating_velocity))
    shaft = np.abs(np.asarray(oscillating_velocity))
    dt = np.diff(time)
    cycle = np.minimum((time[:-1] / period + 1e-9).astype(np.int64), periods - 1)
    peak = np.zeros(periods)
    np.maximum.at(peak, cycle, shaft[:-1])
    threshold = STUCK_VELOCITY_SHARE * np.maximum(peak, 1e-12)[cycle]
    stuck = (relative[:-1] < threshold) & (relative[1:] < threshold)
    total = np.bincount(cycle, weights=dt, minlength=periods)
    stuck_time = np.bincount(cycle, weights=dt * stuck, minlength=periods)
    return np.divide(stuck_time, total, out=np.zeros(periods), where=total > 0)


def stuck_fractions(dataset: xr.Dataset) -> np.ndarray:
    """Fraction of each drive period the moving mass sticks (:func:`stuck_shares`): near 0 in
    slip-slip (§6.2.4, Fig.2.7), a large share in stick-slip. A streamed run keeps it per
    pattern."""
    if "pattern_stuck_fraction" in dataset:
        return dataset["pattern_stuck_fraction"].values
    return stuck_shares(dataset["time"].values, dataset["moving_velocity"].values,
                        dataset["oscillating_velocity"].values, float(dataset.attrs["period"]),
                        int(dataset.attrs["periods"]))


def summary(dataset: xr.Dataset) -> dict:
    """Headline metrics of one run (SI units)."""
    steps = step_sizes(dataset)
    start = steady_state_start(steps)
    window = steps[start:] if start is not None else steps[-max(1, steps.size // 4):]
    return {
        "mean_speed": mean_speed(dataset),
        "step_size": float(np.mean(window)),
        "steady_state": start is not None,
        "steady_from_period": start,
        "free_oscillation_frequency": free_oscillation_frequency(dataset),
        "peak_current": peak_current(dataset),
        "peak_housing_force": _peak(dataset, "housing_force"),
        "stuck_fraction": float(np.mean(stuck_fractions(dataset)[-window.size:])),
        **(separations(dataset) if "normal_force" in dataset else {}),
    }
