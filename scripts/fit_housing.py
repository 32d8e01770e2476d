"""Identify SPA-noise's radiating housing on Fig.6.5 and Fig.6.10, then check Fig.6.13.

    python scripts/fit_housing.py [--write FILE]

The fit uses only numbers that Fig.6.13's check does not (§6.1.2, §6.2.3.1):

- Fig.6.5: x² with the fixed actuator (the solid path) 92 dBA, with the moving actuator (the
  vibration through the friction interface) 82 dBA, actuation "centred on [1 kHz; 1.5 kHz]":
  the model's solid-path level minus its friction-path level, x² at 800 Hz (the preset's
  amplifier follows x² up to 840 Hz).
- Fig.6.10: x² + delay "quite constant - around 77 dB - no matter the actuation frequency"
  over 100-2500 Hz, the QST signal (Eq.6.4, QST-2f) "until around 65 dB": the mean difference
  x²+delay − QST-2f, and the spread (max − min) of x²+delay's level, at 100-2500 Hz (the
  frequencies the preset's amplifier follows).

The free parameters are the housing's first mode (frequency, modal mass against the rigid mass);
its Q, the housing's rigid mass and radius are marked assumptions. The force spectra into the
mounting are simulated once (the SPA-noise preset, 150 V) and filtered by every candidate, so
the grid costs algebra only. It prints every candidate's numbers, the best one, and the
Fig.6.13 check with it (x² calibrated to 80 dBA at 800 Hz): QST-2f and QST-3f against 61 and
64 dBA. ``--write`` writes the best housing as a housing file.
"""

from __future__ import annotations

import argparse

import numpy as np

from stickslip.config import load_preset
from stickslip.housing import RadiatingHousing, RadiatingMode, largest_level_difference
from stickslip.validation.presets_chapter6 import (FIG_6_5_DIFFERENCE, FIG_6_10_DIFFERENCE,
                                                   FIG_6_10_SPREAD, force_lines,
                                                   housing_numbers as numbers)

# assumptions (the thesis gives the housing's modal landscape as a picture only):
MASS = 0.05  # [kg] a few-centimetre aluminium housing with the motor's mounting plate
RADIUS = 0.02  # [m] equivalent radius of a housing of about 4 cm
# Free parameters: two housing modes, (frequency [Hz], quality, modal mass / rigid mass) each,
# searched on a log scale: a few-centimetre housing's first modes lie between 1 and 20 kHz;
# Q 5-50 (bolted aluminium); modal mass 1 % to 10 times the rigid mass.
BOUNDS = [(1000.0, 20000.0), (5.0, 50.0), (0.01, 10.0)] * 2
# A mode the search leaves at its highest frequency and heaviest modal mass radiates nothing the
# other numbers need: it is dropped from the written housing.
# Each mode radiates as a monopole, dipole or quadrupole (its parity, housing.multipole_efficiency)
ORDERS = [(first, second) for first in (0, 1, 2) for second in (0, 1, 2) if first <= second]


def misfit(values) -> float:
    """Sum of squared errors of the fit numbers in dB (the spread counts beyond its bound)."""
    return ((values["fig6.5"] - FIG_6_5_DIFFERENCE) ** 2
            + (values["fig6.10"] - FIG_6_10_DIFFERENCE) ** 2
            + max(0.0, values["spread"] - FIG_6_10_SPREAD) ** 2)


def housing_of(parameters=(), orders=()):
    """The housing of a parameter vector (frequency, quality, mass ratio per mode) whose modes
    radiate in ``orders`` (0 monopole, 1 dipole, 2 quadrupole)."""
    modes = tuple(RadiatingMode(f, q, ratio * MASS, order) for f, q, ratio, order in
                  zip(parameters[0::3], parameters[1::3], parameters[2::3], orders))
    return RadiatingHousing(MASS, RADIUS, modes)


def check_misfit(values) -> float:
    """Fig.6.13's squared errors [dB²]: what the fit must NOT use (the oracle's objective)."""
    return (values["qst2"] - 61.0) ** 2 + (values["qst3"] - 64.0) ** 2


def search(lines, objective, seed):
    """Differential evolution over BOUNDS (log-scaled) of ``objective(numbers)`` for each pair
    of radiation orders: (misfit, parameters, orders) of the best."""
    from scipy.optimize import differential_evolution

    logs = [(np.log(low), np.log(high)) for low, high in BOUNDS]
    best = None
    for orders in ORDERS:
        result = differential_evolution(
            lambda x: objective(numbers(lines, housing_of(np.exp(x), orders))), logs, seed=seed,
            maxiter=40, popsize=10, tol=1e-8, polish=True)
        if best is None or result.fun < best[0]:
            best = (float(result.fun), np.exp(result.x), orders)
    return best


def describe(label, parameters, values, orders=()) -> None:
    modes = ", ".join(f"{f:.0f} Hz Q {q:.1f} m/M {r:.3g} order {n}" for f, q, r, n in
                      zip(parameters[0::3], parameters[1::3], parameters[2::3], orders)) or "none"
    print(f"{label}: modes {modes}\n  fit numbers: Fig.6.5 solid - friction "
          f"{values['fig6.5']:.1f} dB (10), Fig.6.10 x2+delay - QST-2f {values['fig6.10']:.1f} "
          f"dB (12), spread of x2+delay {values['spread']:.1f} dB (<= 6)\n  check: QST-2f "
          f"{values['qst2']:.1f} dBA (61 +-4), QST-3f {values['qst3']:.1f} dBA (64 +-4)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", help="write the fitted housing to this housing file")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    lines = force_lines(load_preset("SPA-noise"))
    x2 = lines["x2", 800.0][1]
    bound = {name: largest_level_difference(x2["solid"], lines[name, 800.0][1]["solid"])
             for name in ("qst2", "qst3")}
    print(f"bounds over every linear housing (largest line ratio, 800 Hz): x2 - QST-2f "
          f"{bound['qst2']:.1f} dB (19 needed), x2 - QST-3f {bound['qst3']:.1f} dB (16), x2 solid "
          f"- friction {largest_level_difference(x2['solid'], x2['friction']):.1f} dB (10)")
    describe(f"rigid housing of radius {RADIUS * 100:g} cm (no mode)", (),
             numbers(lines, housing_of()))
    _, fitted, orders = search(lines, misfit, args.seed)
    describe("fitted on Fig.6.5 and Fig.6.10", fitted, numbers(lines, housing_of(fitted, orders)),
             orders)
    _, oracle, oracle_orders = search(lines, check_misfit, args.seed)
    describe("oracle fitted on Fig.6.13 itself (evidence only)", oracle,
             numbers(lines, housing_of(oracle, oracle_orders)), oracle_orders)
    if args.write:
        kept = [index for index in range(len(orders))
                if not (np.isclose(fitted[3 * index], BOUNDS[0][1], rtol=1e-3)
                        and np.isclose(fitted[3 * index + 2], BOUNDS[2][1], rtol=1e-3))]
        parameters = np.concatenate([fitted[3 * i:3 * i + 3] for i in kept]) if kept else ()
        housing = housing_of(parameters, [orders[i] for i in kept])
        describe("written", parameters, numbers(lines, housing), [orders[i] for i in kept])
        with open(args.write, "w", encoding="utf-8") as file:
            file.write(housing.to_toml())


if __name__ == "__main__":
    main()
