"""Drive-signal optimiser: speed, blocked force and noise, with the amplifier's limits (§6.2.3).

The thesis tried QST-2f, then added a third harmonic (QST-3f) by hand to win back speed and
force without losing much of the noise reduction (Fig.6.13). This searches that family
systematically: a pattern ``Σ_k c_k·sin(2πk·f·t + φ_k)``, k = 1..N, normalised like Eq.6.4 to
span [0, ΔV] from 0 V (ΔV the motor's drive amplitude, as for the reference signals), then a dead
time of ``dead_fraction`` patterns at 0 V (Eq.6.6). Decision variables: the relative harmonic
amplitudes c_2..c_N in [0, 1] (c_1 = 1: the normalisation fixes the scale; QST-2f has c_2 = 1/3),
the phases φ_2..φ_N in [−π, π] (φ_1 = 0: a common time shift is no new signal) and the dead
fraction in [0, 1].

Objectives, any subset of: ``speed`` (maximise |steady no-load speed|; a pattern that runs the
motor backwards is as good as its mirror, and the sign is kept in the output), ``force``
(maximise the blocked force along the travel, from the hanging-mode load curve; expensive) and
``dba`` (minimise the sound level, :mod:`stickslip.noise`, calibrated when a calibration is
given). Constraints: the waveform within the actuator's voltage range, C·max|dV/dt| within the
amplifier's current limit (``signal.peak_slope()``), a motor that moves (a step above creep,
:func:`~stickslip.experiments.compare.creep_step`: otherwise the quietest "signal" is one that
does nothing), and optionally a ``max_dba``. Signals the amplifier cannot deliver are not
simulated.

The search is NSGA-II (pymoo). Each generation goes through the sweep engine
(:func:`~stickslip.experiments.sweep.run_cases`): parallel, with a progress bar, and every
evaluated candidate is kept in a store keyed by its parameters, so a rerun with the same seed and
budget replays from the store, and an interrupted one resumes. QST-2f, QST-3f and x² are
evaluated by the same model as references; the report says whether a candidate on the front is
not dominated by QST-3f on (speed, dBA), and whether one dominates it.
"""

from __future__ import annotations

import csv
import functools
import hashlib
import json
import math
import pickle
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import noise
from ..outputs import atomic_path, write_text
from ..outputs import to_jsonable, writable_path
from ..errors import ConfigError, OutputExistsError, StickslipError, unknown_name
from ..motor import Motor
from ..signals import Signal, make_signal, save_signal
from ..simulate import simulate
from .compare import blocked_force, creep_step, current_excess, voltage_excess
from .speedmap import motor_fingerprint
from .sweep import run_cases

OBJECTIVES = ("speed", "force", "dba")
REFERENCES = ("qst2", "qst3", "x2")
DEFAULT_HARMONICS = 3
DEFAULT_POPULATION = 20
BEST_SIGNALS = 5  # front members written as signal files and displacement plots


def harmonic_candidate(coefficients, phases, dead_fraction: float, frequency: float,
                       amplitude: float) -> Signal:
    """The normalised pattern Σ c_k sin(kθ + φ_k) at ``frequency`` spanning [0, ``amplitude``],
    then ``dead_fraction`` of a pattern at 0 V."""
    return make_signal("harmonic", frequency=frequency, amplitude=amplitude,
                       dead_time=dead_fraction / frequency, coefficients=list(coefficients),
                       phases=list(phases))


@dataclass(frozen=True)
class Settings:
    """What an evaluation depends on (everything but the candidate)."""

    motor: Motor
    frequency: float  # [Hz] pattern frequency
    forces: bool  # compute the blocked force
    housing: object = None
    include_friction: bool = False
    periods: int | None = None  # analysed periods of the noise record
    offset: float | None = None  # [dB] calibration shift, None: relative levels
    distance: float = noise.REFERENCE_DISTANCE

    def spec(self) -> dict:
        """Identity of these settings for the store (the motor and housing by fingerprint)."""
        return {"experiment": "signal optimiser", "motor": motor_fingerprint(self.motor),
                "frequency": self.frequency, "forces": self.forces,
                "housing": hashlib.sha1(pickle.dumps(self.housing)).hexdigest(),
                "include_friction": self.include_friction, "periods": self.periods,
                "offset": self.offset, "distance": self.distance}


