"""Automated design search (§7.2: "could be automated by means of an optimisation genetic
algorithm"): NSGA-II (pymoo) over catalogue actuator × oscillating mass × moving mass ×
preload × signal family × frequency × dead time.

Each candidate is first screened by the milestones (:mod:`.milestones`: frequency below the
slip-phase resonance, frequency the supply follows at full voltage, friction force and slip
force); a screened-out candidate is not simulated and its constraint violation ranks it. The
others are simulated by the batch kernel (:func:`stickslip.experiments.batch.steady_speeds`,
both ways), and, when noise is the priority or a housing is given, by the noise estimate
(:func:`stickslip.noise.relative_estimate`). Every generation goes through the sweep engine
(:func:`stickslip.experiments.sweep.run_cases`): parallel, with a progress bar, every evaluated
candidate stored, so an interrupted search resumes and a rerun replays.

The force target is a constraint by simulation: a candidate that meets the speed target both
ways (and only such a one: a load curve costs 10-100 times a steady speed) has its load curve
simulated both ways (the hanging-mode spring test, Fig.6.12, by
:func:`stickslip.experiments.compare.blocked_force`), and the worse direction's blocked force
must carry the force target plus the payload's weight uphill (:func:`.milestones.
required_force`). The μ·F_N milestone (Fig.4.9) only screens: it is an upper bound, and a loose
one.

Objectives (minimised): the relative speed error against the spec (the worse direction), the
motor's mass (actuator + OM + MM), and the dBA level when noise is the priority. Constraints:
the screening milestones (lifetime wear at the candidate's preload among them), the speed
within its tolerance both ways, the simulated blocked force, a run that succeeded and the dBA
cap.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import math
import pickle
import tomllib
from dataclasses import dataclass

import numpy as np

from .. import noise
from ..config import motor_from_dict, preset_text
from ..errors import ConfigError, StickslipError
from ..experiments.batch import steady_speeds
from ..experiments.compare import blocked_force
from ..experiments.sweep import pool as sweep_pool, run_cases
from ..motor import Motor
from ..signals import make_signal
from . import milestones as ms
from .catalogue import ACTUATOR_Q, CatalogueActuator
from .spec import Spec

DEFAULT_POPULATION = 16
DEFAULT_BUDGET = 96
# The friction law of a designed motor: the LuGre parameters of Table 5.1, as the presets use
# (the milestones size with the thesis' design value μ ≈ 0.5, Fig.4.9).
FRICTION_PRESET = "SPA-tribometer"
# Default search ranges where the spec gives none (assumptions: around the thesis' motors,
# 0.5 g (SPA35XS, Table 5.1) to 20 g (tribometer, Fig.3.8) for the OM).
DEFAULT_OM = (0.3e-3, 20e-3)
DEFAULT_MM = (0.5e-3, 60e-3)
# The free preload ranges over [F_N, PRELOAD_SPAN·F_N] from the force milestone (F_N = F/μ):
# assumption: the simulated blocked force of the designs is 10-30 % of μ·F_N (the tribometer
# design 0.64 N at 5 N, the QST-3f designs on APA35XS 0.25 N at 4.2 N), so the preload that
# delivers a force target by simulation is several times the μ·F_N sizing.
PRELOAD_SPAN = 10.0


@dataclass(frozen=True)
class Settings:
    """What an evaluation depends on: the spec and the candidate actuators."""

    spec: Spec
    catalogue: tuple[CatalogueActuator, ...]
    housing: object = None
    offset: float | None = None  # [dB] calibration shift

    @property
    def actuators(self) -> dict[str, CatalogueActuator]:
        """The catalogue's actuators by name."""
        return {a.name: a for a in self.catalogue}

    @property
    def noise(self) -> bool:
        """True when the search estimates noise."""
        return self.spec.noise_priority or self.housing is not None

    def fingerprint(self) -> dict:
        """A hash of the settings (names a resumable store)."""
        return {"experiment": "design search",
                "settings": hashlib.sha1(pickle.dumps(self)).hexdigest()}


def _friction() -> dict:
    return tomllib.loads(preset_text(FRICTION_PRESET))["contact"]["friction"]


