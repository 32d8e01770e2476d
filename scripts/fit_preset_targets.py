"""Fit a preset's free parameters to its targets file (data/targets/<preset>.toml).

    python scripts/fit_preset_targets.py SPA-noise [--generations 30] [--seed 1] [--check]

Global stage: scipy's differential evolution over the [[free]] parameters (log-scaled where the
bounds span a decade), on the steady-speed targets and, for each blocked-force target whose
drive has a speed target, on the steady speed under a constant load of half that force, which
a linear load curve v0·(1 - F/F_b) runs at half the no-load speed (each generation is one batch
of the sweep kernel, a few seconds; a load curve per candidate would cost a second each). The
targets (blocked forces from load curves, free oscillation) are then evaluated at the optimum
and printed with the speeds: target, model, error in uncertainties. SPA-noise's values were
then polished by ``stickslip identify``'s least squares on the six targets.
``--check`` skips the fit and prints that table for the preset as shipped; the shipped values
join the first generation unless ``--from-scratch``.
It writes nothing. SPA-tribometer and SPA35XS are identified with ``stickslip identify`` on
their targets files (tests/test_reidentify.py); this script is the global stage of
SPA-noise's values, where a differential evolution through the tool (three load curves per
candidate) costs hours.
"""

from __future__ import annotations

import argparse
import copy
import math
import tomllib
from pathlib import Path

import numpy as np
from scipy.optimize import differential_evolution

from stickslip.compile import free_oscillation, linear_part
from stickslip.config import load_preset, motor_from_dict, preset_text
from stickslip.errors import StickslipError
from stickslip.experiments.batch import steady_speeds
from stickslip.experiments.loadcurve import load_curve, with_load
from stickslip.motor import Load
from stickslip.signals import make_signal
from stickslip.units import quantity

TARGETS = Path(__file__).resolve().parent.parent / "src" / "stickslip" / "data" / "targets"
SI_UNITS = {"ground_stiffness": "N/m", "casing_mass": "kg", "normal_force": "N",
            "free_stroke": "m", "damping": "N*s/m", "ground_damping": "N*s/m",
            "current_limit": "A", "amplitude": "V", "stiffness": "N/m", "mass": "kg",
            "guidance_damping": "N*s/m"}
SOFT_SPRING = 20.0  # [N/m]
TARGET_UNITS = {"speed": "m/s", "blocked_force": "N", "free_oscillation": "Hz"}


def with_values(data: dict, free: list[dict], values) -> dict:
    data = copy.deepcopy(data)
    for item, value in zip(free, values):
        *sections, key = item["path"].split(".")
        table = data
        for section in sections:
            table = table.setdefault(section, {})
        text = f"{value:.6g} {SI_UNITS[key]}"
        if isinstance(table.get(key), dict):
            table[key]["value"] = text
        else:
            table[key] = text
    return data


def _lookup(data: dict, path: str) -> dict:
    table = data
    for key in path.split("."):
        table = table[key]
    return table


def target_motor(motor, target: dict):
    """The motor with the target's drive (signal, frequency, voltage, dead time, direction)."""
    drive = motor.drive
    if not any(k in target for k in ("signal", "frequency", "voltage", "dead_time")):
        signal = drive
    else:
        signal = make_signal(
            target.get("signal", drive.name),
            frequency=target.get("frequency", drive.frequency),
            amplitude=target.get("voltage", drive.amplitude),
            dead_time=target.get("dead_time"))
    if target.get("direction", 1) == -1:
        signal = signal.reversed()
    return motor.with_drive(signal)


