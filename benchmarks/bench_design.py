"""Design search throughput: candidates evaluated per second, serial against parallel.

The tribometer specification (§3.1.1) with a budget of 256 candidates (populations of 32), once
on one process and once on every core through the sweep engine; the numba kernel and the worker
processes are warmed up first. Candidates that meet the speed target also get their load curves
(the simulated force constraint), which dominates the time. Run: python benchmarks/bench_design.py
"""

from __future__ import annotations

import os
import time
from importlib import resources

from stickslip.design.catalogue import load_catalogue, select
from stickslip.design.milestones import check_consistency
from stickslip.design.search import search
from stickslip.design.spec import load_spec

BUDGET, POPULATION = 256, 32


def main() -> None:
    spec = load_spec(resources.files("stickslip") / "data" / "specs" / "tribometer.toml")
    catalogue = select(load_catalogue(), spec.actuators, spec.ceramic)
    actuators = {n: catalogue[n] for n in check_consistency(spec, catalogue).viable}
    search(spec, actuators, budget=4, population=4, workers=1, progress=False)  # JIT warm-up
    cores = os.cpu_count() or 1
    rows = []
    for workers in (1, cores):
        search(spec, actuators, budget=4, population=4, workers=workers, progress=False)
        start = time.perf_counter()
        result = search(spec, actuators, budget=BUDGET, population=POPULATION, seed=7,
                        workers=workers, progress=False)
        elapsed = time.perf_counter() - start
        simulated = sum(c.simulated for c in result.candidates)
        loaded = sum(c.result["blocked_force"] == c.result["blocked_force"]  # not NaN
                     for c in result.candidates)
        rows.append((workers, elapsed, len(result.candidates), simulated, loaded))
    print(f"tribometer design search: budget {BUDGET}, population {POPULATION}")
    for workers, elapsed, count, simulated, loaded in rows:
        print(f"  {workers:2d} worker(s)  {elapsed:7.2f} s  {count / elapsed:7.2f} candidates/s  "
              f"({simulated} of {count} simulated, {loaded} load-tested)")
    print(f"  speed-up {rows[0][1] / rows[1][1]:.2f} x on {cores} cores")


if __name__ == "__main__":
    main()
