"""Closed loops: cycles/s of the 1e6-cycle tribotronic study against full simulation, and the
cost of one closed-loop positioning.

The tribotronic study reduces the kernel to per-cycle metrics: the 3rd-body layer in closed
form per block of 1000 cycles and the speed from a surrogate built by 18 full simulations. The
baseline in the same run is the full model simulating operating cycles of the tribometer (2 mm of
travel each, at its speed). Threads pinned to one (BLAS, numba). Medians of REPEATS runs.
Run: python benchmarks/bench_control.py
"""

from __future__ import annotations

import os

for _name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_name, "1")

import statistics  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from stickslip import load_preset  # noqa: E402
from stickslip.control import Sensor, position  # noqa: E402
from stickslip.control.tribotronic import (compare_strategies, lifetime_study,  # noqa: E402
                                           speed_surrogate)
from stickslip.simulate import simulate  # noqa: E402
from stickslip.tribology.wear import OPERATING_CYCLE_PATH  # noqa: E402
from timing import median_time  # noqa: E402

REPEATS = 5
CYCLES = 1e6




def main() -> None:
    tribometer = load_preset("SPA-tribometer")
    simulate(tribometer, 2)  # JIT warm-up
    surrogates = {"sharp": speed_surrogate(tribometer, "x2"),
                  "smooth": speed_surrogate(tribometer, "qst3")}
    build = median_time(lambda: compare_strategies(tribometer, cycles=1e3), 1)
    study = median_time(lambda: lifetime_study(tribometer, "loop", surrogates, cycles=CYCLES),
                        REPEATS)
    # Baseline: the full model, 40 patterns, as operating cycles of 2 mm at its speed.
    speed = simulate(tribometer, 40).metrics()["mean_speed"]
    full = median_time(lambda: simulate(tribometer, 40), REPEATS)
    patterns_per_cycle = OPERATING_CYCLE_PATH / speed * tribometer.drive.frequency
    full_cycles_per_second = 40 / patterns_per_cycle / full
    print(f"tribotronic study, SPA-tribometer, {CYCLES:.0e} operating cycles (medians of {REPEATS})")
    print(f"  surrogates (2 signals x 9 full simulations) + 3 strategies: {build:.2f} s, once")
    print(f"  loop study {CYCLES:.0e} cycles: {study * 1e3:.1f} ms -> {CYCLES / study:.3g} cycles/s")
    print(f"  full model: {full * 1e3:.1f} ms for 40 patterns -> {full_cycles_per_second:.3g} "
          f"cycles/s ({patterns_per_cycle:.0f} patterns per 2 mm cycle)")
    print(f"  ratio surrogate / full model: {CYCLES / study / full_cycles_per_second:.3g} x")

    spa35xs = load_preset("SPA35XS")
    position(spa35xs, 10e-6)
    rng = np.random.default_rng(1)
    targets = rng.uniform(-100e-6, 100e-6, 20)
    costs = []
    for target in targets:
        start = time.perf_counter()
        position(spa35xs, float(target), Sensor(resolution=10e-9))
        costs.append(time.perf_counter() - start)
    print(f"positioning SPA35XS, 20 targets in ±100 µm: median {statistics.median(costs) * 1e3:.0f} "
          f"ms per target (max {max(costs) * 1e3:.0f} ms)")


if __name__ == "__main__":
    main()
