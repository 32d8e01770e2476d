"""Preparation and scaling targets of the SPA35XS model, each against its baseline in the same run.

    python benchmarks/bench_scale.py                 # every section (the map takes minutes)
    python benchmarks/bench_scale.py --only blas,voltage,stream,batch,cli
    python benchmarks/bench_scale.py --patterns 1000000   # the full 10^6-pattern run

Sections (medians; the machine's cores are shared, so ratios within one run are what count):

* ``blas``: ``compile_motor`` (20 periods) with OpenBLAS' default threads (baseline) and on
  one thread (what ``compile_motor`` does now, :mod:`stickslip.threads`);
* ``voltage``: ``drive_voltage`` at 250 to 4000 periods, and the per-cycle window masks over
  the whole grid it replaced (baseline, quadratic in the periods);
* ``stream``: a streamed run (``record="none"``) at two lengths in fresh processes: peak RSS and
  patterns/s, against the whole run kept in memory (``record="all"``, baseline), and 10^6
  patterns at the coarsest step accepted (10 per pattern: the memory of 10^6 patterns in
  seconds); target a 10^6-pattern run in <= 300 MB;
* ``batch``: 1000 heterogeneous motors (moving mass, preload, actuator stiffness ±20 %), steady
  speeds through the batch kernel, against ``simulate`` one by one (baseline), with the cost
  per case before (``compile_motor`` + kernel per case) and after (shared preparation,
  stacked discretisation, kernel) and the kernel's floor; target >= 1000 runs/s;
* ``map``: one map point's cost (set-up and its stages, patterns, kernel; continuation
  against brute force), then the 100 × 100 map, both directions, 2 workers, continuation (the
  default) and brute force (``--map-methods``), against a 20 × 20 brute-force subset run with
  the workers' BLAS threads left as they were (baseline, scaled); with ``--baseline-src DIR``
  instead the point's cost and the continuation map under that source tree and this one, each
  in a fresh process, baseline first, and how far the speeds moved; target <= 20 s;
* ``cli``: warm ``stickslip simulate --json`` wall time (medians of 5 fresh interpreters), with
  the import of the package, of the parser and of a run, against the interpreter with numpy
  alone (baseline) and, with ``--baseline-src DIR``, an earlier source tree interleaved in the
  same run; ``--cold``: the first run with numba's cache empty, and after ``stickslip compile``;
  target <= 1 s.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time

# The batch kernel's prange threads run on the machine's two cores (the batch target is for
# this 2-core machine; the section also prints one thread); every other section runs on one:
# sweep workers pin themselves (threads.single_threaded_process), runs call the serial kernel.
os.environ.setdefault("NUMBA_NUM_THREADS", "2")

import numpy as np  # noqa: E402

from stickslip.compile import (_compile_motor, automatic_step, compile_motor,  # noqa: E402
                               drive_voltage, linear_part, time_grid)
from stickslip.config import load_preset  # noqa: E402
from stickslip.piezo import slew_corners, slew_windows  # noqa: E402
from timing import median_time  # noqa: E402

SECTIONS = ("blas", "voltage", "stream", "batch", "map", "cli")




def bench_blas(motor) -> None:
    from threadpoolctl import threadpool_info

    threads = max(p["num_threads"] for p in threadpool_info() if p["user_api"] == "blas")
    compile_motor(motor, 20)
    default = median_time(lambda: _compile_motor(motor, 20, None, None))
    one = median_time(lambda: compile_motor(motor, 20))
    print(f"[blas] compile_motor, 20 periods: {default * 1e3:7.2f} ms with {threads} BLAS "
          f"threads (baseline), {one * 1e3:7.2f} ms on one: {default / one:5.1f}x")


def _per_cycle_masks(motor, grid, start_voltage=0.0):
    """The baseline: every cycle's window as a mask over the whole grid (quadratic)."""
    per = grid.steps_per_period
    periods = (grid.time.size - 1) // per
    one_period = motor.drive.voltage(grid.time[:per])
    applied = np.concatenate([np.tile(one_period, periods), one_period[:1]])
    amplifier, capacitance = motor.amplifier, motor.actuator.capacitance
    periodic = slew_windows(motor.drive, amplifier, capacitance)
    initial = slew_windows(motor.drive, amplifier, capacitance, initial=True,
                           start_level=start_voltage)
    T = motor.drive.period
    for first, windows in ((True, initial), (False, periodic)):
        for window in windows:
            for k in ([0] if first else range(1, periods + 1)):
                t0 = k * T + window.start
                inside = (grid.time >= t0 - 1e-12 * T) & (grid.time < k * T + window.end
                                                           - 1e-12 * T)
                rate = amplifier.slew_rate(capacitance, window.sign)
                applied[inside] = window.level + window.sign * rate * np.maximum(
                    grid.time[inside] - t0, 0.0)
    return applied