def model_value(motor, target: dict) -> float:
    driven = target_motor(motor, target)
    if target["kind"] == "speed":
        return steady_speeds([driven])[0].mean_speed
    if target["kind"] == "blocked_force":
        try:
            return load_curve(driven, 1).blocked_force
        except StickslipError:  # the default spring cannot resolve a weak drive: a softer one
            try:
                return load_curve(driven, 1, spring_stiffness=SOFT_SPRING).blocked_force
            except (StickslipError, ValueError):  # no resolvable load curve at all
                return math.nan
    if target["kind"] == "free_oscillation":
        return free_oscillation(driven, linear_part(driven))
    raise ValueError(f"kind {target['kind']!r} is not evaluated by this script")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("preset")
    parser.add_argument("--generations", type=int, default=30)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--check", action="store_true", help="no fit: the preset as shipped")
    parser.add_argument("--from-scratch", action="store_true",
                        help="do not seed the first generation with the shipped values")
    args = parser.parse_args()
    spec = tomllib.loads((TARGETS / f"{args.preset}.toml").read_text())
    data = tomllib.loads(preset_text(args.preset))
    free, targets = spec["free"], spec["target"]
    lower = np.array([quantity(f["lower"], SI_UNITS[f["path"].rsplit(".", 1)[-1]], f["path"])
                      for f in free])
    upper = np.array([quantity(f["upper"], SI_UNITS[f["path"].rsplit(".", 1)[-1]], f["path"])
                      for f in free])
    logs = np.array([f.get("log", upper_ / lower_ > 10) for f, lower_, upper_ in
                     zip(free, lower, upper)])
    to_si = lambda u: np.where(logs, np.exp(u), u)  # noqa: E731
    bounds = list(zip(np.where(logs, np.log(lower), lower), np.where(logs, np.log(upper), upper)))
    speeds = [t for t in targets if t["kind"] == "speed"]
    same_drive = lambda a, b: all(a.get(k) == b.get(k) for k in  # noqa: E731
                                  ("signal", "frequency", "voltage", "dead_time", "direction"))
    # (speed target, blocked-force target) pairs of one drive: the half-load proxy
    halves = [(t, f) for f in targets if f["kind"] == "blocked_force"
              for t in speeds if same_drive(t, f)]
    value = lambda t: quantity(t["value"], TARGET_UNITS[t["kind"]], "value")  # noqa: E731
    sigma = lambda t: quantity(t["uncertainty"], TARGET_UNITS[t["kind"]], "uncertainty")  # noqa: E731

    def cost(population):
        population = np.atleast_2d(population.T)
        motors = []
        for p in population:
            motor = motor_from_dict(with_values(data, free, to_si(p)), args.preset)
            motors += [target_motor(motor, t) for t in speeds]
            for t, f in halves:  # a constant load of half the blocked force against the travel
                driven = target_motor(motor, t)
                force = 0.5 * value(f) * (1 if value(t) > 0 else -1) * t.get("direction", 1)
                motors.append(with_load(driven, load=Load("constant", force=-force)))
        model = np.array([s.mean_speed for s in steady_speeds(motors)]).reshape(len(population), -1)
        model = np.nan_to_num(model, nan=-1.0)
        measured = np.array([value(t) for t in speeds] + [0.5 * value(t) for t, _ in halves])
        sigmas = np.array([sigma(t) for t in speeds] + [0.25 * abs(value(t)) for t, _ in halves])
        residual = (model - measured) / sigmas
        # a no-load speed in the wrong direction is penalised beyond any same-direction error
        unloaded = len(speeds)
        wrong = np.zeros_like(model, dtype=bool)
        wrong[:, :unloaded] = model[:, :unloaded] * measured[:unloaded] <= 0
        residual = np.where(wrong, 100.0 + np.abs(residual), residual)
        return (residual ** 2).sum(axis=1)

    if args.check:
        report(load_preset(args.preset), targets, value, sigma)
        return
    # The preset as shipped joins the first generation (unless --from-scratch): a rerun then
    # refines the shipped values instead of starting over.
    shipped = np.array([quantity(_lookup(data, f["path"])["value"],
                                 SI_UNITS[f["path"].rsplit(".", 1)[-1]], f["path"]) for f in free])
    start = None if args.from_scratch else np.where(logs, np.log(shipped), shipped)
    result = differential_evolution(cost, bounds, vectorized=True, popsize=25, tol=1e-8,
                                    maxiter=args.generations, seed=args.seed, polish=False,
                                    x0=start)
    fitted = to_si(result.x)
    for f, x in zip(free, fitted):
        print(f"{f['path']:<28} {x:.4g} {SI_UNITS[f['path'].rsplit('.', 1)[-1]]}")
    report(motor_from_dict(with_values(data, free, fitted), args.preset), targets, value, sigma)


def report(motor, targets, value, sigma) -> None:
    print(f"{'target':<34} {'thesis':>10} {'model':>10} {'error/σ':>8}")
    for t in targets:
        model = model_value(motor, t)
        label = f"{t['kind']} {t.get('signal', '')} {t.get('frequency', '')}"
        print(f"{label:<34} {value(t):10.4g} {model:10.4g} {(model - value(t)) / sigma(t):8.2f}")


if __name__ == "__main__":
    main()
