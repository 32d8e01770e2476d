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

from stickslip import acoustics, noise
from stickslip.compile import check_amplifier
from stickslip.config import load_preset
from stickslip.errors import AmplifierLimitError
from stickslip.housing import RadiatingHousing, RadiatingMode, largest_level_difference
from stickslip.signals import make_signal

AMPLITUDE = 150.0  # [V] Fig.2.12
# [Hz] Fig.6.5 is "centred on [1kHz;1.5kHz]"; the preset's amplifier (0.38 A into 0.3 µF)
# follows x² up to 840 Hz, so the highest x² line it can run stands for it.
FIG_6_5 = (800.0,)
FIG_6_10 = (100.0, 200.0, 400.0, 800.0, 1250.0, 2000.0, 2500.0)  # [Hz] the 100-2500 Hz sweep
FIG_6_5_DIFFERENCE = 92.0 - 82.0  # [dB] fixed (solid) against moving actuator (friction)
FIG_6_10_DIFFERENCE = 77.0 - 65.0  # [dB] x²+delay against QST
FIG_6_10_SPREAD = 6.0  # [dB] assumption: "quite constant" read as within ±3 dB
# assumptions (the thesis gives the housing's modal landscape as a picture only):
MASS = 0.05  # [kg] a few-centimetre aluminium housing with the motor's mounting plate
RADIUS = 0.02  # [m] equivalent radius of a housing of about 4 cm
# Free parameters: two housing modes, (frequency [Hz], quality, modal mass / rigid mass) each,
# searched on a log scale: a few-centimetre housing's first modes lie between 1 and 20 kHz;
# Q 5-50 (bolted aluminium); modal mass 1 % to 10 times the rigid mass.
BOUNDS = [(1000.0, 20000.0), (5.0, 50.0), (0.01, 10.0)] * 2
def spectra(motor):
    """Force lines into the mounting (solid, friction) of each (signal, frequency) used."""
    runs = [("x2", f) for f in FIG_6_5] + [(s, f) for s in ("x2-delay", "qst2") for f in FIG_6_10]
    runs += [(s, 800.0) for s in ("x2", "qst2", "qst3")]
    out = {}
    rigid = noise.RigidHousing()
    for name, frequency in dict.fromkeys(runs):
        driven = motor.with_drive(make_signal(name, frequency=frequency, amplitude=AMPLITUDE))
        try:
            check_amplifier(driven)
        except AmplifierLimitError as error:
            print(f"left out: {error}")
            continue
        estimate = noise.relative_estimate(driven, include_friction=True)
        unfiltered = rigid.gain(estimate.frequencies)
        out[name, frequency] = (estimate.frequencies,
                                {path: pressure / unfiltered
                                 for path, pressure in estimate.path_pressure.items()})
    return out


def level(lines, housing, path="solid"):
    frequencies, forces = lines
    return acoustics.weighted_level(frequencies, forces[path] * housing.gain(frequencies), "A")


def numbers(lines, housing) -> dict:
    """The fit's three numbers and the check's two for one housing."""
    solid_vs_friction = np.mean([level(lines["x2", f], housing)
                                 - level(lines["x2", f], housing, "friction") for f in FIG_6_5])
    run = [f for f in FIG_6_10 if ("x2-delay", f) in lines and ("qst2", f) in lines]
    delay = np.array([level(lines["x2-delay", f], housing) for f in run])
    qst = np.array([level(lines["qst2", f], housing) for f in run])
    x2 = level(lines["x2", 800.0], housing)
    return {"fig6.5": solid_vs_friction, "fig6.10": float(np.mean(delay - qst)),
            "spread": float(delay.max() - delay.min()),
            "qst2": 80.0 - x2 + level(lines["qst2", 800.0], housing),
            "qst3": 80.0 - x2 + level(lines["qst3", 800.0], housing)}


def misfit(values) -> float:
    """Sum of squared errors of the fit numbers in dB (the spread counts beyond its bound)."""
    return ((values["fig6.5"] - FIG_6_5_DIFFERENCE) ** 2
            + (values["fig6.10"] - FIG_6_10_DIFFERENCE) ** 2
            + max(0.0, values["spread"] - FIG_6_10_SPREAD) ** 2)


def housing_of(parameters=()):
    """The housing of a parameter vector (frequency, quality, mass ratio per mode)."""
    modes = tuple(RadiatingMode(f, q, ratio * MASS) for f, q, ratio in
                  zip(parameters[0::3], parameters[1::3], parameters[2::3]))
    return RadiatingHousing(MASS, RADIUS, modes)


def check_misfit(values) -> float:
    """Fig.6.13's squared errors [dB²]: what the fit must NOT use (the oracle's objective)."""
    return (values["qst2"] - 61.0) ** 2 + (values["qst3"] - 64.0) ** 2


def search(lines, objective, seed):
    """Differential evolution over BOUNDS (log-scaled) of ``objective(numbers)``."""
    from scipy.optimize import differential_evolution

    logs = [(np.log(low), np.log(high)) for low, high in BOUNDS]
    result = differential_evolution(
        lambda x: objective(numbers(lines, housing_of(np.exp(x)))), logs, seed=seed,
        maxiter=60, popsize=12, tol=1e-8, polish=True)
    return np.exp(result.x)


def describe(label, parameters, values) -> None:
    modes = ", ".join(f"{f:.0f} Hz Q {q:.1f} m/M {r:.3g}" for f, q, r in
                      zip(parameters[0::3], parameters[1::3], parameters[2::3])) or "none"
    print(f"{label}: modes {modes}\n  fit numbers: Fig.6.5 solid - friction "
          f"{values['fig6.5']:.1f} dB (10), Fig.6.10 x2+delay - QST-2f {values['fig6.10']:.1f} "
          f"dB (12), spread of x2+delay {values['spread']:.1f} dB (<= 6)\n  check: QST-2f "
          f"{values['qst2']:.1f} dBA (61 +-4), QST-3f {values['qst3']:.1f} dBA (64 +-4)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", help="write the fitted housing to this housing file")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    lines = spectra(load_preset("SPA-noise"))
    x2 = lines["x2", 800.0][1]
    bound = {name: largest_level_difference(x2["solid"], lines[name, 800.0][1]["solid"])
             for name in ("qst2", "qst3")}
    print(f"bounds over every linear housing (largest line ratio, 800 Hz): x2 - QST-2f "
          f"{bound['qst2']:.1f} dB (19 needed), x2 - QST-3f {bound['qst3']:.1f} dB (16), x2 solid "
          f"- friction {largest_level_difference(x2['solid'], x2['friction']):.1f} dB (10)")
    describe("rigid compact housing (no mode)", (), numbers(lines, housing_of()))
    fitted = search(lines, misfit, args.seed)
    describe("fitted on Fig.6.5 and Fig.6.10", fitted, numbers(lines, housing_of(fitted)))
    oracle = search(lines, check_misfit, args.seed)
    describe("oracle fitted on Fig.6.13 itself (evidence only)", oracle,
             numbers(lines, housing_of(oracle)))
    if args.write:
        housing = housing_of(fitted)
        with open(args.write, "w", encoding="utf-8") as file:
            file.write(housing.to_toml())


if __name__ == "__main__":
    main()