def motor_table(spec: Spec, actuator: CatalogueActuator, case: dict) -> dict:
    """The motor file (a TOML table, SI numbers with their sources) of a candidate."""
    moving = case["oscillating_mass"] + (case["moving_mass"] if spec.mechanism is None else
                                         _reduced_mass(spec, case))
    mounting = spec.mounting_stiffness
    casing = actuator.casing_mass
    cat = f"catalogue {actuator.name}: "
    table = {
        "name": f"{spec.name}-{actuator.name}",
        "description": f"designed by `stickslip design` for the specification {spec.name}",
        "reference": "thesis §7.2 (Fig.7.1) design methodology",
        "actuator": {
            "name": actuator.name,
            "stiffness": {"value": actuator.stiffness,
                          "source": cat + actuator.sources.get("stiffness", "")},
            "free_stroke": {"value": actuator.free_stroke,
                            "source": cat + actuator.sources.get("free_stroke", "")},
            "capacitance": {"value": actuator.capacitance,
                            "source": cat + actuator.sources.get("capacitance", "")},
            "max_voltage": {"value": min(actuator.max_voltage, spec.voltage[1]),
                            "source": "the lower of the catalogue and the supply"},
            "min_voltage": {"value": max(actuator.min_voltage, spec.voltage[0]),
                            "source": "the higher of the catalogue and the supply"},
            "damping": {"value": math.sqrt(actuator.stiffness * moving) / ACTUATOR_Q,
                        "source": f"assumption: Q = {ACTUATOR_Q:g} on the actuator mode (§5.2)"},
        },
        "structure": {
            "type": "lumped",
            "oscillating_mass": {"value": case["oscillating_mass"], "source": "design search"},
            "casing_mass": {"value": casing, "source": cat + actuator.sources.get(
                "casing_mass", "")},
            "ground_stiffness": {"value": "rigid" if math.isinf(mounting) else mounting,
                                 "source": "specification [mounting] stiffness"},
            "ground_damping": {"value": 0.0 if math.isinf(mounting) else
                               math.sqrt(mounting * casing) / ACTUATOR_Q,
                               "source": f"assumption: Q = {ACTUATOR_Q:g} on the mounting"},
        },
        "contact": {"normal_force": {"value": case["normal_force"], "source": "design search"},
                    "friction": _friction()},
        "slider": {"mass": {"value": case["moving_mass"], "source": "design search"}},
        "amplifier": {"current_limit": {"value": spec.current_limit,
                                        "source": "specification [supply]"}},
        "drive": {"signal": case["signal"], "frequency": case["frequency"],
                  "dead_time": case["dead_fraction"] / case["frequency"],
                  "amplitude": min(actuator.max_voltage, spec.voltage[1])},
    }
    if spec.payload_angle:
        table["slider"]["load"] = {"kind": "gravity", "angle": spec.payload_angle}
    if spec.mechanism is not None:  # the spec's mechanism drives the contact, not a slider
        del table["slider"]
        table["mechanism"] = dict(spec.mechanism)
        if "gear_ratio" in case:
            table["mechanism"]["ratio"] = {"value": case["gear_ratio"],
                                           "source": "design search"}
    return table


def _reduced_mass(spec: Spec, case: dict) -> float:
    """The mechanism's mass at the contact [kg] (its equivalent slider's)."""
    return spec.mechanism_model(case.get("gear_ratio")).driven_slider().mass


def contact_spec(spec: Spec, case: dict) -> Spec:
    """The spec's targets at the contact of ``case`` (its gear ratio when searched)."""
    return spec.at_contact(case.get("gear_ratio"))


def design_motor(spec: Spec, actuator: CatalogueActuator, case: dict) -> Motor:
    """The motor of ``case`` built on ``actuator`` for ``spec``."""
    return motor_from_dict(motor_table(spec, actuator, case), origin=f"design {spec.name}")