def case_signal(settings: Settings, case: dict) -> Signal:
    """The drive of a case: a harmonic candidate, or a reference signal by name."""
    amplitude = settings.motor.drive.amplitude
    if "reference" in case:
        return make_signal(case["reference"], frequency=settings.frequency, amplitude=amplitude)
    return harmonic_candidate(case["coefficients"], case["phases"], case["dead_fraction"],
                              settings.frequency, amplitude)


def evaluate_signal(settings: Settings, signal: Signal) -> dict:
    """Speed [m/s, signed], step [m, signed], force [N], dBA and the amplifier margins of one
    drive signal.

    ``voltage_excess`` [V] and ``current_excess`` [A] are <= 0 when the amplifier can deliver
    the signal; otherwise nothing is simulated and speed, force and dBA are NaN. ``failed`` is 1
    when the runs of a deliverable signal failed (a simulation, or a load curve that cannot be
    sized or does not stall; the message is not kept: results are floats).
    """
    motor = settings.motor
    result = {"voltage_excess": voltage_excess(signal, motor),
              "current_excess": current_excess(signal, motor),
              "speed": math.nan, "step": math.nan, "force": math.nan, "dba": math.nan,
              "failed": 0.0}
    if result["voltage_excess"] > 0 or result["current_excess"] > 0:
        return result
    driven = motor.with_drive(signal)
    try:
        estimate = noise.relative_estimate(driven, housing=settings.housing,
                                           include_friction=settings.include_friction,
                                           periods=settings.periods)
        if settings.offset is not None:
            estimate = estimate.scaled(settings.offset, calibrated=True)
        result["dba"] = estimate.at_distance(settings.distance).dba
        result["speed"] = estimate.mean_speed
        result["step"] = estimate.mean_speed * signal.period
        if settings.forces:
            result["force"] = blocked_force(driven, estimate.mean_speed)
    except StickslipError:
        result["failed"] = 1.0
    return result


def evaluate_cases(settings: Settings, cases: list[dict]) -> list[dict]:
    """The sweep engine's evaluate: one result dict of floats per case."""
    return [evaluate_signal(settings, case_signal(settings, case)) for case in cases]


@dataclass(frozen=True)
class Evaluation:
    """One evaluated candidate signal: its case and the results computed for it."""

    case: dict
    result: dict

    @property
    def feasible(self) -> bool:
        """The amplifier can deliver the signal."""
        return self.result["voltage_excess"] <= 0 and self.result["current_excess"] <= 0

    @property
    def simulated(self) -> bool:
        """Feasible, and its simulations succeeded: its objectives are known."""
        return self.feasible and not self.result["failed"]

    def objective(self, name: str) -> float:
        """The value to *minimise* for objective ``name``."""
        if name == "speed":
            return -abs(self.result["speed"])
        if name == "force":
            return -self.result["force"]
        return self.result["dba"]


def dominates(a: Evaluation, b: Evaluation, objectives) -> bool:
    """``a`` is no worse than ``b`` on every objective and better on one (Pareto)."""
    values_a = [a.objective(name) for name in objectives]
    values_b = [b.objective(name) for name in objectives]
    return all(x <= y for x, y in zip(values_a, values_b)) and any(
        x < y for x, y in zip(values_a, values_b))


