"""Parameter identification: fit a motor's parameters to measurements (docs/identify.md).

    import stickslip
    motor = stickslip.load_preset("SPA35XS")
    fit = stickslip.identify(motor, "targets.toml")          # [[free]] from the file
    fit = stickslip.identify(motor, "targets.toml", free=[
        {"path": "actuator.free_stroke", "lower": "10 um", "upper": "100 um"}])
    print(fit.values, fit.standard_errors, fit.warnings)
    fit.write("out/")                                        # motor file, tables, plots, JSON

Modules: ``targets`` (the targets file), ``paths`` (parameters by motor-file path), ``model``
(each target kind through the project's experiments), ``fit`` (global stage, least squares,
statistics), ``sensitivity`` (Morris), ``report`` (the output folder).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ConfigError, SimulationError, unknown_name
from ..motor import Motor
from .fit import OBJECTIVES, Evaluator, Problem, Statistics, check_problem, distinct_starts, \
    evolution_stage, global_stage, jacobian, local_stage, minimax_stage, score, statistics
from .targets import FreeParameter, Target, Targets, load_targets, parse_free, targets_from_dict

GLOBAL_METHODS = ("differential_evolution", "multistart")
SAMPLES_PER_PARAMETER = 8  # multistart: Sobol points per free parameter
POPULATION = 8  # differential evolution: members per free parameter
GENERATIONS = 25
STARTS = 2  # local least-squares runs from the best distinct global points
MAX_ITERATIONS = 40  # residual evaluations of one local run (Jacobians excluded)


@dataclass
class Identification:
    """The result of :func:`identify`."""

    problem: Problem
    targets: Targets
    motor: Motor  # fitted
    u: np.ndarray
    residual: np.ndarray
    model_values: list
    start_values: dict
    values: dict
    stats: Statistics
    stages: list = field(default_factory=list)
    sensitivity: dict | None = None
    evaluations: int = 0
    evaluation_seconds: float = 0.0
    seconds: float = 0.0
    objective: str = "least_squares"

    @property
    def standard_errors(self) -> dict:
        """Standard error of each fitted parameter by path, in its physical unit."""
        return {f.path: float(s) for f, s in zip(self.problem.free, self.stats.standard_errors)}

    @property
    def correlation(self) -> np.ndarray:
        """Correlation matrix of the fitted parameters."""
        return self.stats.correlation

    @property
    def warnings(self) -> list[str]:
        """Identifiability warnings of the fit."""
        return self.stats.warnings

    @property
    def cost(self) -> float:
        """½·Σr² of the scaled residuals at the fit."""
        return score(self.residual, "least_squares")

    @property
    def worst(self) -> float:
        """The largest |scaled residual| at the fit (what ``minimax`` minimises)."""
        return score(self.residual, "minimax")

    def write(self, folder, overwrite: bool = False, motor_text: str | None = None,
              motor_file=None) -> dict:
        """Write the output folder (see :mod:`stickslip.identify.report`); the fitted motor
        file starts from ``motor_text``, the file or preset ``motor_file``, or the preset the
        motor is named after. Returns the paths written."""
        from .report import write_report

        return write_report(self, folder, overwrite=overwrite, motor_text=motor_text,
                            motor_file=motor_file)


def _as_targets(targets) -> Targets:
    if isinstance(targets, Targets):
        return targets
    if isinstance(targets, (str, Path)):
        return load_targets(targets)
    if isinstance(targets, dict):
        return targets_from_dict(targets)
    items = tuple(targets)
    if not all(isinstance(t, Target) for t in items):
        raise ConfigError("targets: give a targets file, a Targets, or a list of Target")
    return Targets(items)


def _as_free(free) -> tuple[FreeParameter, ...]:
    out = []
    for i, item in enumerate(free):
        out.append(item if isinstance(item, FreeParameter) else parse_free(dict(item), i + 1))
    return tuple(out)


def identify(motor: Motor, targets, free=None, *, workers: int | None = 1, store=None,
             backend=None, method: str = "differential_evolution", samples: int | None = None,
             population: int = POPULATION, generations: int = GENERATIONS, starts: int = STARTS,
             max_iterations: int = MAX_ITERATIONS, sensitivity: bool = True,
             trajectories: int | None = None, seed: int = 0, objective: str = "least_squares",
             progress: bool = False) -> Identification:
    """Fit the free parameters of ``motor`` to ``targets`` (module docstring).

    ``targets``: a targets file, a :class:`Targets` or a list of :class:`Target`. ``free``: a
    list of :class:`FreeParameter` or of dicts with the keys of a ``[[free]]`` table (units as
    strings); None takes the targets file's. ``workers``: local processes (None: every core);
    ``store``: a JSON-lines file recording every evaluation, so an interrupted identification
    resumes; ``method``: the global stage, ``differential_evolution`` (``population`` members
    per parameter, at most ``generations``) or ``multistart`` (``samples`` Sobol points,
    default 8 per parameter); ``starts``: local runs from the best distinct points;
    ``objective``: ``least_squares`` (½Σr², bounded least squares) or ``minimax`` (the largest
    |r|, sequential linear programming: every target within its uncertainty when it ends
    below 1).
    """
    from ..experiments.sweep import pool as sweep_pool
    from .sensitivity import TRAJECTORIES, morris

    began = time.perf_counter()
    targets = _as_targets(targets)
    free = targets.free if free is None else _as_free(free)
    problem = Problem(motor, targets.targets, tuple(free))
    check_problem(problem)
    if method not in GLOBAL_METHODS:
        raise unknown_name("global method", method, GLOBAL_METHODS)
    if objective not in OBJECTIVES:
        raise unknown_name("objective", objective, OBJECTIVES)
    if workers is not None and workers < 1:
        raise ConfigError(f"workers: must be >= 1, got {workers}")
    samples = SAMPLES_PER_PARAMETER * len(free) if samples is None else samples
    pool = None
    if backend is None:  # the active backend (a Dask cluster), local processes, or serial
        pool = sweep_pool(workers)
        backend = pool.__enter__()
    try:
        evaluate = Evaluator(problem, store=store, backend=backend, workers=workers,
                             progress=progress)
        start = problem.start()
        ranked = (evolution_stage(evaluate, start, population, generations, seed, objective)
                  if method == "differential_evolution"
                  else global_stage(evaluate, start, samples, seed, objective))
        ranked[0].name, ranked[0].evaluations = method, evaluate.requested
        stages = [ranked[0]]
        local = minimax_stage if objective == "minimax" else local_stage
        for candidate in distinct_starts(ranked, max(1, starts)):
            stages.append(local(evaluate, candidate, max_iterations))
        best = min(stages, key=lambda s: s.score(objective))
        J = jacobian(evaluate, best.u, best.residual)
        stats = statistics(problem, best.u, best.residual, J)
        analysis = (morris(evaluate, trajectories or TRAJECTORIES, seed)
                    if sensitivity else None)
        final = evaluate([best.u])[0]
        if final["model"] is None:
            raise SimulationError(f"identify: the model fails at the best point found "
                                  f"({final['status']}); every point tried failed or the "
                                  f"bounds reach parameters the model refuses")
    finally:
        if pool is not None:
            pool.__exit__(None, None, None)
    values = problem.values(best.u)
    return Identification(
        problem=problem, targets=targets, motor=problem.motor_at(best.u), u=best.u,
        residual=best.residual, model_values=final["model"],
        start_values=problem.values(start), values=values, stats=stats, stages=stages,
        sensitivity=analysis, evaluations=evaluate.requested,
        evaluation_seconds=evaluate.seconds, seconds=time.perf_counter() - began,
        objective=objective)


__all__ = ["FreeParameter", "Identification", "Target", "Targets", "identify", "load_targets"]
