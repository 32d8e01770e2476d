"""Sweeps on a Dask cluster: a backend of the sweep engine (:mod:`stickslip.experiments.sweep`).

``Dask(address)`` connects to a running scheduler (``tcp://HOST:8786``, ``tls://...``) or, with
``"local"``, starts a :class:`distributed.LocalCluster` of ``workers`` processes of one thread
each. Every chunk of cases is one task (``client.submit``); results come back in completion order
(``as_completed``) and the sweep engine appends each to its JSON-lines store at once, so an
interrupted client loses no finished point and a rerun computes only the missing ones. A worker
that dies takes its running task with it: the scheduler reruns that task on another worker
(``retries`` more times for a task that raises on a lost connection), and the store records
each case once even if a chunk was computed twice.

Workers stay warm: the :class:`WarmKernels` plugin, registered on connection, limits BLAS and
numba to one thread per worker process (the cluster's parallelism is its processes) and runs one
short steady-speed case of the default motor, so the numba kernels are compiled (or loaded from
numba's on-disk cache) once per worker, before its first task, not inside every sweep.

Chunks are sized by :meth:`Dask.chunking` against the scheduling cost measured by
``benchmarks/bench_dask.py`` (``docs/distributed.md``). Dask is optional (the ``dask`` extra):
without it, asking for it is a one-line :class:`~stickslip.errors.ConfigError` naming the extra.
"""

from __future__ import annotations

import math
import re
import uuid

from ..errors import ConfigError, SchedulerError, SimulationError
from .sweep import _single_threaded

EXTRA = "pip install 'stickslip[dask]'"
CONNECT_TIMEOUT = 10.0  # [s] bounded wait for a scheduler to answer
LOCAL = "local"  # the address that starts a LocalCluster on this machine
RETRIES = 2  # reruns of a task that raised (a worker lost mid-transfer); lost workers are retried
# by the scheduler itself (distributed.scheduler.allowed-failures)
TASKS_PER_WORKER = 4  # chunks per worker at least: the last wave idles <= 1/4 of a worker's share
MAX_CHUNK = 256  # cases per task at most: bounds the work a killed worker loses and the time
# between two writes of the store
WARM_PRESET = "SPA35XS"  # Table 5.1, the reference motor: any preset compiles the same kernels
_ADDRESS = re.compile(r"^(?P<scheme>tcp|tls|ws|wss|ucx)://(?P<host>\[[0-9A-Fa-f:.]+\]|"
                      r"[A-Za-z0-9](?:[A-Za-z0-9.\-_]*[A-Za-z0-9])?)(?::(?P<port>\d{1,5}))?$")


def check_address(address: str, option: str = "--scheduler") -> str:
    """``address`` as given if it is ``local`` or ``SCHEME://HOST[:PORT]`` (tcp, tls, ws, wss,
    ucx; port 1..65535), else a one-line :class:`SchedulerError`."""
    text = str(address).strip()
    if text == LOCAL:
        return text
    match = _ADDRESS.match(text)
    if match is None:
        raise SchedulerError(f"{option}: expected {LOCAL!r} or SCHEME://HOST:PORT (tcp, tls, ws, "
                             f"wss, ucx), e.g. tcp://scheduler:8786, got {address!r}")
    port = match.group("port")
    if port is not None and not 1 <= int(port) <= 65535:
        raise SchedulerError(f"{option}: port {port} of {address!r} is not in 1..65535")
    return text


def require_dask(option: str = "--scheduler"):
    """The ``distributed`` module, or a one-line ConfigError naming the extra."""
    try:
        import distributed
    except ImportError:
        raise ConfigError(f"{option}: Dask is not installed; {EXTRA}") from None
    return distributed


def single_threaded() -> None:
    """One thread in every thread pool loaded in this process (BLAS, OpenMP) and one numba
    thread in the calling one (a cluster's parallelism is its worker processes)."""
    from threadpoolctl import threadpool_limits

    _single_threaded()  # loads numpy's and scipy's BLAS first; numba's setting is per thread
    threadpool_limits(1)  # every pool loaded so far, process-wide, kept (not a context)


def warm() -> None:
    """Compile (or load from numba's cache) the kernels a sweep runs: one short steady-speed
    case of the default motor through the batch kernel."""
    from ..config import load_motor
    from .batch import steady_speeds

    steady_speeds([load_motor(preset=WARM_PRESET)], measure_periods=1)


def run_chunk(function, chunk):
    """What a task runs: ``function(chunk)`` on one numba thread."""
    _single_threaded()
    return function(chunk)