def bench_voltage(motor) -> None:
    part = linear_part(motor)
    h = automatic_step(motor, part)
    corners = slew_corners(motor.drive, motor.amplifier, motor.actuator.capacitance)
    print("[voltage] drive_voltage against the per-cycle masks (baseline)")
    previous = None
    for periods in (250, 500, 1000, 2000, 4000):
        grid = time_grid(motor.drive, periods, h, corners)
        new = median_time(lambda: drive_voltage(motor, grid), 3)
        line = f"  {periods:5d} periods: {new * 1e3:8.1f} ms"
        if periods <= 1000:
            old = median_time(lambda: _per_cycle_masks(motor, grid), 1)
            same = np.array_equal(_per_cycle_masks(motor, grid), drive_voltage(motor, grid)[1])
            line += f"   baseline {old * 1e3:8.1f} ms ({old / new:6.1f}x, identical: {same})"
        if previous is not None:
            line += f"   x{new / previous:4.2f} for twice the periods"
        previous = new
        print(line)


_STREAM_CHILD = """
import resource, sys, time
from stickslip.config import load_preset
from stickslip.simulate import simulate
motor = load_preset("SPA35XS")
step = None if sys.argv[3] == "auto" else motor.drive.pattern_duration / int(sys.argv[3])
simulate(motor, 2, step, record=sys.argv[2])
start = time.perf_counter()
result = simulate(motor, int(sys.argv[1]), step, record=sys.argv[2])
elapsed = time.perf_counter() - start
print(elapsed, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
      result.metrics()["mean_speed"])
"""


def _child(periods: int, record: str, steps: str = "auto"):
    out = subprocess.run([sys.executable, "-c", _STREAM_CHILD, str(periods), record, steps],
                         capture_output=True, text=True, check=True).stdout.split()
    return float(out[0]), float(out[1]), float(out[2])


def bench_stream(patterns: int) -> None:
    base_time, base_rss, _ = _child(2000, "all")
    print(f"[stream] whole run kept (baseline): 2000 patterns {base_rss:7.0f} MB peak RSS, "
          f"{2000 / base_time:8.0f} patterns/s")
    for count in sorted({min(2000, patterns), patterns}):
        elapsed, rss, speed = _child(count, "none")
        print(f"[stream] streamed, record none: {count:8d} patterns {rss:7.0f} MB peak RSS, "
              f"{count / elapsed:8.0f} patterns/s, mean speed {speed * 1e3:.4f} mm/s")
    rate = count / elapsed
    # The memory of 10^6 patterns (their per-pattern record) at the coarsest step accepted, 10
    # steps per pattern, which runs in seconds; the rate at the automatic step is the one above.
    elapsed, rss, _ = _child(1_000_000, "none", "10")
    print(f"[stream] streamed, record none:  1000000 patterns {rss:7.0f} MB peak RSS at 10 "
          f"steps per pattern ({1e6 / elapsed:8.0f} patterns/s); at the automatic step "
          f"{rate:.0f} patterns/s: {1e6 / rate / 60:.0f} min for 10^6")
    print("  target: 10^6 patterns in <= 300 MB (--patterns 1000000 runs it at the automatic "
          "step)")


def _variants(count: int, seed: int = 11):
    import dataclasses

    motor = load_preset("SPA35XS")
    rng = np.random.default_rng(seed)
    motors = []
    for _ in range(count):
        a, b, c = rng.uniform(0.8, 1.2, 3)
        slider = dataclasses.replace(motor.slider, mass=motor.slider.mass * a)
        contact = dataclasses.replace(motor.contact, normal_force=motor.contact.normal_force * b)
        actuator = dataclasses.replace(motor.actuator, stiffness=motor.actuator.stiffness * c)
        motors.append(motor.replace(slider=slider, contact=contact, actuator=actuator))
    return motors


