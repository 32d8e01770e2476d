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
"""

from __future__ import annotations

import importlib
import pkgutil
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
    """One registered check: the model's value against a reference within a tolerance."""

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

    def within(self, value: float) -> bool:
        """True when ``value`` agrees with the reference within the tolerance."""
        error = abs(value - self.reference)
        limit = 0.0
        if self.rel_tol is not None:
            limit = max(limit, self.rel_tol * abs(self.reference))
        if self.abs_tol is not None:
            limit = max(limit, self.abs_tol)
        return error <= limit


REGISTRY: dict[str, Check] = {}


def check(id: str, *, quantity: str, source: str, reference: float, unit: str,
          rel_tol: float | None = None, abs_tol: float | None = None, quick: bool = True,
          departure: str = ""):
    """Register the decorated function as the model side of a check (see the module docstring)."""
    if rel_tol is None and abs_tol is None:
        raise ConfigError(f"check {id}: give rel_tol or abs_tol")

    def register(compute):
        if id in REGISTRY:
            raise ConfigError(f"check {id} is registered twice")
        topic = compute.__module__.rsplit(".", 1)[-1]
        REGISTRY[id] = Check(id, quantity, source, float(reference), unit, compute, rel_tol,
                             abs_tol, quick, departure, topic)
        return compute

    return register


def all_checks(quick: bool = False) -> list[Check]:
    """Every registered check (importing every module of this package), or the quick subset."""
    for module in pkgutil.iter_modules(__path__):
        importlib.import_module(f"{__name__}.{module.name}")
    return [c for c in REGISTRY.values() if c.quick or not quick]
