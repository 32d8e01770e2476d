"""Embedded modal FEM against Euler–Bernoulli and the mass accounting of effective masses."""

from __future__ import annotations

import functools

import numpy as np

from ..fem.geometries import load_geometry
from ..fem.solver import frequency_analysis
from . import Measured, check

RHO, E = 7800.0, 210e9  # cantilever.toml: steel
BEAM_LENGTH, BEAM_HEIGHT = 50e-3, 2e-3  # cantilever.toml defaults, square section, L/h = 25
# Euler–Bernoulli clamped-free first bending mode: (β1 L)² / 2π · √(EI/(ρAL⁴)), β1 L = 1.87510.
EULER_BERNOULLI = 1.87510**2 / (2 * np.pi) * np.sqrt(
    E * BEAM_HEIGHT**2 / (12 * RHO * BEAM_LENGTH**4))
BLOCK = (12e-3, 3e-3, 2e-3)  # [m] length, height, width of a small steel block


@functools.lru_cache(maxsize=None)
def _cantilever_first_mode(cells: int) -> float:
    deck = load_geometry("cantilever", {"divisions": [cells, 1, 1]}).deck
    return float(frequency_analysis(deck, 2).frequencies[0])


def _convergence_plot(ax):
    cells = [2, 4, 8, 16]
    errors = [abs(_cantilever_first_mode(n) / EULER_BERNOULLI - 1) for n in cells]
    ax.loglog(cells, errors, "o-", label="|f1 / f1(Euler–Bernoulli) − 1|")
    ax.set_xlabel("C3D20 elements along the beam")
    ax.set_ylabel("relative error")
    ax.legend()
    ax.grid(alpha=0.3, which="both")


@check("fem-cantilever-coarse", quantity="cantilever (L/h 25) first bending mode, 4 C3D20 "
       "elements", source="Euler–Bernoulli clamped-free beam, β1L = 1.8751", unit="Hz",
       reference=EULER_BERNOULLI, rel_tol=0.05)
def _():
    return _cantilever_first_mode(4)


@check("fem-cantilever-fine", quantity="cantilever (L/h 25) first bending mode, 16 C3D20 "
       "elements", source="Euler–Bernoulli clamped-free beam (3-D clamp and shear: < 1 %)",
       unit="Hz", reference=EULER_BERNOULLI, rel_tol=0.01, quick=False)
def _():
    return Measured(_cantilever_first_mode(16), plot=_convergence_plot)


def _block_deck(element: str, divisions):
    length, height, width = (f"{value * 1e3:g} mm" for value in BLOCK)
    return load_geometry("cantilever", {"length": length, "height": height, "width": width,
                                        "divisions": list(divisions), "element": element}).deck


@check("fem-effective-mass-sum", quantity="clamped C3D8 block: effective masses of all modes "
       "along x over the unconstrained mass", source="modal mass accounting: Σ m_eff = M",
       reference=1.0, unit="", rel_tol=1e-9)
def _():
    deck = _block_deck("C3D8", (2, 1, 1))
    free_dofs = 3 * (len(deck.node_ids) - len(deck.nsets["BASE"]))
    modes = frequency_analysis(deck, free_dofs, dense=True)
    return float(modes.effective_mass[:, 0].sum() / modes.total_mass[0])


@functools.lru_cache(maxsize=None)
def _free_block():
    deck = _block_deck("C3D20", (1, 1, 1))
    deck.fixed.clear()
    length, _, width = BLOCK
    return frequency_analysis(deck, 60, reference_point=(length / 2, 0.0, width / 2))


@check("fem-free-block-mass", quantity="free C3D20 block: mass carried by its 6 rigid modes",
       source="ρ L h w (12 × 3 × 2 mm steel)", reference=RHO * np.prod(BLOCK), unit="g",
       rel_tol=1e-8)
def _():
    return float(_free_block().effective_mass[:6, 0].sum())


@check("fem-free-block-inertia", quantity="free C3D20 block: rotational inertia about z through "
       "its centroid", source="m (L² + h²)/12", unit="kg*m^2", rel_tol=1e-8,
       reference=RHO * np.prod(BLOCK) * (BLOCK[0] ** 2 + BLOCK[1] ** 2) / 12)
def _():
    return float(_free_block().total_mass[5])