def bench_batch(count: int = 1000) -> None:
    import numba

    from stickslip.experiments import batch
    from stickslip.simulate import run_compiled, simulate
    from stickslip.threads import one_blas_thread

    motors = _variants(count)
    threads = min(2, numba.config.NUMBA_NUM_THREADS)
    batch.steady_speeds(motors[:4])  # compiled kernels loaded
    rates = {}
    for used in sorted({1, threads}):  # medians of 3 batches
        numba.set_num_threads(used)
        rates[used] = count / median_time(lambda: batch.steady_speeds(
            motors, converged_spread=batch.CONVERGED_SPREAD), 3)
    results = batch.steady_speeds(motors, converged_spread=batch.CONVERGED_SPREAD)
    to_bound = count / median_time(lambda: batch.steady_speeds(motors), 3)
    periods = [r.periods for r in results]
    bound = [min(batch.MAX_PERIODS, batch.settling_periods(m) + batch.MEASURE_PERIODS)
             for m in motors]
    # Per case, after: the stages of steady_speeds on one thread.
    numba.set_num_threads(1)
    with one_blas_thread():
        start = time.perf_counter()
        cases = batch._prepare(motors, batch.MEASURE_PERIODS, [None] * count)
        prepare = (time.perf_counter() - start) / count
        start = time.perf_counter()
        arrays = batch._stack(cases)
        stack = (time.perf_counter() - start) / count
    start = time.perf_counter()
    batch._run_chunk(cases, arrays, batch.MEASURE_PERIODS, batch.CONVERGED_SPREAD)  # as above
    kernel = (time.perf_counter() - start) / count
    steps = sum(p * c.grid.steps_per_period for p, c in zip(periods, cases))
    # Per case, before (the batch API compiled each case for its whole run): compile_motor,
    # and the same fixed-step stepper on its arrays (simulate's kernel call, no Dataset).
    sample = motors[:40]
    start = time.perf_counter()
    compiled = [compile_motor(m, b) for m, b in zip(sample, bound)]
    compile_each = (time.perf_counter() - start) / len(sample)
    run_compiled(compiled[0])
    start = time.perf_counter()
    for c in compiled:
        run_compiled(c)
    kernel_each = (time.perf_counter() - start) / len(sample)
    # Baseline: simulate one by one, each for the periods its batch case ran.
    simulate(sample[0], 2)
    start = time.perf_counter()
    for motor, result in zip(sample, results):
        simulate(motor, result.periods)
    one_by_one = (time.perf_counter() - start) / len(sample)
    print(f"[batch] {count} heterogeneous SPA35XS (mass, preload, actuator stiffness ±20 %), "
          f"steady speeds: {rates[threads]:6.0f} runs/s on {threads} threads "
          f"({rates[1]:.0f} on one); baseline simulate one by one {1 / one_by_one:6.0f} runs/s "
          f"(one thread): {rates[threads] * one_by_one:4.1f}x; every case to its settling "
          f"bound (the default) {to_bound:6.0f} runs/s")
    print(f"  periods per case: median {statistics.median(periods):.0f} (settling bound "
          f"{statistics.median(bound):.0f}); {sum(p < b for p, b in zip(periods, bound))} of "
          f"{count} stopped early on a converged step; "
          f"{sum(r.steady for r in results)} steady")
    print(f"  per case, before: compile_motor {compile_each * 1e3:6.2f} ms + kernel "
          f"{kernel_each * 1e3:6.2f} ms; after: prepare {prepare * 1e3:6.2f} ms + stack and "
          f"discretise {stack * 1e3:6.2f} ms + kernel {kernel * 1e3:6.2f} ms (one thread)")
    floor = threads / kernel
    print(f"  floor: the kernel, {kernel * count / steps * 1e9:5.0f} ns per step x "
          f"{steps / count:5.0f} steps per case ({statistics.median(periods):.0f} periods of "
          f"{cases[0].grid.steps_per_period} steps) = {kernel * 1e3:5.2f} ms per case per core:"
          f" at most {floor:5.0f} runs/s on {threads} cores")
    print(f"  target: >= 1000 runs/s: {'met' if rates[threads] >= 1000 else 'not met'} "
          f"({rates[threads]:.0f} runs/s, stopping on convergence; {to_bound:.0f} to the "
          f"settling bound)")


