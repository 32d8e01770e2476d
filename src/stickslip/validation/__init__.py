"""Registry of quantitative checks of the model (thesis numbers, closed forms, benchmarks).

Each physics topic contributes its checks in a module of this package (``validation/friction.py``,
``validation/thesis_speeds.py``, ...) with the :func:`check` decorator::

    @check("fig3.8-tribometer-speed", quantity="SPA-tribometer no-load speed",
           source="thesis Fig.3.8", reference=20e-3, unit="mm/s", rel_tol=0.10)
    def _():
        return stickslip.simulate(stickslip.load_preset("SPA-tribometer")).metrics()["mean_speed"]

The decorated function computes the model value in SI (``reference`` is in SI too; ``unit`` is
only how the report prints both). It returns a float, or a :class:`Measured` carrying a plot of
the curve behind the number. ``quick=False`` keeps a check out of ``stickslip validate --quick``
(the subset the test suite runs). A check the model is known to miss keeps its tolerance and
gets ``departure="why"``: it is reported as a departure with its explanation, never hidden.

:func:`evaluate` runs one check into an :class:`Outcome` (timed; an exception inside the check
is an ``error`` outcome with its one-line reason, never a crash of the report), with the status

* ``pass``: the model value is within the tolerance of the reference (a declared departure that
  passes is a pass, and says its departure text can go);
* ``departure``: outside the tolerance, with a declared ``departure`` explanation;
* ``fail``: outside the tolerance, nothing declared;
* ``error``: the check raised, or returned something that is not a finite number (a check
  module that fails to import is one ``import-<module>`` check with this status).

``stickslip validate`` (``cli/validate.py``) selects, runs and reports them (``report.py``).
"""

from __future__ import annotations

import fnmatch
import importlib
import math
import pkgutil
import time
from dataclasses import dataclass, field
from typing import Callable

from ..errors import ConfigError


@dataclass(frozen=True)
class Measured:
    """A model value with an optional plot ``plot(ax)`` of the curve it comes from."""

    value: float
    plot: Callable | None = None
    detail: str = ""


@dataclass(frozen=True)
class Check:
    id: str
    quantity: str
    source: str
    reference: float  # SI
    unit: str  # display unit of reference and model value, e.g. "mm/s"
    compute: Callable[[], float | Measured] = field(repr=False)
    rel_tol: float | None = None
    abs_tol: float | None = None  # SI
    quick: bool = True
    departure: str = ""
    topic: str = ""

    @property
    def limit(self) -> float:
        """The largest accepted |model − reference| (SI): the larger of both tolerances."""
        limit = 0.0
        if self.rel_tol is not None:
            limit = max(limit, self.rel_tol * abs(self.reference))
        if self.abs_tol is not None:
            limit = max(limit, self.abs_tol)
        return limit

    def within(self, value: float) -> bool:
        """True when ``value`` agrees with the reference within the tolerance."""
        return abs(value - self.reference) <= self.limit


REGISTRY: dict[str, Check] = {}


def check(id: str, *, quantity: str, source: str, reference: float, unit: str,
          rel_tol: float | None = None, abs_tol: float | None = None, quick: bool = True,
          departure: str = ""):
    """Register the decorated function as the model side of a check (see the module docstring)."""
    if not id or id != id.strip() or "\n" in id:
        raise ConfigError(f"check id {id!r}: must be a non-empty single line without outer spaces")
    if rel_tol is None and abs_tol is None:
        raise ConfigError(f"check {id}: give rel_tol or abs_tol")
    for name, value in (("reference", reference), ("rel_tol", rel_tol), ("abs_tol", abs_tol)):
        if value is not None and not math.isfinite(float(value)):
            raise ConfigError(f"check {id}: {name} must be finite, got {value!r}")
    for name, value in (("rel_tol", rel_tol), ("abs_tol", abs_tol)):
        if value is not None and float(value) < 0:
            raise ConfigError(f"check {id}: {name} must be >= 0, got {value!r}")

    def register(compute):
        topic = compute.__module__.rsplit(".", 1)[-1]
        if id in REGISTRY:
            raise ConfigError(f"check {id} is registered twice (validation/{REGISTRY[id].topic}.py "
                              f"and validation/{topic}.py)")
        REGISTRY[id] = Check(id, quantity, source, float(reference), unit, compute, rel_tol,
                             abs_tol, quick, departure, topic)
        return compute

    return register