@dataclass(frozen=True)
class OptimisationResult:
    """A finished signal optimisation: its settings, every evaluation and the Pareto front."""

    motor: str
    frequency: float
    objectives: tuple[str, ...]
    harmonics: int
    seed: int
    budget: int
    calibrated: bool
    max_dba: float | None
    evaluations: tuple[Evaluation, ...]
    references: dict  # name -> Evaluation
    settings: Settings

    @property
    def unit(self) -> str:
        """Unit of the noise levels: dBA, or dBA re an arbitrary reference when uncalibrated."""
        return "dBA" if self.calibrated else "dBA re arbitrary"

    def admissible(self, evaluation: Evaluation) -> bool:
        """Simulated (so feasible for the amplifier), moving and within ``max_dba``."""
        return evaluation.simulated and all(
            value <= 0 for value in _constraints(evaluation, self.settings.motor, self.max_dba))

    @property
    def front(self) -> list[Evaluation]:
        """Admissible candidates no other admissible one dominates, fastest first."""
        pool = [e for e in self.evaluations if self.admissible(e)]
        front = [e for e in pool if not any(dominates(o, e, self.objectives) for o in pool)]
        unique = {_key(e): e for e in front}
        return sorted(unique.values(), key=lambda e: -abs(e.result["speed"]))

    def against(self, reference: str = "qst3") -> dict:
        """Front members on (speed, dBA) against a reference: how many it does not dominate,
        and how many dominate it."""
        pair = ("speed", "dba")
        other = self.references[reference]
        front = self.front
        return {"reference": reference,
                "not_dominated": sum(not dominates(other, e, pair) for e in front),
                "dominating": sum(dominates(e, other, pair) for e in front),
                "front": len(front)}

    def best(self, count: int = BEST_SIGNALS) -> list[Evaluation]:
        """Up to ``count`` front members spread from the fastest to the last (quietest)."""
        front = self.front
        if len(front) <= count:
            return front
        return [front[i] for i in np.unique(np.linspace(0, len(front) - 1, count).round()
                                            .astype(int))]

    def signal(self, evaluation: Evaluation) -> Signal:
        """The drive signal of ``evaluation``'s case."""
        return case_signal(self.settings, evaluation.case)