def _threaded_workers(workers):
    """The baseline sweep backend: worker processes whose BLAS keeps its default threads."""
    import concurrent.futures
    import multiprocessing

    from stickslip.experiments import sweep

    class Threaded(sweep.LocalProcesses):
        def _pool(self):
            return concurrent.futures.ProcessPoolExecutor(
                self.workers, mp_context=multiprocessing.get_context("spawn"))

    return Threaded(workers)


def _setup_breakdown(points) -> dict:
    """Median cost per point [s] of the stages of a map point's set-up (compile_motor of one
    pattern), each on the points' own drives: the slew windows (computed afresh), the pivot
    crossings of the asymmetric actuator, the time grid and voltage table, the discretisation."""
    from stickslip import compile as compiling
    from stickslip import piezo
    from stickslip.compile import _pivot_crossings, discretise, input_corners

    part = linear_part(points[0])
    steps = [automatic_step(p, part) for p in points]
    corners = [input_corners(p) for p in points]
    grids = [time_grid(p.drive, 1, h, c) for p, h, c in zip(points, steps, corners)]

    def windows():
        for p in points:
            for initial in (False, True):
                piezo._slew_windows(p.drive, p.amplifier, p.actuator.capacitance, initial)

    def pivots():
        for p, c in zip(points, corners):
            if p.actuator.contraction_force_ratio != 1.0:
                _pivot_crossings(p, 0.0, c)

    def tables():
        for p, h, c in zip(points, steps, corners):
            drive_voltage(p, time_grid(p.drive, 1, h, c))

    stacked = getattr(compiling, "discretise_steps", None)  # a tree without it: one by one

    def exponentials():
        for g in grids:
            if stacked is not None:
                stacked(part, g.h_values)
            else:
                for h in g.h_values:
                    discretise(part, h)

    stages = {"slew windows": windows, "pivot crossings": pivots,
              "grid and voltage": tables, "discretisation": exponentials}
    return {name: median_time(stage, 3) / len(points) for name, stage in stages.items()}


def _map_point_breakdown(motor, frequency: float = 1500.0, count: int = 40) -> None:
    """Per point of one row of voltages: set-up (compile_motor of a pattern, and its stages),
    patterns and kernel time, continuation against brute force (the batch kernel from rest)."""
    from stickslip.compile import compile_motor
    from stickslip.experiments.batch import steady_speeds
    from stickslip.experiments.speedmap import drive_at
    from stickslip.experiments.steady import steady_continuation
    from stickslip.simulate import run_compiled

    points = [drive_at(motor, frequency, v, 1) for v in np.linspace(10.0, 150.0, count)]
    steady_continuation(points[:2]), steady_speeds(points[:2])
    brute = median_time(lambda: steady_speeds(points), 3) / count
    walk = median_time(lambda: steady_continuation(points), 3) / count
    from_rest = median_time(lambda: [compile_motor(p, 1) for p in points], 3) / count
    compiled = compile_motor(points[-1], 1)
    kernel = median_time(lambda: run_compiled(compiled, compiled.grid.step_set.size), 5)
    patterns = [r.periods for r in steady_continuation(points)]
    setup = walk - np.mean(patterns) * kernel  # what a point costs beside its patterns
    print(f"[map] one point at {frequency:.0f} Hz (median of {count} voltages): brute force "
          f"{brute * 1e3:6.2f} ms ({steady_speeds(points[:1])[0].periods} patterns from rest); "
          f"continuation {walk * 1e3:6.2f} ms = {np.mean(patterns):.1f} patterns x "
          f"{kernel * 1e3:.2f} ms kernel + set-up {setup * 1e3:.2f} ms (compile_motor of a "
          f"pattern from rest: {from_rest * 1e3:.2f} ms)")
    stages = _setup_breakdown(points[::4])  # 10 drives: their windows stay in the cache
    print("  set-up stages per point: " + ", ".join(f"{name} {cost * 1e3:.3f} ms"
                                                    for name, cost in stages.items()))


