"""Fit free motor parameters to targets: a global multi-start stage, then bounded least squares.

Coordinates: each free parameter maps to u ∈ [0, 1] between its bounds, through log10 on a log
scale (:class:`~stickslip.identify.targets.FreeParameter`). The residual of a target is
(model − measured)/σ with an uncertainty σ, or the relative error times its weight.

1. Global stage: differential evolution over the box (scipy; one generation = one batch), or
   a scrambled Sobol sample ("multistart"); the start point is always a candidate. The best
   distinct points start the local stage. Stick-slip speeds are not smooth in the parameters
   (the number and timing of slips per period change), which traps a local method alone.
2. Local stage: :func:`scipy.optimize.least_squares` (trust-region reflective, bounds [0, 1]) with
   a central-difference Jacobian whose 2n points are evaluated together, its step (FD_STEP)
   wider than the kinks of a stick-slip speed.

The objective is the cost ½Σr² (``least_squares``), or the largest |r| (``minimax``, a
Chebyshev fit): with each uncertainty the band a target must be met within, a minimax fit
below 1 meets every band, which a least-squares fit may not do where the targets pull against
each other (it trades one large residual against several small ones). Its local stage is
sequential linear programming in a trust region (:func:`minimax_stage`).

Every evaluation goes through the sweep engine (:func:`stickslip.experiments.sweep.run_cases`):
in parallel on local processes, with a progress bar, and recorded in a JSON-lines store, so an
interrupted identification rerun with the same store recomputes nothing it had finished (the
algorithms are deterministic: the same points are asked for again).

Statistics at the solution (linearised, Gauss-Newton): cov_u = s²·(JᵀJ)⁻¹ with the residual
variance s² = Σr²/(m − n), standard errors mapped to the parameters by d p/d u, the correlation
matrix, and the singular values of the column-normalised J: a ratio below RANK_TOLERANCE (or a
pair with |corr| > CORRELATION_LIMIT) means the targets cannot separate those parameters.
"""

from __future__ import annotations

import functools
import hashlib
import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..errors import ConfigError, StickslipError
from ..motor import Motor
from . import model, paths
from .targets import FreeParameter, Target

# Difference step in the scaled coordinate u. A steady stick-slip speed is only piecewise
# smooth in the parameters: along SPA35XS's actuator stiffness, ln v wiggles by 0.1-0.2 % with
# kinks about 0.008 apart in u (log scale over its bounds), and the slope of one piece ranges
# from -4 to +2 where the trend is +0.5. A step below that scale returns the slope of a piece,
# not the trend: Gauss-Newton then crawls (at 2e-3 the three-parameter recovery of
# tests/test_identify.py stopped at its evaluation budget 4 % off). A step spanning the kinks
# gives the secant slope of the trend. The differences are central: a forward difference at this
# step errs by O(step) on the smooth targets (frequencies), and where the targets leave a narrow
# valley (free stroke, actuator and ground stiffness correlated at 0.999 in
# benchmarks/bench_identify.py, on SPA35XS with Fig.2.12's actuator asymmetry 0.9) that error
# turned the Gauss-Newton steps off the valley floor: least squares stopped at cost 1e-4 with the
# parameters 6-26 % off, however many iterations it was given; central differences (error
# O(step²)) recover them to 1e-10 for twice the points.
FD_STEP = 1e-2
FAILED_RESIDUAL = 1e3  # residual given to each entry of a run that failed
CORRELATION_LIMIT = 0.95
RANK_TOLERANCE = 1e-4  # smallest/largest singular value of the column-normalised Jacobian
NULL_SHARE = 0.2  # a parameter with this share of the null vector belongs to the combination
DISTINCT = 0.05  # start points of the local stage at least this far apart (max norm in u)
OBJECTIVES = ("least_squares", "minimax")
# minimax trust region in u (max norm): first radius, growth on a step that reduces the worst
# residual, its largest value, and the radius below which the stage stops
MINIMAX_RADIUS, MINIMAX_GROWTH, MINIMAX_LARGEST, MINIMAX_SMALLEST = FD_STEP, 2.0, 0.25, 1e-4