def decision_bounds(harmonics: int) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper bounds of the decision vector (c_2..c_N, φ_2..φ_N [rad], dead fraction)."""
    extra = harmonics - 1
    return (np.array([0.0] * extra + [-math.pi] * extra + [0.0]),
            np.array([1.0] * extra + [math.pi] * extra + [1.0]))


def decision_case(x: np.ndarray, harmonics: int) -> dict:
    """The case (JSON-able candidate parameters) of a decision vector."""
    extra = harmonics - 1
    return {"coefficients": [1.0] + [float(v) for v in x[:extra]],
            "phases": [0.0] + [float(v) for v in x[extra:2 * extra]],
            "dead_fraction": float(x[-1])}


def optimise_signals(motor: Motor, *, objectives=("speed", "dba"),
                     harmonics: int = DEFAULT_HARMONICS, budget: int = 200,
                     population: int | None = None, seed: int = 1,
                     frequency: float | None = None, max_dba: float | None = None,
                     calibration=None, housing=None, distance: float = noise.REFERENCE_DISTANCE,
                     include_friction: bool = False, periods: int | None = None, store=None,
                     discard_other_store: bool = False, workers: int | None = None,
                     progress: bool = True) -> OptimisationResult:
    """NSGA-II over the harmonic family on ``motor`` (module docstring).

    ``budget``: candidate evaluations in all (generations of ``population``, default
    min(20, budget)); ``frequency``: pattern frequency (default the motor's drive); ``store``: a
    JSON-lines file of evaluated candidates (``discard_other_store``: replace one that holds other
    settings instead of refusing it); ``periods``: analysed periods per noise record.
    """
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.problem import Problem
    from pymoo.problems.static import StaticProblem

    objectives = tuple(objectives)
    for name in objectives:
        if name not in OBJECTIVES:
            raise unknown_name("objective", name, OBJECTIVES)
    if len(set(objectives)) != len(objectives) or len(objectives) < 2:
        raise ConfigError(f"objectives: need two or three different ones of "
                          f"{', '.join(OBJECTIVES)}, got {', '.join(objectives)}")
    if isinstance(harmonics, bool) or not isinstance(harmonics, int) or not 2 <= harmonics <= 12:
        raise ConfigError(f"harmonics: must be an integer in 2..12, got {harmonics!r}")
    if isinstance(budget, bool) or not isinstance(budget, int) or budget < 2:
        raise ConfigError(f"budget: must be an integer >= 2 evaluations, got {budget!r}")
    population = min(DEFAULT_POPULATION, budget) if population is None else int(population)
    if not 2 <= population <= budget:
        raise ConfigError(f"population: must be in 2..budget ({budget}), got {population}")
    frequency = motor.drive.frequency if frequency is None else float(frequency)
    if isinstance(calibration, str):
        calibration = noise.Calibration.parse(calibration)
    settings = Settings(motor, frequency, "force" in objectives, housing, include_friction,
                        periods, None, distance)
    if calibration is not None:
        reference = noise.relative_estimate(motor.with_drive(calibration.drive(motor)),
                                            housing=housing, include_friction=include_friction,
                                            periods=periods)
        settings = Settings(motor, frequency, settings.forces, housing, include_friction, periods,
                            calibration.offset(reference), distance)
    evaluate = functools.partial(evaluate_cases, settings)
    sweep = dict(store=store, spec=settings.spec(), workers=workers, progress=progress,
                 restart_other=discard_other_store)

    lower, upper = decision_bounds(harmonics)
    problem = Problem(n_var=lower.size, n_obj=len(objectives),
                      n_ieq_constr=4 if max_dba is not None else 3, xl=lower, xu=upper)
    algorithm = NSGA2(pop_size=population, eliminate_duplicates=True)
    algorithm.setup(problem, termination=("n_evals", budget), seed=seed, verbose=False)
    evaluations: list[Evaluation] = []
    generation = 0
    while algorithm.has_next():
        offspring = algorithm.ask()
        cases = [decision_case(x, harmonics) for x in offspring.get("X")]
        generation += 1
        results = run_cases(evaluate, cases, description=f"generation {generation}", **sweep)
        batch = [Evaluation(case, result) for case, result in zip(cases, results)]
        evaluations += batch
        F, G = _objectives_and_constraints(batch, objectives, motor, max_dba)
        algorithm.evaluator.eval(StaticProblem(problem, F=F, G=G), offspring)
        algorithm.tell(infills=offspring)
    reference_cases = [{"reference": name} for name in REFERENCES]
    reference_results = run_cases(evaluate, reference_cases, description="references", **sweep)
    return OptimisationResult(
        motor=motor.name, frequency=frequency, objectives=objectives, harmonics=harmonics,
        seed=seed, budget=budget, calibrated=calibration is not None, max_dba=max_dba,
        evaluations=tuple(evaluations),
        references={name: Evaluation(case, result) for name, case, result
                    in zip(REFERENCES, reference_cases, reference_results)},
        settings=settings)


# Stand-in objective values of a candidate without known objectives: the amplifier cannot
# deliver it (NSGA-II then ranks it by its constraint violation alone) or its simulation failed
# (the worst values keep it off the front).
_UNSIMULATED = {"speed": 0.0, "force": 0.0, "dba": 1e3}


def _constraints(evaluation: Evaluation, motor: Motor, max_dba) -> list[float]:
    """Constraint values, <= 0 when satisfied, normalised so that one unit of violation weighs
    alike: a volt range, a current limit, a creep step, 10 dB."""
    result = evaluation.result
    values = [result["voltage_excess"] / motor.actuator.max_voltage,
              result["current_excess"] / motor.amplifier.current_limit,
              1.0 - abs(result["step"]) / creep_step(motor) if evaluation.simulated else 1.0]
    if max_dba is not None:
        values.append((result["dba"] - max_dba) / 10.0 if evaluation.simulated else 1.0)
    return values


def _objectives_and_constraints(batch, objectives, motor: Motor, max_dba):
    F = np.array([[e.objective(name) if e.simulated else _UNSIMULATED[name]
                   for name in objectives] for e in batch])
    return F, np.array([_constraints(e, motor, max_dba) for e in batch])


# -- output ------------------------------------------------------------------------------------
def _key(evaluation: Evaluation) -> str:
    return json.dumps(evaluation.case, sort_keys=True)


PARETO_FIELDS = ("speed", "force", "dba", "voltage_span", "dead_fraction")


def _row(result: OptimisationResult, evaluation: Evaluation, signal_file: str | None) -> dict:
    signal = result.signal(evaluation)
    row = {"speed": evaluation.result["speed"]}
    if result.settings.forces:
        row["force"] = evaluation.result["force"]
    row.update(dba=evaluation.result["dba"], voltage_span=signal.amplitude,
               dead_fraction=signal.dead_time * signal.frequency)
    for k, (coefficient, phase) in enumerate(zip(evaluation.case["coefficients"],
                                                 evaluation.case["phases"]), start=1):
        row[f"coefficient_{k}"] = coefficient
        row[f"phase_{k}"] = phase
    row["signal_file"] = signal_file or ""
    return row


def write_outputs(result: OptimisationResult, folder, *, overwrite: bool = False) -> list[Path]:
    """Write the front and its best signals to ``folder``.

    ``pareto.csv`` and ``pareto.json`` (the front, SI: m/s, N, dB, V; relative harmonic
    amplitudes, phases in rad), ``best_NN.toml`` signal files
    (:func:`~stickslip.signals.save_signal`) with their displacement curves ``best_NN.png``,
    and ``front.png`` with QST-2f, QST-3f and x².
    """
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise OutputExistsError(f"{folder} exists and is not a folder")
    folder.mkdir(parents=True, exist_ok=True)
    best = result.best()
    names = {_key(e): f"best_{i:02d}" for i, e in enumerate(best, start=1)}
    targets = {name: writable_path(folder / name, overwrite) for name in
               ["pareto.csv", "pareto.json", "front.png"]
               + [f"{n}{suffix}" for n in names.values() for suffix in (".toml", ".png")]}
    written = []
    for evaluation in best:
        name = names[_key(evaluation)]
        signal = result.signal(evaluation)
        written.append(save_signal(signal, targets[f"{name}.toml"], overwrite=overwrite))
        run = simulate(result.settings.motor.with_drive(signal), periods=12)
        run.plot(targets[f"{name}.png"], periods=4)
        written.append(targets[f"{name}.png"])
    rows = [_row(result, e, f"{names[_key(e)]}.toml" if _key(e) in names else None)
            for e in result.front]
    with atomic_path(targets["pareto.csv"]) as temporary, temporary.open("w", newline="") as handle:
        fields = list(rows[0]) if rows else [
            name for name in PARETO_FIELDS if name != "force" or result.settings.forces]
        writer = csv.DictWriter(handle, fieldnames=fields)
        writer.writeheader()
        writer.writerows(rows)
    written.append(targets["pareto.csv"])
    summary = {"motor": result.motor, "frequency": result.frequency,
               "objectives": list(result.objectives), "harmonics": result.harmonics,
               "seed": result.seed, "budget": result.budget, "evaluations": len(result.evaluations),
               "calibrated": result.calibrated, "unit": result.unit, "max_dba": result.max_dba,
               "front": rows, "references": {name: e.result for name, e in
                                             result.references.items()},
               "against_qst3": result.against("qst3")}
    write_text(targets["pareto.json"], json.dumps(to_jsonable(summary), indent=2) + "\n")
    written.append(targets["pareto.json"])
    plot_front(result, targets["front.png"])
    written.append(targets["front.png"])
    return written


def plot_front(result: OptimisationResult, path) -> None:
    """Speed (and force) against dBA: every admissible candidate, the front, the references."""
    from ..plotting import _pyplot, finish

    plt = _pyplot()
    panels = [("speed", "|no-load speed| [mm/s]", 1e3)] + (
        [("force", "blocked force [N]", 1.0)] if "force" in result.objectives else [])
    figure, axes = plt.subplots(1, len(panels), figsize=(6 * len(panels), 4.5), squeeze=False)
    admissible = [e for e in result.evaluations if result.admissible(e)]
    front = result.front
    for axis, (key, label, scale) in zip(axes[0], panels):
        axis.plot([e.result["dba"] for e in admissible],
                  [abs(e.result[key]) * scale for e in admissible], ".", color="0.75",
                  label="evaluated")
        axis.plot([e.result["dba"] for e in front], [abs(e.result[key]) * scale for e in front],
                  "o", color="tab:blue", label="front")
        for (name, reference), marker in zip(result.references.items(), ("^", "D", "s")):
            axis.plot(reference.result["dba"], abs(reference.result[key]) * scale, marker,
                      color="tab:red", mfc="none", ms=9, label=name)
        axis.set_xlabel(f"sound level at {result.settings.distance * 100:g} cm [{result.unit}]")
        axis.set_ylabel(label)
        axis.grid(alpha=0.3)
        axis.legend(fontsize=8)
    figure.suptitle(f"{result.motor}: harmonic signals at {result.frequency:g} Hz, "
                    f"{len(result.evaluations)} evaluations")
    finish(figure, path)
