"""Friction laws on their own against closed forms and an independent integration.

* the classic stick-slip oscillator (a block pulled through a spring at constant velocity,
  Coulomb μs/μd): peak spring force Fs, lowest 2Fd - Fs, slip duration (π + 2α)/ω with
  tan α = k·v_p/(ω·(Fs - Fd)), stick duration 2(Fs - Fd)/(k·v_p) — the cycle of Simscape's and
  Modelica's stick-slip examples, in closed form;
* Modelica's ``Translational.Examples.Friction`` mass (MassWithStopAndFriction: m = 1 kg,
  F_Coulomb = 5 N, F_Stribeck = 10 N, fexp = 2 s/m, F_prop = 1 N s/m, driven by 25·sin(t) N),
  whose friction f = F_Coulomb + F_prop·|v| + F_Stribeck·exp(-fexp·|v|) is the Stribeck Coulomb
  law with Fs = 15 N, Fc = 5 N, v_s = 1/fexp, exponent 1: its break-away instant in closed form
  (25·sin t = 15) and its motion against an event-driven scipy integration
  (:func:`reference_sine_block`). The example's stops (smax = 25 m, smin = -25 m) are left out
  here, in the model and in the reference alike: the stops have their own check below;
* end stops: the coefficient of restitution of the stiff stop (Schwager & Pöschel 2007);
* the step control: a coarse step on a stiff LuGre block gives the fine-step peak force.
"""

from __future__ import annotations

import functools
import math
import warnings

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from ..friction import FrictionLaw
from ..friction.standalone import StepRefinedWarning, end_stops, sliding_block
from . import check

# Stick-slip oscillator (assumption: a block of the scale of the thesis' moving masses).
OSCILLATOR = dict(mass=0.01, stiffness=1e4, pull=1e-3, normal=5.0, static=0.4, dynamic=0.3)

# Modelica.Mechanics.Translational.Examples.Friction (MSL 4.0, component stop1).
MODELICA = dict(mass=1.0, coulomb=5.0, stribeck=10.0, fexp=2.0, prop=1.0, amplitude=25.0,
                omega=1.0)


def modelica_law() -> tuple[FrictionLaw, float]:
    """The Stribeck Coulomb law of Modelica's friction example and its normal force [N]."""
    normal = 1.0  # forces as coefficients of a 1 N normal force
    law = FrictionLaw.create(
        "coulomb", static_coefficient=(MODELICA["coulomb"] + MODELICA["stribeck"]) / normal,
        dynamic_coefficient=MODELICA["coulomb"] / normal, viscous_coefficient=MODELICA["prop"],
        stribeck_velocity=1.0 / MODELICA["fexp"], stribeck_exponent=1.0)
    return law, normal


@functools.lru_cache(maxsize=1)
def _oscillator():
    o = OSCILLATOR
    law = FrictionLaw.create("coulomb", static_coefficient=o["static"],
                             dynamic_coefficient=o["dynamic"])
    run = sliding_block(law, o["mass"], o["normal"], 0.6, 1e-6, spring_stiffness=o["stiffness"],
                        pull_velocity=o["pull"])
    spring = o["stiffness"] * (o["pull"] * run.time - run.position)
    slipping = np.abs(run.velocity) > 1e-12
    starts = np.nonzero(np.diff(slipping.astype(int)) == 1)[0]
    ends = np.nonzero(np.diff(slipping.astype(int)) == -1)[0]
    ends = ends[ends > starts[0]]
    return run, spring, run.time[starts], run.time[ends]


def oscillator_closed_form() -> dict:
    """Peak and lowest spring force [N], slip and stick durations [s] of the Coulomb cycle."""
    o = OSCILLATOR
    fs, fd = o["static"] * o["normal"], o["dynamic"] * o["normal"]
    omega = math.sqrt(o["stiffness"] / o["mass"])
    alpha = math.atan(o["stiffness"] * o["pull"] / (omega * (fs - fd)))
    return {"peak": fs, "lowest": 2 * fd - fs, "slip": (math.pi + 2 * alpha) / omega,
            "stick": 2 * (fs - fd) / (o["stiffness"] * o["pull"])}


_CLOSED = oscillator_closed_form()


@check("friction-oscillator-slip-duration", quantity="stick-slip oscillator: slip duration",
       source="closed form (π + 2α)/ω", reference=_CLOSED["slip"], unit="ms", rel_tol=2e-3)
def _():
    _, _, starts, ends = _oscillator()
    return float(ends[0] - starts[0])


@check("friction-oscillator-stick-duration", quantity="stick-slip oscillator: stick duration",
       source="closed form 2(Fs - Fd)/(k v_p)", reference=_CLOSED["stick"], unit="ms",
       rel_tol=2e-3)
def _():
    _, _, starts, ends = _oscillator()
    return float(starts[1] - ends[0])


@check("friction-oscillator-lowest-force", quantity="stick-slip oscillator: lowest spring force",
       source="closed form 2Fd - Fs", reference=_CLOSED["lowest"], unit="N", rel_tol=1e-2)
def _():
    run, spring, _, _ = _oscillator()
    return float(spring[run.time > 0.25].min())


# -- Modelica's friction example ----------------------------------------------------------------

