"""Sessions and computations of the workbench, off the request thread.

Each browser tab opens a :class:`Session` (its motor data, its runs, its jobs); a job runs in a
thread pool shared by all sessions (the numba stepper releases the GIL, so runs of several tabs
go in parallel) and is polled by the page. Everything is bounded: sessions kept, runs kept per
session, jobs waiting, so that a busy page is refused with a message rather than a dead server.
"""

from __future__ import annotations

import collections
import concurrent.futures
import secrets
import threading
import time
import traceback
from dataclasses import dataclass, field

from ..errors import ConfigError, ResourceLimitError, StickslipError

MAX_SESSIONS = 64  # browser tabs kept; the least recently seen is dropped beyond
MAX_RUNS = 12  # runs kept per session (the oldest is dropped beyond): results and downloads
MAX_PENDING = 48  # jobs queued or running over all sessions
MAX_PENDING_PER_SESSION = 24  # one tab may start the 20 runs of the concurrency test at once


class UnknownItemError(ConfigError):
    """A session, job or run id the server does not hold (expired, or another tab's)."""


@dataclass
class Job:
    """One computation: ``status`` queued → running → done | error; ``progress`` in [0, 1]."""

    id: str
    kind: str
    status: str = "queued"
    progress: float = 0.0
    message: str = ""
    result: dict | None = None
    started: float = field(default_factory=time.monotonic)

    def report(self, done: float, total: float) -> None:
        """A progress callback ``report(done, total)`` for the library's runs."""
        self.progress = min(1.0, max(0.0, done / total)) if total else 0.0

    def to_dict(self) -> dict:
        """What the page polls: id, kind, status, progress, message, result."""
        return {"id": self.id, "kind": self.kind, "status": self.status,
                "progress": self.progress, "message": self.message, "result": self.result}


@dataclass
class Run:
    """A finished simulation a session keeps: its motor file, Result and label."""

    id: str
    label: str
    data: dict  # the parsed motor file it ran
    result: object  # stickslip.simulate.Result
    summary: dict


class Session:
    """One tab's state: the motor file it edits, its runs (newest last), its jobs."""

    def __init__(self, id: str, data: dict):
        self.id = id
        self.data = data
        self.runs: collections.OrderedDict[str, Run] = collections.OrderedDict()
        self.jobs: dict[str, Job] = {}
        self.seen = time.monotonic()
        self.lock = threading.Lock()

    def add_run(self, run: Run) -> None:
        """Keep ``run`` (the oldest is dropped beyond MAX_RUNS)."""
        with self.lock:
            self.runs[run.id] = run
            while len(self.runs) > MAX_RUNS:
                self.runs.popitem(last=False)

    def run(self, run_id: str) -> Run:
        """The kept run ``run_id``; UnknownItemError when not (or no longer) held."""
        with self.lock:
            if run_id not in self.runs:
                raise UnknownItemError(f"run {run_id!r}: not held (only the last {MAX_RUNS} "
                                       "runs of a tab are kept)")
            return self.runs[run_id]

    def pending(self) -> int:
        """Jobs of this session queued or running."""
        return sum(job.status in ("queued", "running") for job in self.jobs.values())


class Workbench:
    """The server's state: sessions and the thread pool their jobs run in."""

    def __init__(self, data: dict, workers: int = 2):
        if workers < 1:
            raise ConfigError(f"--workers must be >= 1, got {workers}")
        self.data = data  # the motor file a new session starts from
        self.workers = workers
        self.pool = concurrent.futures.ThreadPoolExecutor(max_workers=workers,
                                                          thread_name_prefix="stickslip-web")
        self.sessions: collections.OrderedDict[str, Session] = collections.OrderedDict()
        self.lock = threading.Lock()

    def new_session(self) -> Session:
        """A session on a copy of the starting motor file (the least recently seen dropped
        beyond MAX_SESSIONS)."""
        import copy

        session = Session(secrets.token_urlsafe(12), copy.deepcopy(self.data))
        with self.lock:
            self.sessions[session.id] = session
            while len(self.sessions) > MAX_SESSIONS:
                self.sessions.popitem(last=False)
        return session

    def session(self, session_id) -> Session:
        """The session ``session_id``; UnknownItemError when expired or never opened."""
        with self.lock:
            session = self.sessions.get(str(session_id))
            if session is None:
                raise UnknownItemError("session expired or unknown; reload the page")
            self.sessions.move_to_end(session.id)
        session.seen = time.monotonic()
        return session

    def pending(self) -> int:
        """Jobs queued or running over all sessions."""
        with self.lock:
            sessions = list(self.sessions.values())
        return sum(session.pending() for session in sessions)

    def submit(self, session: Session, kind: str, work) -> Job:
        """Queue ``work(job)`` (a function returning the job's JSON result) for ``session``."""
        if session.pending() >= MAX_PENDING_PER_SESSION:
            raise ResourceLimitError(f"{kind}: this tab already has {session.pending()} jobs "
                                     "waiting; wait for them to finish")
        if self.pending() >= MAX_PENDING:
            raise ResourceLimitError(f"{kind}: the server has {self.pending()} jobs waiting; "
                                     "try again in a moment")
        job = Job(secrets.token_urlsafe(9), kind)
        with session.lock:
            for old in [j for j in session.jobs.values() if j.status in ("done", "error")]:
                if len(session.jobs) < 4 * MAX_PENDING_PER_SESSION:
                    break
                del session.jobs[old.id]
            session.jobs[job.id] = job
        self.pool.submit(self._run, job, work)
        return job

    @staticmethod
    def _run(job: Job, work) -> None:
        job.status = "running"
        try:
            job.result = work(job)
            job.progress = 1.0
            job.status = "done"
        except StickslipError as error:  # a user mistake or an unstable motor: its one line
            job.message = str(error)
            job.status = "error"
        except Exception as error:  # noqa: BLE001 - a bug: one line on the page, the trace here
            traceback.print_exc()
            job.message = f"internal error ({type(error).__name__}: {str(error)[:200]})"
            job.status = "error"

    def job(self, session: Session, job_id: str) -> Job:
        """The job ``job_id`` of ``session`` (another tab's is unknown here)."""
        with session.lock:
            job = session.jobs.get(str(job_id))
        if job is None:
            raise UnknownItemError(f"job {job_id!r}: not a job of this tab")
        return job

    def close(self) -> None:
        """Stop the pool: queued jobs are cancelled, running ones finish on their own."""
        self.pool.shutdown(wait=False, cancel_futures=True)
