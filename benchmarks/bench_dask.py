"""Sweeps on Dask: scheduling overhead per task, scaling on 1 and 2 local workers against the
serial and local-process backends, chunk size, and a measured cost model for N workers.

Every backend runs the same speed-map points of SPA35XS (the sweep engine's real work:
``speedmap._evaluate``, steady state through the batch kernel), timed in this one run:

* **overhead per task**: empty tasks (a chunk of one case, no work) through each backend, wall
  time / tasks: what a task costs the client + scheduler + worker round trip;
* **scaling**: the sweep on Serial, LocalProcesses(2) (a pool kept warm), Dask with 1 and 2
  workers (LocalCluster, processes, one thread each), median of REPEATS runs;
* **chunk size**: the sweep on 2 Dask workers with 1 .. 128 cases per task;
* **cost model**: ``T = t_task * tasks + t_case * cases / N`` fitted by non-negative least
  squares on every Dask run above (the empty tasks, whose cases cost nothing, and the sweep on
  N = 1, 2 workers at every chunk size): ``t_task`` is the serial cost of one task (the client
  and the scheduler handle tasks one at a time: more workers do not hide it), ``t_case`` the
  cost of one case on one worker. It predicts the wall time on N workers and the chunk size c at
  which scheduling costs at most a fraction f of the work: c >= t_task * N / (f * t_case).

The machine's cores are shared: compare ratios within one run. Run:
``NUMBA_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 python benchmarks/bench_dask.py``
"""

from __future__ import annotations

import functools
import statistics
import time

import numpy as np

from stickslip.config import load_preset
from stickslip.experiments import speedmap
from stickslip.experiments.distributed import Dask
from stickslip.experiments.sweep import ProcessPool, Serial

FREQUENCIES = np.linspace(200.0, 2000.0, 12)
VOLTAGES = np.linspace(40.0, 150.0, 10)
CHUNK = 8  # the speed map's chunk (sweep.run_cases default)
CHUNKS = (1, 2, 8, 32, 128)
EMPTY_TASKS = 300
REPEATS = 3
OVERHEAD_SHARE = 0.05  # the fraction of the work scheduling may cost, for the chunk advice


def empty(chunk):
    return [{}] * len(chunk)


def cases() -> list[dict]:
    return [{"frequency": float(f), "voltage": float(v), "direction": d}
            for d in (1, -1) for f in FREQUENCIES for v in VOLTAGES]


def chunked(items, size):
    return [items[i:i + size] for i in range(0, len(items), size)]


def timed(backend, function, chunks) -> float:
    start = time.perf_counter()
    for _ in backend.map(function, chunks):
        pass
    return time.perf_counter() - start


def median_time(backend, function, chunks) -> float:
    return statistics.median(timed(backend, function, chunks) for _ in range(REPEATS))


def main() -> None:
    motor = load_preset("SPA35XS")
    evaluate = functools.partial(speedmap._evaluate, motor, None)
    points = cases()
    work = chunked(points, CHUNK)
    empties = chunked([{"n": i} for i in range(EMPTY_TASKS)], 1)
    print(f"SPA35XS speed-map points: {len(points)} ({FREQUENCIES.size} frequencies x "
          f"{VOLTAGES.size} voltages x 2 directions), chunks of {CHUNK}; median of {REPEATS}")

    rows, overhead, fits = {}, {}, []  # fits: (tasks, cases/N, seconds)
    serial = Serial()
    evaluate(points[:2])  # compile in this process
    rows["serial"] = median_time(serial, evaluate, work)
    overhead["serial"] = timed(serial, empty, empties) / EMPTY_TASKS
    with ProcessPool(2) as pool:
        timed(pool, evaluate, chunked(points[:4], 2))  # workers compile (spawned processes)
        rows["local processes, 2"] = median_time(pool, evaluate, work)
        overhead["local processes, 2"] = timed(pool, empty, empties) / EMPTY_TASKS
    by_chunk = {}
    for workers in (1, 2):
        started = time.perf_counter()
        with Dask("local", workers=workers) as backend:
            backend.client  # cluster up, kernels warm on every worker
            startup = time.perf_counter() - started
            timed(backend, empty, empties[:20])
            seconds = timed(backend, empty, empties)
            overhead[f"dask, {workers} worker(s)"] = seconds / EMPTY_TASKS
            fits.append((EMPTY_TASKS, 0.0, seconds))
            rows[f"dask, {workers} worker(s)"] = seconds = median_time(backend, evaluate, work)
            fits.append((len(work), len(points) / workers, seconds))
            engine = -(-len(points) // backend.chunking(len(points), CHUNK))
            chunks = chunked(points, backend.chunking(len(points), CHUNK))
            rows[f"dask, {workers}, engine's chunks"] = engine_seconds = median_time(
                backend, evaluate, chunks)
            fits.append((engine, len(points) / workers, engine_seconds))
            print(f"dask LocalCluster of {workers}: started and warm in {startup:.1f} s")
            if workers == 2:
                for size in CHUNKS:
                    chunks = chunked(points, size)
                    by_chunk[size] = timed(backend, evaluate, chunks)
                    fits.append((len(chunks), len(points) / workers, by_chunk[size]))

    print("\nscheduling overhead per task (empty tasks, wall / tasks)")
    for name, seconds in overhead.items():
        print(f"  {name:22s} {seconds * 1e3:8.3f} ms")
    print("\nscaling (the same sweep)")
    for name, seconds in rows.items():
        print(f"  {name:22s} {seconds:8.2f} s  {len(points) / seconds:7.1f} points/s  "
              f"{rows['serial'] / seconds:5.2f} x serial")
    print("\nchunk size on 2 Dask workers")
    for size, seconds in by_chunk.items():
        print(f"  {size:4d} cases/task  {-(-len(points) // size):4d} tasks  {seconds:7.2f} s")

    from scipy.optimize import nnls

    tasks, load, seconds = (np.array(column, dtype=float) for column in zip(*fits))
    design = np.column_stack([tasks, load])
    (t_task, t_case), _ = nnls(design, seconds)
    relative = (design @ np.array([t_task, t_case]) - seconds) / seconds
    print(f"\ncost model T = t_task*tasks + t_case*cases/N, non-negative least squares on "
          f"{seconds.size} Dask runs (empty tasks; the sweep at N = 1, 2, chunks "
          f"{', '.join(map(str, CHUNKS))})")
    print(f"  t_task = {t_task * 1e3:.2f} ms   t_case = {t_case * 1e3:.2f} ms   "
          f"prediction error: median {np.median(np.abs(relative)):.0%}, "
          f"worst {np.max(np.abs(relative)):.0%}")
    print(f"  serial in-process cost per case: {rows['serial'] / len(points) * 1e3:.2f} ms")
    for workers in (1, 2, 4, 8, 16, 64):
        for size in (CHUNK, 32):
            predicted = t_task * len(points) / size + t_case * len(points) / workers
            print(f"  N = {workers:3d}, {size:3d} cases/task: predicted {predicted:7.2f} s for "
                  f"{len(points)} points")
    if t_case > 0 and t_task > 0:
        for workers in (2, 16, 64):
            print(f"  scheduling <= {OVERHEAD_SHARE:.0%} of the work on {workers} workers: "
                  f">= {t_task * workers / (OVERHEAD_SHARE * t_case):.0f} cases per task")


if __name__ == "__main__":
    main()