def screen(spec: Spec, actuator: CatalogueActuator, case: dict) -> list[ms.Milestone]:
    """The candidate-level milestones: slip resonance, supply, force, payload and the pin's
    wear over the lifetime at the candidate's preload."""
    resonance = ms.slip_resonance(actuator.stiffness, case["oscillating_mass"],
                                  spec.mounting_stiffness)
    amplitude = min(actuator.max_voltage, spec.voltage[1])
    supply = ms.supply_frequency(case["signal"], actuator.capacitance, spec.current_limit,
                                 amplitude, case["dead_fraction"])
    return [ms.frequency(case["frequency"], resonance, case["signal"], f"{actuator.name}: "),
            ms._upper("supply", case["frequency"], supply, "Hz", f"{actuator.name}: "
                      f"{case['signal']} with {case['dead_fraction']:.2g} patterns of dead time"),
            ms.force(spec, actuator, case["normal_force"]),
            ms._upper("budget", spec.payload_mass, case["moving_mass"], "kg",
                      "the moving mass carries the payload"),
            ms.lifetime(spec, case["normal_force"])]


def speed_error(spec: Spec, forward: float, backward: float) -> float:
    """The worse relative error of |v| against the target, over both directions."""
    return max(abs(abs(forward) / spec.speed.value - 1.0),
               abs(abs(backward) / spec.backward_speed.value - 1.0))


def speed_tolerance(spec: Spec) -> float:
    """The tighter of the two directions' speed tolerances."""
    return min(spec.speed.tolerance, spec.backward_speed.tolerance)


def evaluate_case(settings: Settings, case: dict) -> dict:
    """Milestone violations, then speeds both ways [m/s], peak current [A] and dBA."""
    spec = contact_spec(settings.spec, case)
    actuator = settings.actuators[case["actuator"]]
    checks = screen(spec, actuator, case)
    result = {f"violation_{m.key}": min(max(0.0, -m.margin), 1e3) for m in checks}
    result.update(forward_speed=math.nan, backward_speed=math.nan, dba=math.nan,
                  peak_current=math.nan, blocked_force=math.nan, violation_simulated_force=0.0,
                  simulated=0.0, failed=0.0)
    if any(not m.passed for m in checks):
        return result
    motor = design_motor(spec, actuator, case)
    forward, backward = steady_speeds([motor, motor.with_drive(motor.drive.reversed())])
    result["simulated"] = 1.0
    if forward.status != "ok" or backward.status != "ok":
        result["failed"] = 1.0
        return result
    result["forward_speed"] = forward.mean_speed
    result["backward_speed"] = backward.mean_speed
    result["peak_current"] = actuator.capacitance * motor.drive.peak_slope()
    if spec.force is not None and speed_error(spec, forward.mean_speed, backward.mean_speed
                                              ) <= speed_tolerance(spec):
        # Screened by the speed: only candidates that meet it get their load curves.
        try:
            forces = [blocked_force(m, run.mean_speed) for m, run in
                      ((motor, forward), (motor.with_drive(motor.drive.reversed()), backward))]
        except StickslipError:
            result["failed"] = 1.0
            return result
        result["blocked_force"] = min(forces)
        result["violation_simulated_force"] = max(
            0.0, 1.0 - result["blocked_force"] / ms.required_force(spec))
    if settings.noise:
        try:
            estimate = noise.relative_estimate(motor, housing=settings.housing)
            if settings.offset is not None:
                estimate = estimate.scaled(settings.offset, calibrated=True)
            result["dba"] = estimate.at_distance(spec.distance).dba
        except StickslipError:
            result["failed"] = 1.0
    return result


def evaluate_cases(settings: Settings, cases: list[dict]) -> list[dict]:
    """The sweep engine's evaluate: one result dict of floats per case."""
    return [evaluate_case(settings, case) for case in cases]