MAP_TARGET = 20.0  # [s] the 100 x 100 map, both directions, on this 2-core machine


def _map_grid(size: int):
    return np.linspace(100.0, 3000.0, size), np.linspace(10.0, 150.0, size)


def _cpu_seconds() -> float:
    """CPU time of this process and of its finished children (a map's worker processes)."""
    import resource

    own, children = (resource.getrusage(who) for who in (resource.RUSAGE_SELF,
                                                        resource.RUSAGE_CHILDREN))
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def _timed_map(motor, size: int, method: str, workers: int = 2):
    """(wall seconds, CPU seconds of this process and its workers, dataset) of the size x size
    map, both directions, on ``workers`` processes. The CPU seconds over the workers is what
    the wall time would be on as many idle cores (the machine's other load left out)."""
    from stickslip.experiments import speedmap

    frequencies, voltages = _map_grid(size)
    cpu, start = _cpu_seconds(), time.perf_counter()
    dataset = speedmap.speed_map(motor, frequencies, voltages, workers=workers, progress=False,
                                 method=method)
    return time.perf_counter() - start, _cpu_seconds() - cpu, dataset


def map_child(size: int, out: str) -> None:
    """``--only map-child``: one continuation map timed in this (fresh) process, its speeds
    saved to ``out`` (.npy); what ``--baseline-src`` runs under the other source tree."""
    motor = load_preset("SPA35XS")
    _map_point_breakdown(motor)
    elapsed, cpu, dataset = _timed_map(motor, size, "continuation")
    np.save(out, dataset["mean_speed"].values)
    print(f"[map] {size} x {size} x 2, continuation: {elapsed:7.1f} s wall, {cpu:7.1f} s of CPU "
          f"(this process and its 2 workers; {cpu / 2:6.1f} s on 2 idle cores)")
    print(f"MAP_SECONDS {elapsed!r} {cpu!r}")


def _child_map(tree: str, size: int, out: str) -> tuple[float, float]:
    """Run :func:`map_child` under the source tree ``tree`` (PYTHONPATH), its lines echoed:
    (wall seconds, CPU seconds) of its map."""
    env = dict(os.environ, PYTHONPATH=tree, NUMBA_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1",
               OMP_NUM_THREADS="1")
    lines = subprocess.run([sys.executable, os.path.abspath(__file__), "--only", "map-child",
                            "--map-size", str(size), "--map-out", out], env=env,
                           capture_output=True, text=True, check=True).stdout.splitlines()
    seconds = (float("nan"), float("nan"))
    for line in lines:
        if line.startswith("MAP_SECONDS "):
            seconds = tuple(float(word) for word in line.split()[1:3])
        else:
            print(f"  {line}")
    return seconds


