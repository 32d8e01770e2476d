"""Friction laws against closed forms and the LuGre paper's own example (Canudas de Wit et al.
1995): steady state, presliding stiffness, Dahl's rate independence, exact Coulomb stick-slip."""

from __future__ import annotations

import functools
import math

import numpy as np

from ..friction import FrictionLaw
from ..friction.standalone import block_on_spring, prescribed_motion
from . import Measured, check

NORMAL = 5.0  # [N] Table 5.1
LUGRE = dict(sigma0=8e7, sigma1=29.0, sigma2=2.9, static_coefficient=0.4,
             dynamic_coefficient=0.3, stribeck_velocity=1e-4)  # Table 5.1
# Canudas de Wit et al. (1995), IEEE TAC 40(3), simulation section: m = 1 kg, σ0 = 1e5 N/m,
# σ1 = √1e5 N·s/m, σ2 = 0.4 N·s/m, Fc = 1 N, Fs = 1.5 N, vs = 1 mm/s; stick-slip with a
# spring k = 2 N/m pulled at 0.1 m/s. With F_N = 1 N the coefficients are the forces.
PAPER = dict(sigma0=1e5, sigma1=math.sqrt(1e5), sigma2=0.4, static_coefficient=1.5,
             dynamic_coefficient=1.0, stribeck_velocity=1e-3)
# Coulomb stick-slip oscillator: μs 0.4, μd 0.3, m 10 g, k 1e4 N/m, pulled at 1 mm/s.
MU_S, MU_D, MASS, STIFFNESS, PULL = 0.4, 0.3, 0.01, 1e4, 1e-3


def _lugre(**changes):
    return FrictionLaw.create("lugre", **{**LUGRE, **changes})


def _stribeck(velocity, normal, mu_s, mu_d, vs, sigma2):
    """LuGre steady state g(v)·sgn(v) + σ2·v, g = Fc + (Fs − Fc)·exp(−(v/vs)²)."""
    g = mu_d * normal + (mu_s - mu_d) * normal * math.exp(-((velocity / vs) ** 2))
    return g * math.copysign(1.0, velocity) + sigma2 * velocity


@check("lugre-steady-state", quantity="LuGre force after 20 ms at 0.3 mm/s (Table 5.1 law)",
       source="Canudas de Wit et al. (1995) Eq.(6): g(v) + σ2 v", unit="N", rel_tol=1e-9,
       reference=_stribeck(3e-4, NORMAL, 0.4, 0.3, 1e-4, 2.9))
def _():
    force, _ = prescribed_motion(_lugre(), np.linspace(0, 20e-3, 4001), 3e-4, NORMAL)
    return force[-1]


@check("lugre1995-steady-state-at-vs", quantity="LuGre paper law, steady force at v = vs",
       source="Canudas de Wit et al. (1995): Fc + (Fs − Fc)/e + σ2 vs", unit="N", rel_tol=1e-6,
       reference=_stribeck(1e-3, 1.0, 1.5, 1.0, 1e-3, 0.4))
def _():
    law = FrictionLaw.create("lugre", **PAPER)
    force, _ = prescribed_motion(law, np.linspace(0, 1.0, 4001), 1e-3, 1.0)
    return force[-1]


@check("lugre-presliding-stiffness", quantity="LuGre force/displacement for 1 nm of presliding",
       source="LuGre: F ≈ σ0 x below break-away (Table 5.1 σ0)", reference=8e7, unit="N/m",
       rel_tol=0.03)
def _():
    law = _lugre(sigma1=0.0, sigma2=0.0)
    time = np.linspace(0, 1e-3, 1001)
    force, _ = prescribed_motion(law, time, 1e-6, NORMAL)
    return force[-1] / (1e-6 * time[-1])


@check("dahl-rate-independence", quantity="Dahl loop at 10 Hz vs 1 kHz, worst force difference",
       source="Dahl (1968): force a function of the displacement path only", reference=0.0,
       unit="N", abs_tol=1e-6 * NORMAL)
def _():
    law = FrictionLaw.create("dahl", sigma0=1e7, dynamic_coefficient=0.3)
    loops = []
    for frequency in (10.0, 1000.0):
        time = np.linspace(0, 1 / frequency, 20001)
        velocity = 0.5e-6 * 2 * np.pi * frequency * np.cos(2 * np.pi * frequency * time)
        loops.append(prescribed_motion(law, time, velocity, NORMAL)[0])
    return float(np.max(np.abs(loops[0] - loops[1])))


@check("dahl-saturation", quantity="Dahl force in steady sliding backwards at 10 mm/s",
       source="Dahl (1968): saturates at −Fc = −μ F_N", reference=-0.3 * NORMAL, unit="N",
       rel_tol=1e-9)