# A check module that cannot be imported becomes one ``error`` check, not a crash of the report.
IMPORT_FAILURES: dict[str, Check] = {}


def _import_failure(name: str, error: Exception) -> Check:
    def compute():
        raise error

    return Check(f"import-{name}", f"import of validation/{name}.py", "the check module itself",
                 0.0, "", compute, abs_tol=0.0, topic=name)


def all_checks(quick: bool = False) -> list[Check]:
    """Every registered check (importing every module of this package), or the quick subset."""
    for module in pkgutil.iter_modules(__path__):
        if module.name in IMPORT_FAILURES:
            continue
        try:
            importlib.import_module(f"{__name__}.{module.name}")
        except Exception as error:  # noqa: BLE001 - reported as an error outcome
            IMPORT_FAILURES[module.name] = _import_failure(module.name, error)
    checks = list(REGISTRY.values()) + list(IMPORT_FAILURES.values())
    return [c for c in checks if c.quick or not quick]


def select(checks: list[Check], pattern: str | None) -> list[Check]:
    """The checks whose id or topic matches ``pattern`` (a glob; plain text matches a part)."""
    if pattern is None:
        return list(checks)
    glob = pattern if any(c in pattern for c in "*?[") else f"*{pattern}*"
    chosen = [c for c in checks if fnmatch.fnmatchcase(c.id, glob)
              or fnmatch.fnmatchcase(c.topic, glob)]
    if not chosen:
        topics = sorted({c.topic for c in checks})
        raise ConfigError(f"--only {pattern!r} matches no check id or topic; topics: "
                          f"{', '.join(topics)}")
    return chosen


@dataclass(frozen=True)
class Outcome:
    """One evaluated check: its status, model value (SI) and how long it took."""

    check: Check
    status: str  # pass | departure | fail | error
    value: float | None
    seconds: float
    reason: str = ""  # why an error is one, or the check's detail text
    plot: Callable | None = field(default=None, repr=False)

    @property
    def error(self) -> float | None:
        """Model − reference (SI), None for an error outcome."""
        return None if self.value is None else self.value - self.check.reference

    @property
    def relative_error(self) -> float | None:
        if self.value is None or self.check.reference == 0:
            return None
        return self.error / abs(self.check.reference)

    @property
    def failed(self) -> bool:
        """A failure that is not a declared departure (fails the report)."""
        return self.status in ("fail", "error")


def one_line(error: BaseException) -> str:
    """``Type: first line of the message`` of an exception."""
    text = str(error).strip().splitlines()
    return f"{type(error).__name__}: {text[0]}" if text else type(error).__name__


def evaluate(check: Check) -> Outcome:
    """Run one check; its own exceptions become an ``error`` outcome (never raised)."""
    start = time.perf_counter()
    try:
        result = check.compute()
    except Exception as error:  # noqa: BLE001 - a broken check is reported, not fatal
        return Outcome(check, "error", None, time.perf_counter() - start, one_line(error))
    seconds = time.perf_counter() - start
    measured = result if isinstance(result, Measured) else Measured(result)
    try:
        value = float(measured.value)
    except (TypeError, ValueError):
        return Outcome(check, "error", None, seconds,
                       f"returned {type(measured.value).__name__}, expected a number")
    if not math.isfinite(value):
        return Outcome(check, "error", None, seconds, f"model value is {value}")
    if check.within(value):
        status = "pass"
    else:
        status = "departure" if check.departure else "fail"
    return Outcome(check, status, value, seconds, measured.detail, measured.plot)


def run_checks(checks: list[Check], progress: Callable[[int, Outcome], None] | None = None
               ) -> list[Outcome]:
    """Evaluate ``checks`` in order; ``progress(index, outcome)`` after each."""
    outcomes = []
    for index, item in enumerate(checks):
        outcomes.append(evaluate(item))
        if progress is not None:
            progress(index, outcomes[-1])
    return outcomes


def summary_line(outcomes: list[Outcome]) -> str:
    """``N checks: P pass, D departures, F fail`` (errors count as failures and are named)."""
    count = {status: sum(o.status == status for o in outcomes)
             for status in ("pass", "departure", "fail", "error")}
    line = (f"{len(outcomes)} checks: {count['pass']} pass, {count['departure']} departures, "
            f"{count['fail'] + count['error']} fail")
    if count["error"]:
        line += f" ({count['error']} raised an error)"
    return line