def bench_map(motor, size: int = 100, methods=("continuation", "brute-force"),
              baseline_src: str | None = None) -> None:
    import functools
    import tempfile

    from stickslip.experiments import speedmap

    frequencies, voltages = _map_grid(size)
    points = 2 * size * size
    if baseline_src:
        # Before and after in the same run, each map in a fresh process (its pool's start, its
        # workers' imports and kernel loading included), the baseline first.
        times, speeds = {}, {}
        with tempfile.TemporaryDirectory() as folder:
            trees = {"baseline": os.path.abspath(baseline_src),
                     "this tree": os.environ.get("PYTHONPATH", "")}
            for label, tree in trees.items():
                print(f"[map] {label} ({tree or 'installed'}):")
                out = os.path.join(folder, f"{label.replace(' ', '_')}.npy")
                times[label] = _child_map(tree, size, out)
                speeds[label] = np.load(out)
        before, after = speeds["baseline"], speeds["this tree"]
        both = np.isfinite(before) & np.isfinite(after)
        change = np.abs(after[both] - before[both]) / np.maximum(np.abs(before[both]), 1e-300)
        same_nan = np.array_equal(np.isnan(before), np.isnan(after))
        (wall_before, cpu_before), (elapsed, cpu) = times["baseline"], times["this tree"]
        print(f"[map] {size} x {size} x 2, continuation on 2 workers: baseline "
              f"{wall_before:7.1f} s wall ({cpu_before:6.1f} s CPU), this tree {elapsed:7.1f} s "
              f"wall ({cpu:6.1f} s CPU): {wall_before / elapsed:4.2f}x wall, "
              f"{cpu_before / cpu:4.2f}x CPU; speeds against the baseline: largest relative "
              f"change {change.max():.1e}, NaN at the same points: {same_nan}")
        print(f"  target: <= {MAP_TARGET:.0f} s: {'met' if elapsed <= MAP_TARGET else 'not met'}"
              f" ({elapsed:.1f} s wall; {cpu / 2:.1f} s of CPU per core of 2)")
        return
    _map_point_breakdown(motor)
    subset = 20
    cases = [{"frequency": float(f), "voltage": float(v), "direction": d} for d in (1, -1)
             for f in np.linspace(100.0, 3000.0, subset) for v in np.linspace(10.0, 150.0, subset)]
    from stickslip.experiments.sweep import run_cases

    start = time.perf_counter()
    run_cases(functools.partial(speedmap._evaluate, motor, None), cases,
              backend=_threaded_workers(2), progress=False)
    baseline = (time.perf_counter() - start) * points / len(cases)
    print(f"[map] baseline, brute force with BLAS threads left in 2 workers: {baseline:7.1f} s "
          f"for {points} points (from {len(cases)})")
    maps = {}
    for method in methods:
        elapsed, cpu, dataset = _timed_map(motor, size, method)
        maps[method] = dataset, elapsed
        steady = float(dataset["steady"].mean())
        print(f"[map] {size} x {size} x 2, {method:12s}: {elapsed:7.1f} s "
              f"({points / elapsed:6.0f} points/s, {steady:.0%} steady; {cpu:6.1f} s of CPU)")
    if "continuation" in maps and "brute-force" in maps:
        fast = maps["continuation"][0]["mean_speed"].values
        slow = maps["brute-force"][0]["mean_speed"].values
        moving = np.abs(slow) > 0.05 * np.nanmax(np.abs(slow), axis=2, keepdims=True)
        change = np.abs(fast / slow - 1)[moving]
        print(f"  continuation against brute force where the motor moves: median "
              f"{np.median(change):.1e}, 99th percentile {np.percentile(change, 99):.1e} "
              f"(brute force from rest is still settling near the threshold)")
    if "continuation" in maps:
        elapsed = maps["continuation"][1]
        print(f"  target: <= {MAP_TARGET:.0f} s: {'met' if elapsed <= MAP_TARGET else 'not met'}"
              f" ({elapsed:.1f} s, continuation)")
    else:
        print(f"  target: <= {MAP_TARGET:.0f} s (the continuation map, not timed here)")


CLI_HEAVY = ("xarray", "pandas", "matplotlib", "dask", "fastapi", "numba", "scipy")