def _plugin_class():
    from distributed import WorkerPlugin

    class WarmKernels(WorkerPlugin):
        """Runs on every worker when it joins (and when a nanny restarts it)."""

        name = "stickslip-warm-kernels"
        idempotent = True  # a second client registering it leaves workers alone

        def setup(self, worker) -> None:
            single_threaded()
            warm()
            single_threaded()  # the pools the warm-up loaded (threadpoolctl sees loaded ones)

    return WarmKernels


class Dask:
    """Sweep-engine backend on a Dask cluster (module docstring); connects on first use.

    ``address``: a scheduler (``tcp://HOST:8786``) or ``"local"`` (a LocalCluster of
    ``workers`` processes, default one per core); or ``client``: a ``distributed.Client`` of
    yours (left open). Use it as a context manager, or call :meth:`close`: the client it opened
    (and a local cluster) is closed there.
    """

    def __init__(self, address: str | None = None, workers: int | None = None,
                 timeout: float | None = None, client=None):
        if client is None and address is None:
            raise ConfigError("Dask: give a scheduler address, 'local', or a client")
        self.address = check_address(address) if client is None else client.scheduler.address
        self.requested_workers = workers
        self.timeout = CONNECT_TIMEOUT if timeout is None else float(timeout)
        self._client = client
        self._cluster = None
        self._owns_client = client is None
        self.warm = False

    def __enter__(self) -> "Dask":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    @property
    def client(self):
        """The ``distributed.Client`` (connecting, or starting the local cluster, if needed)."""
        if self._client is None:
            self._client = self._connect()
        if not self.warm:
            try:
                self._client.register_plugin(_plugin_class()())
            except Exception as error:  # noqa: BLE001 - raised on a worker, any type
                reason = (str(error).splitlines() or [type(error).__name__])[0][:160]
                raise SchedulerError(f"--scheduler {self.address}: the workers cannot run "
                                     f"stickslip ({type(error).__name__}: {reason}); install "
                                     f"this stickslip version on every worker") from None
            self.warm = True
        return self._client

    def _connect(self):
        distributed = require_dask()
        if self.address == LOCAL:
            import logging
            import os

            workers = self.requested_workers or os.cpu_count() or 1
            self._cluster = distributed.LocalCluster(
                n_workers=workers, threads_per_worker=1, processes=True,
                dashboard_address=None, silence_logs=logging.CRITICAL)
            return distributed.Client(self._cluster, set_as_default=False)
        try:
            return distributed.Client(self.address, timeout=self.timeout, set_as_default=False)
        except (OSError, TimeoutError, ValueError) as error:
            reason = str(error).splitlines()[0] if str(error) else type(error).__name__
            raise SchedulerError(f"--scheduler {self.address}: no Dask scheduler answered within "
                                 f"{self.timeout:g} s ({reason[:160]})") from None

    @property
    def workers(self) -> int:
        """Worker threads of the cluster now (at least 1)."""
        return max(1, sum(self.client.nthreads().values()))

    def chunking(self, cases: int, requested: int) -> int:
        """Cases per task: at least ``requested`` (what the experiment asks for, sized to its
        case cost), larger when there are many cases, so that each worker gets
        TASKS_PER_WORKER tasks or more, at most MAX_CHUNK cases each."""
        spread = math.ceil(cases / (TASKS_PER_WORKER * self.workers)) if cases else 1
        return max(1, requested, min(MAX_CHUNK, spread))

    def map(self, function, chunks):
        """Yield ``(index, function(chunk))`` for every chunk as the cluster finishes them."""
        if not chunks:
            return
        from distributed import as_completed
        from distributed.client import FutureCancelledError

        try:
            from distributed import KilledWorker
        except ImportError:  # older releases keep it in the scheduler module
            from distributed.scheduler import KilledWorker
        client = self.client
        tag = uuid.uuid4().hex[:12]
        futures = [client.submit(run_chunk, function, chunk, key=f"stickslip-{tag}-{index}",
                                 pure=False, retries=RETRIES)
                   for index, chunk in enumerate(chunks)]
        index_of = {future.key: index for index, future in enumerate(futures)}
        try:
            for future in as_completed(futures, loop=client.loop):
                try:
                    result = future.result()
                except KilledWorker as error:
                    raise SimulationError(f"Dask: a chunk of the sweep killed the workers it ran "
                                          f"on ({error}); finished cases are in the store") from None
                except FutureCancelledError:
                    raise SimulationError("Dask: the scheduler cancelled the sweep's tasks; "
                                          "rerun to resume from the store") from None
                yield index_of[future.key], result
        finally:
            client.cancel([future for future in futures if not future.done()])

    def close(self) -> None:
        """Close the client this backend opened (and the local cluster it started)."""
        if self._client is not None and self._owns_client:
            self._client.close()
        if self._cluster is not None:
            self._cluster.close()
        if self._owns_client:
            self._client, self.warm = None, False
        self._cluster = None