def _():
    law = FrictionLaw.create("dahl", sigma0=1e7, dynamic_coefficient=0.3)
    return prescribed_motion(law, np.linspace(0, 1e-3, 1001), -0.01, NORMAL)[0][-1]


@check("elastoplastic-presliding-elastic", quantity="elastoplastic law, 5 nm back-and-forth: "
       "worst |F − σ0 x|", source="Dupont et al. (2000): purely elastic below z_ba",
       reference=0.0, unit="N", abs_tol=1e-4)
def _():
    law = FrictionLaw.create("elastoplastic", breakaway_ratio=0.7,
                             **dict(LUGRE, sigma1=0.0, sigma2=0.0))
    time = np.linspace(0, 2e-3, 4001)
    velocity = 5e-9 * 2 * np.pi * 500 * np.cos(2 * np.pi * 500 * time)
    displacement = 5e-9 * np.sin(2 * np.pi * 500 * time)
    force, _ = prescribed_motion(law, time, velocity, NORMAL)
    return float(np.max(np.abs(force - 8e7 * displacement)))


@functools.lru_cache(maxsize=None)
def _coulomb_oscillator():
    law = FrictionLaw.create("coulomb", static_coefficient=MU_S, dynamic_coefficient=MU_D)
    time, x, v, _ = block_on_spring(law, MASS, STIFFNESS, PULL, NORMAL, 0.6, 1e-6)
    return time, x, v, STIFFNESS * (PULL * time - x)


def _spring_plot(time, spring, lines):
    def plot(ax):
        ax.plot(time, spring, label="spring force (model)")
        for value, label in lines:
            ax.axhline(value, ls="--", color="0.4")
            ax.text(time[0], value, label, fontsize=8, va="bottom")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("force [N]")
        ax.legend(loc="lower right")
        ax.grid(alpha=0.3)

    return plot


@check("coulomb-stick-slip-peak", quantity="Coulomb block on a pulled spring: peak spring force",
       source="closed form: break-away at μs F_N", reference=MU_S * NORMAL, unit="N",
       rel_tol=2e-3)
def _():
    time, _, _, spring = _coulomb_oscillator()
    return Measured(float(spring.max()), plot=_spring_plot(
        time, spring, [(MU_S * NORMAL, "μs F_N"), ((2 * MU_D - MU_S) * NORMAL, "(2μd − μs) F_N")]))


@check("coulomb-stick-slip-trough", quantity="Coulomb block on a pulled spring: spring force at "
       "re-stick", source="closed form: harmonic slip about μd F_N, (2μd − μs) F_N",
       reference=(2 * MU_D - MU_S) * NORMAL, unit="N", rel_tol=1e-2)
def _():
    time, _, _, spring = _coulomb_oscillator()
    return float(spring[time > 0.25].min())


@check("coulomb-slip-duration", quantity="Coulomb block on a pulled spring: slip duration",
       source="closed form (π + 2α)/ω, tan α = k v_p/(ω (Fs − Fd))", unit="ms", rel_tol=2e-3,
       reference=(math.pi + 2 * math.atan(STIFFNESS * PULL / (math.sqrt(STIFFNESS / MASS)
                                                              * (MU_S - MU_D) * NORMAL)))
       / math.sqrt(STIFFNESS / MASS))
def _():
    time, _, v, _ = _coulomb_oscillator()
    slipping = (np.abs(v) > 1e-12).astype(int)
    starts = np.nonzero(np.diff(slipping) == 1)[0]
    ends = np.nonzero(np.diff(slipping) == -1)[0]
    ends = ends[ends > starts[0]]
    return float(time[ends[0]] - time[starts[0]])


@check("lugre-block-breakaway", quantity="LuGre (Table 5.1) block on a pulled spring: peak force",
       source="stiff-bristle limit of the Coulomb break-away μs F_N", reference=MU_S * NORMAL,
       unit="N", rel_tol=0.02)
def _():
    time, x, _, _ = block_on_spring(_lugre(), MASS, STIFFNESS, PULL, NORMAL, 0.3, 1e-6)
    return float((STIFFNESS * (PULL * time - x)).max())


@check("lugre1995-stick-slip-breakaway", quantity="LuGre paper stick-slip (1 kg, k 2 N/m, "
       "0.1 m/s): peak spring force", source="Canudas de Wit et al. (1995) stick-slip example: "
       "break-away at Fs = 1.5 N", reference=1.5, unit="N", rel_tol=0.05)
def _():
    law = FrictionLaw.create("lugre", **PAPER)
    time, x, _, _ = block_on_spring(law, 1.0, 2.0, 0.1, 1.0, 20.0, 1e-4)
    spring = 2.0 * (0.1 * time - x)
    return Measured(float(spring.max()), plot=_spring_plot(
        time, spring, [(1.5, "Fs"), (1.0, "Fc")]))