def bench_cli(baseline_src: str | None = None, repeats: int = 5, cold: bool = False) -> None:
    """Warm ``stickslip simulate --json`` (and what a command imports) in fresh interpreters,
    medians of ``repeats``, against ``python -c "import numpy"`` in the same run; with
    ``baseline_src`` the same for another source tree (``src/`` of an earlier checkout), run
    interleaved with this one. ``cold``: the first run after installing, numba's cache empty
    (a fresh NUMBA_CACHE_DIR), then ``stickslip compile`` and the first run after it."""
    import tempfile

    trees = {"this tree": os.environ.get("PYTHONPATH", "")}
    if baseline_src:
        trees["baseline"] = os.path.abspath(baseline_src)

    def environment(tree, **extra):
        return dict(os.environ, NUMBA_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1",
                    OMP_NUM_THREADS="1", PYTHONPATH=trees[tree], **extra)

    def once(argv, env):
        start = time.perf_counter()
        subprocess.run(argv, env=env, capture_output=True, check=True)
        return time.perf_counter() - start

    runs = {
        "python + numpy": [sys.executable, "-c", "import numpy"],
        "import stickslip": [sys.executable, "-c", "import stickslip"],
        "parser (stickslip --help)": [sys.executable, "-m", "stickslip", "--help"],
        "imports of a run": [sys.executable, "-c", "import stickslip.cli, stickslip.simulate, "
                             "stickslip.config"],
        "stickslip simulate --json": [sys.executable, "-m", "stickslip", "simulate", "--json"],
    }
    for tree in trees:  # the numba cache is written (or checked) before any timing
        subprocess.run([sys.executable, "-m", "stickslip", "simulate"], env=environment(tree),
                       capture_output=True, check=True)
    times = {(tree, label): [] for tree in trees for label in runs}
    for _ in range(repeats):  # interleaved: the machine's load falls on every row alike
        for label, argv in runs.items():
            for tree in trees:
                times[tree, label].append(once(argv, environment(tree)))
    for tree in trees:
        probe = subprocess.run(
            [sys.executable, "-c", "import sys\nfrom stickslip.cli import main\nimport io, "
             "contextlib\nwith contextlib.redirect_stdout(io.StringIO()): main(['simulate', "
             "'--json'])\nprint(sorted({m.split('.')[0] for m in sys.modules} & "
             f"{set(CLI_HEAVY)!r}))"], env=environment(tree), capture_output=True, text=True,
            check=True)
        print(f"[cli] {tree}: medians of {repeats} (s wall); a simulate --json run loads "
              f"{probe.stdout.strip()}")
        for label in runs:
            print(f"  {label:28s} {statistics.median(times[tree, label]):6.2f}")
    print("  target: warm stickslip simulate <= 1 s")
    if not cold:
        return
    def first_map(env, folder):  # a small map on 2 worker processes
        return once([sys.executable, "-m", "stickslip", "map", "--frequencies", "2kHz:2kHz:1",
                     "--voltages", "100V:150V:2", "--directions", "1", "--workers", "2",
                     "--quiet", "--out", os.path.join(folder, "map.nc")], env)

    for tree in trees:
        with tempfile.TemporaryDirectory() as cache:
            env = environment(tree, NUMBA_CACHE_DIR=cache)
            first = once(runs["stickslip simulate --json"], env)
            warm = once(runs["stickslip simulate --json"], env)
        with tempfile.TemporaryDirectory() as cache:
            cold_map = first_map(environment(tree, NUMBA_CACHE_DIR=cache), cache)
        with tempfile.TemporaryDirectory() as cache:
            env = environment(tree, NUMBA_CACHE_DIR=cache)
            try:
                compiling = once([sys.executable, "-m", "stickslip", "compile"], env)
            except subprocess.CalledProcessError:
                compiling = float("nan")  # a tree without the command
            after = once(runs["stickslip simulate --json"], env)
            warm_map = first_map(env, cache)
        print(f"[cli] {tree}, numba cache empty: first simulate {first:6.1f} s (then "
              f"{warm:5.2f} s), first map on 2 workers {cold_map:6.1f} s; after stickslip "
              f"compile ({compiling:6.1f} s): first simulate {after:5.2f} s, first map "
              f"{warm_map:5.2f} s")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", default=",".join(SECTIONS))
    parser.add_argument("--patterns", type=int, default=20_000,
                        help="length of the long streamed run (default 20000)")
    parser.add_argument("--map-size", type=int, default=100)
    parser.add_argument("--map-methods", default="continuation,brute-force",
                        help="speed_map methods timed on the full map (also: shooting)")
    parser.add_argument("--baseline-src", metavar="DIR",
                        help="cli, map: also time this source tree (src/ of an earlier "
                             "checkout; map: both maps in fresh processes, the baseline first)")
    parser.add_argument("--map-out", help=argparse.SUPPRESS)  # map-child: where its speeds go
    parser.add_argument("--cold", action="store_true",
                        help="cli: also the first run with numba's cache empty (minutes)")
    args = parser.parse_args()
    chosen = args.only.split(",")
    import numba

    numba.set_num_threads(1)  # bench_batch sets its own (see NUMBA_NUM_THREADS above)
    motor = load_preset("SPA35XS")
    if "blas" in chosen:
        bench_blas(motor)
    if "voltage" in chosen:
        bench_voltage(motor)
    if "stream" in chosen:
        bench_stream(args.patterns)
    if "batch" in chosen:
        bench_batch()
    if "map" in chosen:
        bench_map(motor, args.map_size, tuple(args.map_methods.split(",")), args.baseline_src)
    if "map-child" in chosen:
        map_child(args.map_size, args.map_out)
    if "cli" in chosen:
        bench_cli(args.baseline_src, cold=args.cold)


if __name__ == "__main__":
    main()