@dataclass(frozen=True)
class Candidate:
    """One evaluated design: its case, the simulated result and the specification."""

    case: dict
    result: dict
    spec: Spec

    @property
    def simulated(self) -> bool:
        """True when the candidate was simulated without failure."""
        return bool(self.result["simulated"]) and not self.result["failed"]

    @property
    def speed_error(self) -> float:
        """The worse relative error of |v| against the target, over both directions."""
        if not self.simulated:
            return math.inf
        return speed_error(contact_spec(self.spec, self.case), self.result["forward_speed"],
                           self.result["backward_speed"])

    @property
    def speed_ok(self) -> bool:
        """True when the speed error is within the specification's tolerance."""
        return self.speed_error <= speed_tolerance(self.spec)

    @property
    def force_ok(self) -> bool:
        """True when the spec sets no force, or the simulated blocked force (worse direction)
        carries the force target plus the payload's weight uphill."""
        if self.spec.force is None:
            return True
        force = self.result.get("blocked_force", math.nan)
        return math.isfinite(force) and self.result["violation_simulated_force"] == 0.0

    def mass(self, actuators) -> float:
        """Mass of actuator, oscillating and moving mass [kg]."""
        return (actuators[self.case["actuator"]].mass + self.case["oscillating_mass"]
                + self.case["moving_mass"])

    def admissible(self) -> bool:
        """True when simulated, within the speed tolerance, above the force target and, if
        asked, below the noise limit."""
        if not (self.simulated and self.speed_ok and self.force_ok):
            return False
        if self.spec.dba is not None:
            return math.isfinite(self.result["dba"]) and self.result["dba"] <= self.spec.dba
        return True


@dataclass(frozen=True)
class DesignResult:
    """A finished design search: its settings, every candidate and the front."""

    spec: Spec
    settings: Settings
    objectives: tuple[str, ...]
    candidates: tuple[Candidate, ...]
    seed: int
    budget: int

    def values(self, candidate: Candidate) -> list[float]:
        """The objective values of ``candidate``, in the order of ``objectives``."""
        actuators = self.settings.actuators
        values = {"speed_error": candidate.speed_error, "mass": candidate.mass(actuators),
                  "dba": candidate.result["dba"]}
        return [values[name] for name in self.objectives]

    @property
    def front(self) -> list[Candidate]:
        """Admissible candidates that no other admissible one dominates, best first."""
        pool = list({_key(c): c for c in self.candidates if c.admissible()}.values())
        values = [self.values(c) for c in pool]
        front = [c for c, v in zip(pool, values) if not any(
            all(a <= b for a, b in zip(w, v)) and any(a < b for a, b in zip(w, v))
            for w in values)]
        return sorted(front, key=self.rank)

    def rank(self, candidate: Candidate):
        """Best by the spec's priority: the quietest when noise comes first, otherwise the
        closest to the speed target (then the lightest)."""
        if self.spec.noise_priority:
            return (candidate.result["dba"], candidate.speed_error)
        return (candidate.speed_error, candidate.mass(self.settings.actuators))

    def best(self, count: int = 3) -> list[Candidate]:
        """The first ``count`` designs of the front."""
        return self.front[:count]

    def infeasibility(self) -> str:
        """Why no candidate is admissible: the first target of speed, force, noise that no
        simulated candidate meets, with the closest candidate's value ("" when one is)."""
        spec = self.spec
        if self.front:
            return ""
        run = [c for c in self.candidates if c.simulated]
        if not run:
            return ("no candidate passed the screening milestones "
                    f"({len(self.candidates)} evaluated)")
        fast = [c for c in run if c.speed_ok]
        if not fast:
            closest = min(run, key=lambda c: c.speed_error)
            return (f"target 'speed' missed by every simulated candidate (closest "
                    f"{closest.speed_error:.0%} off, tolerance {speed_tolerance(spec):.0%})")
        strong = [c for c in fast if c.force_ok]
        if not strong:
            forces = [c.result["blocked_force"] for c in fast
                      if math.isfinite(c.result.get("blocked_force", math.nan))]
            best = max(forces) if forces else math.nan
            return (f"target 'force' ({spec.force_mode}) missed by every candidate that meets "
                    f"the speed: simulated blocked force at most {best:.3g} N against "
                    f"{ms.required_force(spec):.3g} N asked (the μ·F_N milestone passed)")
        return (f"target 'dba' missed: the quietest candidate meeting speed and force gives "
                f"{min(c.result['dba'] for c in strong):.3g} dBA against {spec.dba:.3g}")


def _key(candidate: Candidate) -> str:
    return repr(sorted(candidate.case.items()))


