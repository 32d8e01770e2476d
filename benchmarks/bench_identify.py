"""One identification of 4 SPA35XS parameters on 6 targets, serial against local processes.

Targets synthesised from the preset (two steady speeds, the free oscillation, the second stuck
mode, the BVD resonance and anti-resonance); the fit starts from the four parameters times 2
(multistart global stage, then least squares with its central-difference Jacobian, no
sensitivity analysis; with forward differences the fit of the same targets on SPA35XS with
Fig.2.12's actuator asymmetry stopped at cost 1e-4 with the parameters 6-26 % off, in the valley
where free stroke and the two stiffnesses correlate at 0.999).
Prints the median wall time of REPEATS identifications, the evaluations per second (time inside the sweep engine) and
the ratios against the serial run measured here (the process pool is started and warmed once,
as within one identification). Threads are pinned to one per process.
Run: python benchmarks/bench_identify.py (threads pinned below unless set)
"""

from __future__ import annotations

import os
import statistics
import time

for _name in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
    os.environ.setdefault(_name, "1")

from stickslip.config import load_preset  # noqa: E402
from stickslip.experiments.sweep import ProcessPool, Serial  # noqa: E402
from stickslip.identify import FreeParameter, Target, identify, model, paths  # noqa: E402

REPEATS = 3
RECOVERY = 0.02  # issue 9 acceptance: each parameter within 2 % (noise-free targets)
FREE = [FreeParameter("actuator.free_stroke", 10e-6, 100e-6),
        FreeParameter("structure.ground_stiffness", 1e5, 3e6),
        FreeParameter("actuator.stiffness", 1e5, 2e6),
        FreeParameter("structure.casing_mass", 0.2e-3, 5e-3)]
KINDS = [Target("speed", 1.0), Target("speed", 1.0, frequency=1000.0),
         Target("free_oscillation", 1.0), Target("resonance", 1.0, mode=2),
         Target("resonance_admittance", 1.0), Target("antiresonance", 1.0)]
OPTIONS = {"method": "multistart", "starts": 2, "sensitivity": False}


def main() -> None:
    motor = load_preset("SPA35XS")
    # the true values are the preset's own: the targets are synthesised from it
    TRUE = {f.path: paths.get_value(motor, f.path) for f in FREE}
    targets = [Target(t.kind, float(v[0]), frequency=t.frequency, mode=t.mode, label=t.kind)
               for t, v in zip(KINDS, model.evaluate(motor, KINDS))]
    start = paths.with_values(motor, {k: 2 * v for k, v in TRUE.items()})
    workers = os.cpu_count() or 1
    rows = {}
    for label, count in (("serial", 1), (f"{workers} processes", workers)):
        backend = Serial() if count == 1 else ProcessPool(count).__enter__()
        # warm-up: JIT in this process, numba caches loaded in every worker
        identify(start, targets, FREE, backend=backend, workers=count, samples=4 * count,
                 starts=1, method="multistart", sensitivity=False, max_iterations=2)
        runs = []
        for _ in range(REPEATS):
            began = time.perf_counter()
            fit = identify(start, targets, FREE, backend=backend, workers=count, **OPTIONS)
            runs.append((time.perf_counter() - began, fit))
        if count > 1:
            backend.__exit__(None, None, None)
        wall = statistics.median(r[0] for r in runs)
        rate = statistics.median(r[1].evaluations / r[1].evaluation_seconds for r in runs)
        rows[label] = (wall, rate, runs[0][1])
    serial_wall, serial_rate, fit = rows["serial"]
    errors = ", ".join(f"{p.split('.')[-1]} {100 * (fit.values[p] / v - 1):+.2f} %"
                       for p, v in TRUE.items())
    within = all(abs(fit.values[p] / v - 1) <= RECOVERY for p, v in TRUE.items())
    print(f"SPA35XS: {len(FREE)} parameters on {len(targets)} targets, start x2, "
          f"{fit.evaluations} evaluations, cost {fit.cost:.2g}; recovered: {errors} "
          f"({'all' if within else 'NOT all'} within {100 * RECOVERY:g} %)")
    print(f"{'':<16}{'median wall':>12}{'eval/s':>10}{'speed-up':>10}")
    for label, (wall, rate, _) in rows.items():
        print(f"{label:<16}{wall:10.2f} s{rate:10.1f}{serial_wall / wall:9.2f}x")
    print(f"evaluations/s ratio (processes/serial): "
          f"{rows[f'{workers} processes'][1] / serial_rate:.2f}")


if __name__ == "__main__":
    main()