def reference_sine_block(times) -> np.ndarray:
    """Position [m] of Modelica's friction-example mass at ``times``, integrated independently:
    scipy's adaptive solver in slip, an event at v = 0, stuck while |F(t)| <= Fs (the stick end
    found by root finding on the force)."""
    m = MODELICA
    fs, fc = m["coulomb"] + m["stribeck"], m["coulomb"]

    def applied(t):
        return m["amplitude"] * math.sin(m["omega"] * t)

    def slip(t, y, sense):
        v = y[1]
        g = fc + (fs - fc) * math.exp(-m["fexp"] * abs(v))
        return [v, (applied(t) - sense * g - m["prop"] * v) / m["mass"]]

    def stopped(t, y, sense):  # the slip velocity falls through zero
        return sense * y[1]
    stopped.terminal = True
    stopped.direction = -1

    times = np.asarray(times, dtype=float)
    end = float(times[-1])
    t, x = 0.0, 0.0
    pieces = []  # (t0, t1, dense solution or None for stuck at x)
    while t < end:
        # Stuck: until |F| exceeds Fs (the force is a sine: bracket by quarter periods).
        if abs(applied(t)) <= fs:
            grid = np.arange(t, end + 0.25, 0.25 / m["omega"])
            outside = np.nonzero(np.abs([applied(s) for s in grid[1:]]) > fs)[0]
            if not outside.size:
                pieces.append((t, end, x))
                break
            hi = grid[1 + outside[0]]
            lo = grid[outside[0]]
            t_release = brentq(lambda s: abs(applied(s)) - fs, lo, hi, xtol=1e-14)
            pieces.append((t, t_release, x))
            t = t_release
        sense = 1.0 if applied(t) > 0 else -1.0
        solution = solve_ivp(slip, (t, end), [x, 0.0], args=(sense,), events=stopped,
                             dense_output=True, rtol=1e-11, atol=1e-13, method="DOP853",
                             first_step=1e-9)
        t1 = float(solution.t[-1])
        pieces.append((t, t1, solution.sol))
        x = float(solution.y[0, -1])
        t = t1
    position = np.empty_like(times)
    for i, s in enumerate(times):
        for t0, t1, piece in pieces:
            if t0 <= s <= t1:
                position[i] = piece if isinstance(piece, float) else piece(s)[0]
                break
    return position


def modelica_block(step: float = 1e-3, duration: float = 5.0):
    law, normal = modelica_law()
    m = MODELICA
    return sliding_block(law, m["mass"], normal, duration, step,
                         force=lambda t: m["amplitude"] * np.sin(m["omega"] * t))


@check("friction-modelica-breakaway", quantity="Modelica friction example: break-away time",
       source="closed form asin(Fs/F0)/ω (Fs = 15 N, F0 = 25 N)",
       reference=math.asin(15.0 / 25.0), unit="s", abs_tol=2e-3)
def _():
    run = modelica_block(1e-3, 1.5)
    return float(run.time[np.argmax(np.abs(run.velocity) > 1e-9)] - 1e-3)


@check("friction-modelica-motion", quantity="Modelica friction example: position at t = 5 s",
       source="event-driven scipy integration of the same ODE (independent reference)",
       reference=float(reference_sine_block([5.0])[0]), unit="m", rel_tol=3e-4)
def _():
    return float(modelica_block(1e-3, 5.0).position[-1])


# -- end stops and step control -----------------------------------------------------------------

def rebound_ratio(restitution: float, step: float = 2e-8) -> float:
    """|v_out/v_in| of a 10 g block hitting a stiff stop (friction negligible)."""
    law = FrictionLaw.create("coulomb", static_coefficient=1e-12, dynamic_coefficient=1e-12)
    stops = end_stops(0.01, upper=1e-4, stiffness=1e7, restitution=restitution)
    run = sliding_block(law, 0.01, 1.0, 4e-4, step, stops=stops, initial_velocity=1.0)
    return float(-run.velocity[-1] / 1.0)


@check("friction-stop-restitution", quantity="end stop: rebound velocity ratio (e = 0.6)",
       source="Schwager & Pöschel 2007, unilateral spring-dashpot", reference=0.6, unit="",
       rel_tol=2e-3)
def _():
    return rebound_ratio(0.6)


def _stiff_lugre_block(step: float):
    """The tests' stiff LuGre block (Table 5.1's law, 10 g on 1e4 N/m): presliding oscillation
    sqrt(m/σ0) = 11 µs."""
    law = FrictionLaw.create("lugre", sigma0=8e7, sigma1=29.0, sigma2=2.9,
                             static_coefficient=0.4, dynamic_coefficient=0.3,
                             stribeck_velocity=1e-4)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", StepRefinedWarning)
        return sliding_block(law, 0.01, 5.0, 0.3, step, spring_stiffness=1e4, pull_velocity=1e-3)


@check("friction-coarse-step-peak", quantity="LuGre block, 1 ms step: peak friction force",
       source="the same block at a 1 µs step (step control)",
       reference=float(np.max(np.abs(_stiff_lugre_block(1e-6).friction))), unit="N",
       rel_tol=5e-3)
def _():
    return float(np.max(np.abs(_stiff_lugre_block(1e-3).friction)))