def variables(spec: Spec, catalogue) -> list[tuple[str, float, float]]:
    """Decision variables (name, low, high) of the search."""
    om = spec.oscillating_mass or DEFAULT_OM
    mm = spec.moving_mass or (max(DEFAULT_MM[0], spec.payload_mass),
                              max(DEFAULT_MM[1], 2 * spec.payload_mass))
    result = [("actuator", 0.0, len(catalogue) - 1e-9), ("oscillating_mass", *om)]
    if spec.mechanism is None:  # a mechanism's mass is the spec's, not a variable
        result.append(("moving_mass", *mm))
    elif spec.gear_ratio is not None and spec.gear_ratio[1] > spec.gear_ratio[0]:
        result.append(("gear_ratio", *spec.gear_ratio))
    spec = spec.at_contact()  # the lowest contact speed and highest contact force
    if spec.normal_force is None:
        base = ms.preload(spec)
        if base <= 0:
            raise ConfigError("targets: give a force or a normal_force (the preload is sized "
                              "from one of them)")
        result.append(("normal_force", base, PRELOAD_SPAN * base))
    result.append(("signal", 0.0, len(spec.signals) - 1e-9))
    if spec.frequency is None:
        if spec.frequency_range is not None:
            result.append(("frequency", *spec.frequency_range))
        else:
            low = max(spec.speed.low, spec.backward_speed.low) / max(
                a.free_stroke for a in catalogue)
            high = max(a.resonance for a in catalogue)
            result.append(("frequency", low, max(high, 2 * low)))
    elif spec.frequency.tolerance > 0:
        result.append(("frequency", spec.frequency.low, spec.frequency.high))
    if spec.dead_time[1] > spec.dead_time[0]:
        result.append(("dead_fraction", *spec.dead_time))
    return result


def decode(x, names, spec: Spec, catalogue) -> dict:
    """The design case of the decision vector ``x``."""
    values = dict(zip(names, (float(v) for v in x)))
    case = {"actuator": catalogue[min(int(values["actuator"]), len(catalogue) - 1)].name,
            "oscillating_mass": round(values["oscillating_mass"], 7),
            "moving_mass": round(values.get("moving_mass", 0.0), 7),
            "normal_force": round(values.get("normal_force", spec.normal_force.value
                                             if spec.normal_force else 0.0), 5),
            "signal": spec.signals[min(int(values["signal"]), len(spec.signals) - 1)],
            "frequency": round(values.get("frequency", spec.frequency.value
                                          if spec.frequency else 0.0), 3),
            "dead_fraction": round(values.get("dead_fraction", spec.dead_time[0]), 4)}
    if spec.gear_ratio is not None:
        case["gear_ratio"] = round(values.get("gear_ratio", spec.gear_ratio[0]), 5)
    return case


def search(spec: Spec, catalogue: dict[str, CatalogueActuator], *, budget: int = DEFAULT_BUDGET,
           population: int | None = None, seed: int = 1, store=None, workers: int | None = None,
           progress: bool = True, housing=None, restart_other: bool = False) -> DesignResult:
    """NSGA-II over the candidates of ``catalogue`` (the module docstring); the spec must have
    passed :func:`.milestones.check_consistency`. ``store``: resumable record of evaluated
    candidates; one of another search is an error, or restarted with ``restart_other``."""
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.problem import Problem

    if isinstance(budget, bool) or not isinstance(budget, int) or budget < 2:
        raise ConfigError(f"budget: must be an integer >= 2 evaluations, got {budget!r}")
    population = min(DEFAULT_POPULATION, budget) if population is None else int(population)
    if not 2 <= population <= budget:
        raise ConfigError(f"population: must be in 2..budget ({budget}), got {population}")
    if not catalogue:
        raise ConfigError("catalogue: no actuator to search over")
    actuators = tuple(catalogue.values())
    offset = None
    if spec.calibration is not None:
        offset = _calibration_offset(spec, actuators, housing)
    settings = Settings(spec, actuators, housing, offset)
    objectives = ("speed_error", "mass") + (("dba",) if spec.noise_priority else ())
    names_bounds = variables(spec, actuators)
    names = [n for n, _, _ in names_bounds]
    lower = np.array([lo for _, lo, _ in names_bounds])
    upper = np.array([hi for _, _, hi in names_bounds])
    constraints = 8 + (spec.dba is not None)
    problem = Problem(n_var=len(names), n_obj=len(objectives), n_ieq_constr=constraints,
                      xl=lower, xu=upper)
    algorithm = NSGA2(pop_size=population, eliminate_duplicates=True)
    algorithm.setup(problem, termination=("n_evals", budget), seed=seed, verbose=False)
    evaluate = functools.partial(evaluate_cases, settings)
    parallel = workers != 1 and population > 8  # chunks of 8: one chunk needs no pool
    with contextlib.ExitStack() as stack:
        backend = stack.enter_context(sweep_pool(workers, parallel))  # or the active one
        sweep = dict(store=store, spec=settings.fingerprint(), backend=backend,
                     progress=progress, restart_other=restart_other)
        candidates = _generations(algorithm, problem, names, spec, actuators, evaluate, sweep,
                                  DesignResult(spec, settings, objectives, (), seed, budget))
    return DesignResult(spec, settings, objectives, tuple(candidates), seed, budget)


