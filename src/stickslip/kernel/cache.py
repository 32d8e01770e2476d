"""numba's on-disk cache of the compiled kernels: kept honest across modules, filled once.

numba's ``cache=True`` checks only the source file of the jitted function itself; a function that
compiles in jitted code from another module (the stepper and the reference right-hand side both
compile in the friction laws) would keep stale machine code after that module changed
(:func:`drop_stale_cache`).

A kernel is compiled on its first call with a new signature (≈ 16 s for the stepper on a
loaded 2-core machine) and then loaded from the cache by every later process, sweep workers
included (≈ 0.1 s). :func:`warm_up` (the command ``stickslip compile``) makes those first calls
once, after installing or upgrading: one run of each kind the library makes (fixed and
error-controlled step, from rest and continued, the batch kernel), so that no command waits for
the compiler. A wheel cannot run code at install time, and numba's ahead-of-time compiler
(``numba.pycc``) is deprecated, so this is the one step a user runs (README set-up).
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from pathlib import Path

WARM_UP_PRESET = "SPA35XS"  # Table 5.1: the reference motor; the kernels' types do not depend on it
WARM_UP_PERIODS = 2  # one period from rest and one continued are enough to reach every branch


def drop_stale_cache(module_file: str, *dependency_files: str) -> None:
    """Delete the cached machine code of ``module_file`` older than any of its dependencies."""
    source = Path(module_file)
    newest = max(Path(f).stat().st_mtime for f in dependency_files)
    for entry in source.with_name("__pycache__").glob(f"{source.stem}.*.nb[ic]"):
        if entry.stat().st_mtime < newest:
            entry.unlink(missing_ok=True)


@dataclass(frozen=True)
class KernelCache:
    """One jitted function after :func:`warm_up`: its signatures, how many were loaded from the
    cache and how many compiled now, and where numba keeps its cache."""

    name: str  # module.function
    signatures: int
    loaded: int  # from the on-disk cache
    compiled: int  # compiled by this process (and written to the cache)
    cache_path: str

    def to_dict(self) -> dict:
        """The fields as a JSON-able dict."""
        return {"name": self.name, "signatures": self.signatures, "loaded": self.loaded,
                "compiled": self.compiled, "cache_path": self.cache_path}


def kernel_dispatchers() -> dict:
    """``{"module.function": dispatcher}`` of every jitted function with ``cache=True`` in the
    stickslip modules loaded so far (after :func:`warm_up_runs`: those the runs use)."""
    from numba.core.caching import NullCache
    from numba.core.dispatcher import Dispatcher

    found = {}
    for module_name, module in list(sys.modules.items()):
        if module is None or module_name.split(".")[0] != "stickslip":
            continue
        for name, value in vars(module).items():
            if isinstance(value, Dispatcher) and value.__module__ == module_name \
                    and not isinstance(value._cache, NullCache):
                found[f"{module_name}.{name}"] = value
    return found


def warm_up_runs():
    """``(label, run)`` pairs: the runs whose kernel calls :func:`warm_up` makes (each a
    function of no argument)."""
    from ..compile import DEFAULT_TOLERANCE
    from ..config import load_preset
    from ..experiments.batch import steady_speeds
    from ..simulate import simulate

    motor = load_preset(WARM_UP_PRESET)

    def continued():  # the kernel's start from a final state is another signature
        first = simulate(motor, periods=1)
        simulate(motor, periods=1, start=first.final_state)

    return [
        ("fixed step from rest, then continued", continued),
        ("error-controlled step", lambda: simulate(motor, periods=WARM_UP_PERIODS,
                                                   tolerance=DEFAULT_TOLERANCE)),
        ("streamed run", lambda: simulate(motor, periods=WARM_UP_PERIODS, record="none")),
        ("batch kernel", lambda: steady_speeds([motor, motor], measure_periods=1)),
    ]


def warm_up(progress=None) -> tuple[list[KernelCache], float]:
    """Compile every kernel signature the library's runs use, or load it from numba's on-disk
    cache where it is there already: ``([KernelCache, ...], seconds)``. ``progress``: called
    as ``progress(label)`` before each run."""
    start = time.perf_counter()
    for label, run in warm_up_runs():
        if progress is not None:
            progress(label)
        run()
    elapsed = time.perf_counter() - start
    report = []
    for name, dispatcher in sorted(kernel_dispatchers().items()):
        if not dispatcher.signatures:  # only ever inlined into, or compiled with, a caller
            continue
        stats = dispatcher.stats
        report.append(KernelCache(name, len(dispatcher.signatures),
                                  sum(stats.cache_hits.values()),
                                  sum(stats.cache_misses.values()), str(stats.cache_path)))
    return report, elapsed