@dataclass(frozen=True)
class Problem:
    """What is fitted: the motor, the targets and the free parameters (picklable)."""

    motor: Motor
    targets: tuple[Target, ...]
    free: tuple[FreeParameter, ...]

    def values(self, u) -> dict[str, float]:
        """Physical values of the free parameters at the unit-cube point ``u``, by path."""
        return {f.path: f.from_unit(float(x)) for f, x in zip(self.free, u)}

    def motor_at(self, u) -> Motor:
        """The motor with the free parameters at the unit-cube point ``u``."""
        return paths.with_values(self.motor, self.values(u))

    def start(self) -> np.ndarray:
        """The start point in the unit cube (given starts, else the motor's values)."""
        return np.array([f.to_unit(f.check_start(paths.get_value(self.motor, f.path)
                                                 if f.start is None else f.start))
                         for f in self.free])

    def start_motor(self) -> Motor:
        """The motor with every free parameter at its start value."""
        return self.motor_at(self.start())

    def scales(self) -> list[np.ndarray]:
        """Residual scale of each target."""
        return [t.scale() for t in self.targets]

    def residuals(self, model_values) -> np.ndarray:
        """Stacked residuals of ``model_values`` (one array per target)."""
        if model_values is None:
            return np.full(sum(t.measured.size for t in self.targets), FAILED_RESIDUAL)
        return np.concatenate([(np.asarray(m) - t.measured) / s for m, t, s
                               in zip(model_values, self.targets, self.scales())])

    def fingerprint(self) -> str:
        """A hash of motor, targets and free parameters (names a resumable store)."""
        return hashlib.sha1(repr((self.motor, self.targets, [
            (t.table and {k: v.tolist() for k, v in t.table.items()}) for t in self.targets],
            self.free)).encode()).hexdigest()


def evaluate_cases(problem: Problem, cases: list[dict]) -> list[dict]:
    """Sweep-engine function: the model values at each case's ``u`` (a failed run: its error)."""
    out = []
    for case in cases:
        try:
            values = model.evaluate(problem.motor_at(case["u"]), problem.targets)
            out.append({"model": [np.asarray(v, dtype=float).tolist() for v in values],
                        "status": "ok"})
        except StickslipError as error:
            out.append({"model": None, "status": str(error)})
    return out


class Evaluator:
    """Evaluates batches of points through the sweep engine, remembering every result."""

    def __init__(self, problem: Problem, store=None, backend=None, workers: int | None = None,
                 progress: bool = True):
        from ..experiments.sweep import Store

        self.problem = problem
        self.backend, self.workers, self.progress = backend, workers, progress
        spec = {"experiment": "identify", "problem": problem.fingerprint()}
        # one open record for the whole identification (not re-read at every batch)
        self.store = None if store is None else Store(store, spec)
        self.known: dict[tuple, dict] = {}
        self.requested = 0
        self.seconds = 0.0

    def __call__(self, points, description: str = "identify") -> list[dict]:
        from ..experiments.sweep import run_cases

        points = [tuple(float(x) for x in p) for p in points]
        todo = list(dict.fromkeys(p for p in points if p not in self.known))
        if todo:
            workers = self.workers or getattr(self.backend, "workers", None) or 1
            chunk = max(1, min(8, math.ceil(len(todo) / workers)))
            started = time.perf_counter()
            results = run_cases(functools.partial(evaluate_cases, self.problem),
                                [{"u": list(p)} for p in todo], store=self.store,
                                backend=self.backend, workers=self.workers,
                                chunk_size=chunk, progress=self.progress,
                                description=description)
            self.seconds += time.perf_counter() - started
            self.requested += len(todo)
            self.known.update(zip(todo, results))
        return [self.known[p] for p in points]

    def residuals(self, points, description: str = "identify") -> list[np.ndarray]:
        """Scaled residuals of the problem at each of ``points``."""
        return [self.problem.residuals(r["model"]) for r in self(points, description)]


@dataclass
class Statistics:
    """Standard errors, correlations and identifiability of a fit (from its Jacobian)."""

    standard_errors: np.ndarray  # physical units, inf where not identifiable
    correlation: np.ndarray
    singular_values: np.ndarray  # of the column-normalised Jacobian, descending
    residual_variance: float
    rank_deficient: bool
    warnings: list[str] = field(default_factory=list)


def jacobian(evaluate: Evaluator, u: np.ndarray, base: np.ndarray) -> np.ndarray:
    """Central differences in u over [u - FD_STEP, u + FD_STEP] clipped to the box (one-sided
    at a bound, where u itself, already evaluated as ``base``, is one end), the 2n points in one
    batch."""
    eye = np.eye(u.size)
    upper = np.minimum(u + FD_STEP, 1.0)
    lower = np.maximum(u - FD_STEP, 0.0)
    points = ([u + eye[i] * (upper[i] - u[i]) for i in range(u.size)]
              + [u - eye[i] * (u[i] - lower[i]) for i in range(u.size)])
    columns = evaluate.residuals(points, "jacobian")
    return np.column_stack([(columns[i] - columns[u.size + i]) / (upper[i] - lower[i])
                            for i in range(u.size)])


