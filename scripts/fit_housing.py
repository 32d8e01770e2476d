"""Identify the two structures SPA-noise radiates through: the housing of Fig.6.5/6.10 and the
load-curve bench of Fig.6.12, on which Fig.6.13's levels were measured.

    python scripts/fit_housing.py [--write FILE] [--write-bench FILE]

The thesis measures SPA-noise's sound on two set-ups (§6.1.2, §6.2.3):

- **the housing** "the SPA is fixed on", whose "modal landscape is assessed by a shock hammer"
  (Fig.6.10), identified on
  - Fig.6.5: x² with the fixed actuator (the solid path) 92 dBA, with the moving actuator (the
    vibration through the friction interface) 82 dBA, actuation "centred on [1 kHz; 1.5 kHz]":
    the model's solid-path level minus its friction-path level, x² at 800 Hz (the preset's
    amplifier follows x² up to 840 Hz);
  - Fig.6.10: x² + delay "quite constant - around 77 dB - no matter the actuation frequency"
    over 100-2500 Hz, the QST signal (Eq.6.4, QST-2f) "until around 65 dB": the mean
    difference x²+delay − QST-2f, and the spread (max − min) of x²+delay's level, at
    100-2500 Hz (the frequencies the preset's amplifier follows);
- **the bench** of Fig.6.12 ("Actuation setup ... introduced in section 2.2.4"), where the
  moving mass pushes a spring and force sensor: Fig.6.13's load curves *and* its levels, x²
  80, QST-2f 61, QST-3f 64 dBA at 30 cm. The thesis says how much QST's level owes to the
  structure ("Modal landscape of the casing where the SPA is fixed is not always an available
  piece of information so a setting phase must be required", §6.2.3.1), and gives no modal data
  of the bench: its radiator is identified on the two QST levels (x² calibrated to 80 dBA).
  Two levels fit by six parameters test nothing of the model; the fit shows that a radiator of
  plausible modes makes the preset's forces sound as Fig.6.13 heard them.

Each structure is a rigid body plus two modes (frequency 1-20 kHz, Q 5-50, modal mass 0.01-10
times the rigid mass, radiation order 0/1/2 each); the rigid mass and radius are assumptions.
The force spectra into the mounting are simulated once (the SPA-noise preset, 150 V) and
filtered by every candidate, so the search costs algebra only. ``--write`` / ``--write-bench``
write the housing / the bench as housing files (``data/housing-SPA-noise.toml``,
``data/housing-SPA-noise-bench.toml``).
"""

from __future__ import annotations

import argparse
import dataclasses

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
# A mode whose removal leaves every fit and check number within UNSEEN dB radiates nothing they
# need: it is dropped from the written housing.
UNSEEN = 0.01  # [dB]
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


def bench_misfit(values) -> float:
    """Fig.6.13's squared level errors [dB²] (x² calibrated to 80 dBA): the bench's objective."""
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


def written(lines, parameters, orders, source: str):
    """The housing of a search result with ``source``, without the modes whose removal changes
    no number by more than UNSEEN dB (they radiate nothing the numbers need)."""
    def modes(indices):  # (parameters, orders) of the modes ``indices``
        return (np.concatenate([parameters[3 * i:3 * i + 3] for i in indices]) if indices
                else (), [orders[i] for i in indices])

    kept = list(range(len(orders)))
    full = numbers(lines, housing_of(parameters, orders))
    for index in reversed(range(len(orders))):
        others = [i for i in kept if i != index]
        trial = numbers(lines, housing_of(*modes(others)))
        if all(abs(trial[key] - full[key]) <= UNSEEN for key in full):
            kept = others
    kept_parameters, kept_orders = modes(kept)
    housing = housing_of(kept_parameters, kept_orders)
    return dataclasses.replace(housing, source=source), kept_parameters, kept_orders


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", help="write the housing (Fig.6.5/6.10) to this housing file")
    parser.add_argument("--write-bench", help="write the Fig.6.12 bench (Fig.6.13) to this file")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    lines = force_lines(load_preset("SPA-noise"))
    frequencies, x2 = lines["x2", 800.0]
    harmonics = np.isclose(np.mod(frequencies, 800.0), 0.0)  # the lines of the periodic drive
    x2 = {path: force[harmonics] for path, force in x2.items()}
    bound = {name: largest_level_difference(x2["solid"],
                                            lines[name, 800.0][1]["solid"][harmonics])
             for name in ("qst2", "qst3")}
    print(f"bounds over every linear housing (largest line ratio, 800 Hz): x2 - QST-2f "
          f"{bound['qst2']:.1f} dB (19 needed), x2 - QST-3f {bound['qst3']:.1f} dB (16), x2 solid "
          f"- friction {largest_level_difference(x2['solid'], x2['friction']):.1f} dB (10)")
    describe(f"rigid housing of radius {RADIUS * 100:g} cm (no mode)", (),
             numbers(lines, housing_of()))
    for label, objective, path, source in (
            ("housing, fitted on Fig.6.5 and Fig.6.10", misfit, args.write,
             "scripts/fit_housing.py on Fig.6.5 and Fig.6.10 (thesis §6.1.2, §6.2.3.1)"),
            ("Fig.6.12 bench, fitted on Fig.6.13's levels", bench_misfit, args.write_bench,
             "scripts/fit_housing.py on Fig.6.13's QST-2f and QST-3f levels (thesis §6.2.3.2)")):
        _, fitted, orders = search(lines, objective, args.seed)
        describe(label, fitted, numbers(lines, housing_of(fitted, orders)), orders)
        if path:
            housing, kept, kept_orders = written(lines, fitted, orders, source)
            describe(f"written to {path}", kept, numbers(lines, housing), kept_orders)
            with open(path, "w", encoding="utf-8") as file:
                file.write(housing.to_toml())


if __name__ == "__main__":
    main()