def _generations(algorithm, problem, names, spec, actuators, evaluate, sweep, partial):
    from pymoo.problems.static import StaticProblem

    objectives = partial.objectives
    candidates: list[Candidate] = []
    generation = 0
    while algorithm.has_next():
        offspring = algorithm.ask()
        cases = [decode(x, names, spec, actuators) for x in offspring.get("X")]
        generation += 1
        results = run_cases(evaluate, cases, description=f"design generation {generation}",
                            **sweep)
        batch = [Candidate(case, result, spec) for case, result in zip(cases, results)]
        candidates += batch
        F = np.array([[_objective(partial, c, name) for name in objectives] for c in batch])
        G = np.array([_constraints(c) for c in batch])
        algorithm.evaluator.eval(StaticProblem(problem, F=F, G=G), offspring)
        algorithm.tell(infills=offspring)
    return candidates


def _objective(result: DesignResult, candidate: Candidate, name: str) -> float:
    if not candidate.simulated:
        return {"speed_error": 1e3, "mass": 1e3, "dba": 1e3}[name]
    value = result.values(candidate)[result.objectives.index(name)]
    return value if math.isfinite(value) else 1e3


def _constraints(candidate: Candidate) -> list[float]:
    """<= 0 when satisfied: the five screening milestones, the speed tolerance, the simulated
    blocked force (0 until the speed is met: it is simulated only then), a failed run, and the
    dBA cap."""
    r = candidate.result
    spec = candidate.spec
    values = [r["violation_frequency"], r["violation_supply"], r["violation_force"],
              r["violation_budget"], r["violation_lifetime"]]
    tolerance = speed_tolerance(spec)
    values.append(min(candidate.speed_error, 10.0) - tolerance if candidate.simulated else 1.0)
    values.append(r["violation_simulated_force"])
    values.append(r["failed"])
    if spec.dba is not None:
        dba = r["dba"]
        values.append((dba - spec.dba) / 10.0 if math.isfinite(dba) else 1.0)
    return values


def _calibration_offset(spec: Spec, actuators, housing) -> float:
    """The dB shift that puts the calibration signal's estimate on its measured level, on the
    first catalogue actuator at the middle of the search ranges."""
    calibration = noise.Calibration.parse(spec.calibration)
    actuator = actuators[0]
    om = spec.oscillating_mass or DEFAULT_OM
    mm = spec.moving_mass or DEFAULT_MM
    case = {"actuator": actuator.name, "oscillating_mass": sum(om) / 2,
            "moving_mass": sum(mm) / 2, "normal_force": max(ms.preload(spec.at_contact()), 1e-3),
            "signal": calibration.signal, "frequency": calibration.frequency,
            "dead_fraction": 0.0}
    if spec.gear_ratio is not None:
        case["gear_ratio"] = spec.gear_ratio[0]
    motor = design_motor(spec, actuator, case)
    reference = noise.relative_estimate(motor.with_drive(calibration.drive(motor)),
                                        housing=housing)
    return calibration.offset(reference)


def signal_of(candidate: Candidate, amplitude: float):
    """The drive signal of ``candidate`` at ``amplitude`` [V]."""
    case = candidate.case
    return make_signal(case["signal"], frequency=case["frequency"], amplitude=amplitude,
                       dead_time=case["dead_fraction"] / case["frequency"])