def statistics(problem: Problem, u: np.ndarray, residual: np.ndarray,
               J: np.ndarray) -> Statistics:
    """Standard errors, correlations and identifiability at the solution (module docstring)."""
    m, n = J.shape
    dof = m - n
    variance = float(residual @ residual / dof) if dof > 0 else math.nan
    norms = np.linalg.norm(J, axis=0)
    safe = np.where(norms > 0, norms, 1.0)
    _, singular, vt = np.linalg.svd(J / safe, full_matrices=False)
    ratio = singular / singular[0] if singular[0] > 0 else np.zeros_like(singular)
    rank_deficient = bool(np.any(ratio < RANK_TOLERANCE)) or bool(np.any(norms == 0))
    warnings = []
    names = [f.path for f in problem.free]
    # (Jn^T Jn)^-1, a pseudo-inverse over exactly null directions, whose members get σ = inf
    zero = singular <= np.finfo(float).eps * max(singular[0], 1e-300) * max(m, n)
    inverse = np.where(zero, 0.0, 1.0 / np.where(zero, 1.0, singular) ** 2)
    normalised_cov = (vt.T * inverse) @ vt
    cov_u = normalised_cov / np.outer(safe, safe)
    scale = variance if math.isfinite(variance) else 1.0
    sigma_u = np.sqrt(np.abs(np.diag(cov_u)) * scale)
    unseen = (norms == 0) | np.any(np.abs(vt[zero]) > NULL_SHARE, axis=0)
    sigma_u = np.where(unseen, np.inf, sigma_u)
    d = np.sqrt(np.abs(np.diag(normalised_cov)))
    with np.errstate(divide="ignore", invalid="ignore"):
        correlation = normalised_cov / np.outer(d, d)
    correlation[~np.isfinite(correlation)] = np.nan
    correlation[unseen, :] = correlation[:, unseen] = np.nan
    # Members of an exactly null direction v: the limit of a nearly singular J, where the
    # covariance tends to v vᵀ/s² and the correlation to sign(v_i v_j).
    for null in vt[zero]:
        members = np.nonzero(np.abs(null) > NULL_SHARE)[0]
        for i in members:
            for j in members:
                correlation[i, j] = np.sign(null[i] * null[j])
    np.fill_diagonal(correlation, 1.0)
    values = problem.values(u)
    errors = np.array([f.derivative(values[f.path]) * s for f, s in zip(problem.free, sigma_u)])
    for i in range(n):
        if norms[i] == 0:
            warnings.append(f"{names[i]} does not change any target: not identifiable")
    for i in range(n):
        for j in range(i + 1, n):
            if abs(correlation[i, j]) > CORRELATION_LIMIT:
                warnings.append(f"{names[i]} and {names[j]} are not separable by these targets "
                                f"(correlation {correlation[i, j]:+.3f})")
    if rank_deficient and singular[-1] > 0:
        null = vt[-1]
        members = [names[i] for i in np.nonzero(np.abs(null) > NULL_SHARE)[0]]
        combination = " and ".join(members)
        warnings.append(f"rank-deficient Jacobian (singular value ratio {ratio[-1]:.2g}): only a "
                        f"combination of {combination} is identified")
    if not dof > 0:
        warnings.append(f"{m} residuals for {n} parameters: no residual variance, standard "
                        f"errors use s² = 1")
    return Statistics(errors, correlation, singular, variance, rank_deficient, warnings)


@dataclass
class Stage:
    """The best point a stage found: scaled coordinates, residuals, cost ½Σr²."""

    name: str
    u: np.ndarray
    residual: np.ndarray
    evaluations: int

    @property
    def cost(self) -> float:
        """½·Σr² of the stage's residuals."""
        return score(self.residual, "least_squares")

    @property
    def worst(self) -> float:
        """max |r| of the stage's residuals."""
        return score(self.residual, "minimax")

    def score(self, objective: str) -> float:
        """What ``objective`` minimises at the stage's point."""
        return score(self.residual, objective)


def score(residual: np.ndarray, objective: str) -> float:
    """The cost ½Σr² (``least_squares``) or the worst residual max |r| (``minimax``)."""
    if objective == "minimax":
        return float(np.max(np.abs(residual)))
    return 0.5 * float(residual @ residual)


def global_stage(evaluate: Evaluator, start: np.ndarray, samples: int, seed: int,
                 objective: str = "least_squares") -> list[Stage]:
    """The start point and a scrambled Sobol sample of the box, best ``objective`` first."""
    from scipy.stats import qmc

    points = [start]
    if samples > 0:
        sobol = qmc.Sobol(start.size, scramble=True, seed=seed)
        points += list(sobol.random_base2(max(0, math.ceil(math.log2(samples)))))
    residuals = evaluate.residuals(points, "global stage")
    stages = [Stage("global", np.asarray(p), r, 1) for p, r in zip(points, residuals)]
    return sorted(stages, key=lambda s: s.score(objective))


