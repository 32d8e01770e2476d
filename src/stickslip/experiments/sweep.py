"""The sweep engine: many cases, in parallel, with a progress bar, resumable.

``run_cases(evaluate, cases, store=...)`` splits ``cases`` (dicts of JSON-able parameters) into
chunks and hands each chunk to ``evaluate`` (a picklable function: list of cases -> list of result
dicts), on local processes by default. Every finished chunk is appended to ``store``, a JSON-lines
file whose first line records the sweep's ``spec``; an interrupted sweep keeps every finished
case, and a rerun with the same spec computes only the missing ones. A backend is anything with
``map(function, chunks)`` yielding ``(chunk_index, results)`` as chunks finish (and, optionally,
``chunking(cases, requested)``: the chunk size it wants); the Dask backend
(:mod:`stickslip.experiments.distributed`) is one. ``use_backend(backend)`` makes a backend the
one every sweep inside it runs on (map, optimise, identify, design: the CLI's ``--scheduler``),
without the experiments passing it along. A store records each case once: a chunk computed twice
(a lost worker's task that Dask retried) adds no second record.
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import contextvars
import hashlib
import json
import multiprocessing
import os
from pathlib import Path

from ..errors import ConfigError, FileFormatError
from ..inputs import read_text
from ..outputs import output_lock, write_text


def case_key(case: dict) -> str:
    """Stable identity of a case (its parameters, canonical JSON)."""
    return hashlib.sha1(json.dumps(case, sort_keys=True).encode()).hexdigest()


class Serial:
    """Run chunks one after the other in this process."""

    def map(self, function, chunks):
        """Yield ``(index, function(chunk))`` for every chunk, in completion order."""
        for index, chunk in enumerate(chunks):
            yield index, function(chunk)


def _single_threaded():
    from ..threads import single_threaded_process

    single_threaded_process()  # one process per core: no numba or BLAS oversubscription


class LocalProcesses:
    """Run chunks on a pool of local processes (one per core by default)."""

    def __init__(self, workers: int | None = None):
        self.workers = workers or os.cpu_count() or 1

    def _pool(self) -> concurrent.futures.ProcessPoolExecutor:
        # "spawn": forking a process whose numba threads already ran is unsafe (OpenMP).
        context = multiprocessing.get_context("spawn")
        return concurrent.futures.ProcessPoolExecutor(self.workers, mp_context=context,
                                                      initializer=_single_threaded)

    def map(self, function, chunks):
        """Yield ``(index, function(chunk))`` for every chunk as the processes finish them."""
        with self._pool() as pool:
            yield from _map_on(pool, function, chunks)


class ProcessPool(LocalProcesses):
    """Local processes kept alive between calls, for callers that run many small sweeps (an
    optimiser's iterations): ``with ProcessPool(workers) as pool: run_cases(..., backend=pool)``.
    """

    def __enter__(self) -> "ProcessPool":
        self._executor = self._pool()
        return self

    def __exit__(self, *exc) -> None:
        self._executor.shutdown(cancel_futures=True)

    def map(self, function, chunks):
        """Yield ``(index, function(chunk))`` for every chunk as the pool finishes them."""
        yield from _map_on(self._executor, function, chunks)


def _map_on(pool, function, chunks):
    futures = {pool.submit(function, chunk): index for index, chunk in enumerate(chunks)}
    try:
        for future in concurrent.futures.as_completed(futures):
            yield futures[future], future.result()
    except BaseException:
        for future in futures:
            future.cancel()
        raise


_ACTIVE: contextvars.ContextVar = contextvars.ContextVar("stickslip_sweep_backend", default=None)


@contextlib.contextmanager
def use_backend(backend):
    """Run every sweep inside this block on ``backend`` (those given no backend of their own)."""
    token = _ACTIVE.set(backend)
    try:
        yield backend
    finally:
        _ACTIVE.reset(token)


def active_backend():
    """The backend of the enclosing :func:`use_backend`, or None."""
    return _ACTIVE.get()


@contextlib.contextmanager
def pool(workers: int | None, parallel: bool = True):
    """The backend for a caller running many sweeps (an optimiser's generations): the active
    backend (:func:`use_backend`) if any, else a :class:`ProcessPool` of ``workers`` kept for the
    whole block, or :class:`Serial` for one worker or when not ``parallel``."""
    active = _ACTIVE.get()
    if active is not None:
        yield active
    elif workers == 1 or not parallel:
        yield Serial()
    else:
        with ProcessPool(workers) as processes:
            yield processes


def holds_spec(path, spec: dict) -> bool:
    """Whether the store at ``path`` records the sweep ``spec`` (False for another sweep or an
    unreadable file)."""
    try:
        first = read_text(path, "a sweep store").splitlines()[:1]
        header = json.loads(first[0])["spec"] if first else None
    except (FileFormatError, json.JSONDecodeError, KeyError, TypeError):
        return False
    return header == json.loads(json.dumps(spec, sort_keys=True))


class Store:
    """JSON-lines record of finished cases; the header line holds the sweep's spec."""

    def __init__(self, path, spec: dict, restart_other: bool = False):
        self.path = Path(path)
        self.spec = spec
        self.done: dict[str, dict] = {}
        if self.path.exists() and not (restart_other and not self.same_spec()):
            self._load()
        else:  # the header is written atomically: an interruption leaves no empty store
            write_text(self.path, json.dumps({"spec": spec}, sort_keys=True) + "\n")

    def _header(self, lines):
        try:
            return json.loads(lines[0])["spec"] if lines else None
        except (json.JSONDecodeError, KeyError, TypeError):
            raise FileFormatError(f"{self.path}: not a stickslip sweep store; remove it") from None

    def same_spec(self) -> bool:
        """Whether the store on disk records this sweep (False for another or an unreadable one)."""
        return holds_spec(self.path, self.spec)

    def _load(self) -> None:
        lines = read_text(self.path, "a sweep store").splitlines()
        header = self._header(lines)
        if header != json.loads(json.dumps(self.spec, sort_keys=True)):
            raise ConfigError(f"{self.path} holds a sweep with other arguments; remove it or "
                              f"pass --overwrite")
        for line in lines[1:]:
            try:
                record = json.loads(line)
                self.done[record["key"]] = record["result"]
            except (json.JSONDecodeError, KeyError, TypeError):
                continue  # a line cut by an interruption: that case is recomputed

    def append(self, cases: list[dict], results: list[dict]) -> None:
        """Record finished cases and their results, flushed to disk at once; a case already
        recorded (a chunk computed twice) is not written again."""
        with self.path.open("a") as handle:
            for case, result in zip(cases, results):
                key = case_key(case)
                if key in self.done:
                    continue
                self.done[key] = result
                handle.write(json.dumps({"key": key, "case": case, "result": result}) + "\n")
            handle.flush()
            os.fsync(handle.fileno())


def run_cases(evaluate, cases: list[dict], *, store=None, spec: dict | None = None,
              backend=None, workers: int | None = None, chunk_size: int = 8,
              progress: bool = True, description: str = "",
              restart_other: bool = False, sink=None, chunk_multiple: int = 1) -> list[dict]:
    """Results of ``evaluate`` for every case, in the order of ``cases``; ``store`` is a path or an
    open :class:`Store`. ``sink(cases, results)``, if given, receives the cases the store already
    holds and then every chunk as it finishes (a zarr grid written while the sweep runs).
    ``chunk_multiple``: every chunk holds a whole number of these runs of consecutive cases
    (whatever size the backend asks for), for an ``evaluate`` whose cases build on each other
    (a speed map's continuation along one column of voltages): a chunk's results then do not
    depend on where the chunks were cut, nor on which were done before a resume.

    A store given by path is locked while the sweep runs (a second process on it is refused); a
    store of another sweep is an error, or restarted with ``restart_other``.
    """
    if store is None or isinstance(store, Store):
        # A Store already open (a caller running many sweeps on one record) is used as it is.
        return _run_cases(evaluate, cases, store, backend, workers, chunk_size, progress,
                          description, sink, chunk_multiple)
    with output_lock(store):
        return _run_cases(evaluate, cases, Store(store, spec or {}, restart_other), backend,
                          workers, chunk_size, progress, description, sink, chunk_multiple)


def _run_cases(evaluate, cases, record, backend, workers, chunk_size, progress, description,
               sink=None, chunk_multiple=1):
    from tqdm import tqdm

    known = record.done if record else {}
    keys = [case_key(case) for case in cases]  # once each (a map has 20 000 cases)
    pending = {key: case for key, case in zip(keys, cases) if key not in known}
    todo, todo_keys = list(pending.values()), list(pending)
    backend = _ACTIVE.get() if backend is None else backend
    if backend is not None and hasattr(backend, "chunking"):
        chunk_size = backend.chunking(len(todo), chunk_size)
    if chunk_multiple > 1:  # whole runs only (chunks of them finish whole, so resumes keep them)
        chunk_size = -(-max(chunk_size, 1) // chunk_multiple) * chunk_multiple
    chunks = [todo[i:i + chunk_size] for i in range(0, len(todo), chunk_size)]
    results = dict(known)
    if sink is not None:
        finished = [(key, case) for key, case in zip(keys, cases) if key in known]
        if finished:
            sink([case for _, case in finished], [known[key] for key, _ in finished])
    if backend is None:
        backend = Serial() if (workers == 1 or len(chunks) <= 1) else LocalProcesses(workers)
    with tqdm(total=len(cases), initial=len(cases) - len(todo), desc=description or "cases",
              unit="case", disable=not progress, leave=False) as bar:
        for index, chunk_results in backend.map(evaluate, chunks):
            chunk = chunks[index]
            if record:
                record.append(chunk, chunk_results)
            if sink is not None:
                sink(chunk, chunk_results)
            first = index * chunk_size
            results.update(zip(todo_keys[first:first + len(chunk)], chunk_results))
            bar.update(len(chunk))
    return [results[key] for key in keys]
