"""One BLAS thread around the small dense algebra of a run's set-up, and in sweep workers.

The matrices of a motor are small (a 14 × 14 augmented matrix exponential, 8 × 8 eigenvalue
problems): OpenBLAS' threads cost more to wake than the work they share, and processes of a
sweep, one per core, oversubscribe the cores with them (``scipy.linalg.expm`` in
``compile_motor``: ≈ 7 ms per call threaded against ≈ 0.2 ms on one thread). threadpoolctl
only reaches libraries already loaded, so the controller is built on first use, after scipy's
linear algebra is imported.
"""

from __future__ import annotations

import contextlib
import functools


@functools.lru_cache(maxsize=1)
def _controller():
    import numpy.linalg  # noqa: F401  (loads numpy's BLAS)
    import scipy.linalg  # noqa: F401  (loads scipy's BLAS)
    from threadpoolctl import ThreadpoolController

    return ThreadpoolController()


def one_blas_thread():
    """Context manager: BLAS libraries on one thread inside, restored on exit (≈ 20 µs)."""
    controller = _controller()
    if all(pool.get("num_threads") == 1 for pool in controller.info()
           if pool.get("user_api") == "blas"):
        return contextlib.nullcontext()
    return controller.limit(limits=1, user_api="blas")


def single_threaded_process() -> None:
    """For a worker process that owns one core: numba and every BLAS on one thread for good."""
    import numba

    numba.set_num_threads(1)
    _controller().limit(limits=1, user_api="blas")  # kept: the limit lasts until restored