def evolution_stage(evaluate: Evaluator, start: np.ndarray, population: int, generations: int,
                    seed: int, objective: str = "least_squares") -> list[Stage]:
    """Differential evolution (scipy, Storn & Price 1997) over the box, each generation one
    batch of the sweep engine; the start point seeds the initial Sobol population. Returns the
    final population, best first."""
    from scipy.optimize import differential_evolution
    from scipy.stats import qmc

    size = max(5, population) * start.size
    sobol = qmc.Sobol(start.size, scramble=True, seed=seed)
    initial = sobol.random_base2(math.ceil(math.log2(size)))[:size]  # balanced: 2^m points
    initial[0] = start
    seen: dict[tuple, np.ndarray] = {}

    def costs(x):  # x: (n, S), the whole generation
        points = list(x.T)
        residuals = evaluate.residuals(points, "differential evolution")
        for p, r in zip(points, residuals):
            seen[tuple(p)] = r
        return np.array([score(r, objective) for r in residuals])

    differential_evolution(costs, [(0.0, 1.0)] * start.size, init=initial, maxiter=generations,
                           vectorized=True, updating="deferred", polish=False, seed=seed,
                           tol=1e-3, mutation=(0.5, 1.0), recombination=0.7)
    stages = [Stage("global", np.asarray(p), r, 1) for p, r in seen.items()]
    return sorted(stages, key=lambda s: s.score(objective))


def local_stage(evaluate: Evaluator, start: Stage, max_iterations: int) -> Stage:
    """Bounded least squares (trf) from ``start``."""
    from scipy.optimize import least_squares

    def fun(u):
        return evaluate.residuals([np.clip(u, 0.0, 1.0)], "least squares")[0]

    def jac(u):
        u = np.clip(u, 0.0, 1.0)
        return jacobian(evaluate, u, fun(u))

    before = evaluate.requested
    solution = least_squares(fun, start.u, jac=jac, bounds=(0.0, 1.0), method="trf",
                             x_scale=1.0, xtol=1e-10, ftol=1e-12, gtol=1e-10,
                             max_nfev=max_iterations)
    u = np.clip(solution.x, 0.0, 1.0)
    return Stage("least squares", u, fun(u), evaluate.requested - before)


def minimax_stage(evaluate: Evaluator, start: Stage, max_iterations: int) -> Stage:
    """Minimise max |r| from ``start`` by sequential linear programming: at u with residuals r
    and Jacobian J, the step d of the linear program min t subject to −t ≤ r + J·d ≤ t within
    the box and the trust region |d|∞ ≤ ρ (scipy's HiGHS); a step that lowers the worst
    residual is kept and ρ grows, else ρ halves. Stops after ``max_iterations`` trial points
    (Jacobians excluded, as in :func:`local_stage`), or when ρ < MINIMAX_SMALLEST."""
    from scipy.optimize import linprog

    before = evaluate.requested
    u, residual = np.asarray(start.u, dtype=float), start.residual
    radius, n, m = MINIMAX_RADIUS, start.u.size, start.residual.size
    objective = np.r_[np.zeros(n), 1.0]  # variables (d, t)
    J = jacobian(evaluate, u, residual)
    for _ in range(max_iterations):
        if radius < MINIMAX_SMALLEST:
            break
        rows = np.r_[np.c_[J, -np.ones(m)], np.c_[-J, -np.ones(m)]]
        bounds = [(max(-u[i], -radius), min(1.0 - u[i], radius)) for i in range(n)]
        plan = linprog(objective, A_ub=rows, b_ub=np.r_[-residual, residual],
                       bounds=bounds + [(0.0, None)], method="highs")
        if plan.status != 0:  # the program is always feasible (t large): numerical trouble
            break
        trial = np.clip(u + plan.x[:n], 0.0, 1.0)
        got = evaluate.residuals([trial], "minimax")[0]
        if score(got, "minimax") < score(residual, "minimax"):
            u, residual = trial, got
            radius = min(radius * MINIMAX_GROWTH, MINIMAX_LARGEST)
            J = jacobian(evaluate, u, residual)
        else:
            radius /= 2.0
    return Stage("minimax", u, residual, evaluate.requested - before)


def distinct_starts(stages: list[Stage], count: int) -> list[Stage]:
    """The ``count`` best points at least DISTINCT apart."""
    chosen: list[Stage] = []
    for stage in stages:
        if all(np.max(np.abs(stage.u - c.u)) >= DISTINCT for c in chosen):
            chosen.append(stage)
        if len(chosen) == count:
            break
    return chosen


def check_problem(problem: Problem) -> None:
    """Refuse a problem without targets or free parameters, or with bad bounds."""
    if not problem.targets:
        raise ConfigError("identify: no targets given")
    if not problem.free:
        raise ConfigError("identify: no free parameters given ([[free]] in the targets file, "
                          "or free=...)")
    for f in problem.free:
        paths.validate_path(problem.motor, f.path)
    problem.start()  # every start value inside its bounds
