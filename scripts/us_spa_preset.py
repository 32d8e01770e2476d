"""Build the US-SPA preset's modes file and identify its free stroke and second-mode Q (§6.2.4).

    python scripts/us_spa_preset.py            # print the identified values
    python scripts/us_spa_preset.py --write    # also rewrite config/presets/US-SPA.modes.json

The modes are the first two actuation modes of the ``us-spa`` geometry (embedded FEM, default
mesh) with the measured frequencies of Fig.6.19 (22.0 and 45.1 kHz) in place of the FEM's. With
Q1 assumed (QUALITY_FIRST), the free stroke is set so that a full-range sine at 22.0 kHz moves
the contact point by 2.78 µm, and Q2 so that one at 45.1 kHz moves it by 2.76 µm (§6.2.4).
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

from scipy.optimize import brentq

import stickslip
from stickslip.fem.geometries import load_geometry
from stickslip.fem.sizing import actuation_model
from stickslip.ultrasonic import model_tone

MEASURED = (22.0e3, 45.1e3)  # [Hz] Fig.6.19
AMPLITUDES = (2.78e-6, 2.76e-6)  # [m] §6.2.4, single tones at full voltage
QUALITY_FIRST = 5.0  # assumption, see the preset's source text
PRESETS = Path(stickslip.__file__).parent / "config" / "presets"


def modes(q1: float, q2: float):
    model = actuation_model(load_geometry("us-spa"), (q1, q2))
    shifted = tuple(dataclasses.replace(mode, frequency=f, label=f"actuation mode #{index}")
                    for index, (mode, f) in enumerate(zip(model.modes, MEASURED), start=1))
    return dataclasses.replace(model, modes=shifted,
                               source="embedded FEM of geometry us-spa (ports, masses); "
                                      "frequencies measured, Fig.6.19")


def identify(write: bool) -> dict:
    motor = stickslip.load_preset("US-SPA")
    path = PRESETS / "US-SPA.modes.json"

    def with_modes(q2, stroke):
        model = modes(QUALITY_FIRST, q2)
        model.save(path)
        structure = stickslip.structure.modal_structure.load_modal_structure(
            path, coupling=motor.structure.coupling)
        actuator = dataclasses.replace(motor.actuator, free_stroke=stroke)
        return motor.replace(structure=structure, actuator=actuator)

    original = path.read_text()
    try:
        stroke = motor.actuator.free_stroke
        q2 = QUALITY_FIRST
        for _ in range(3):  # the two tones couple weakly through the off-resonant mode
            trial = with_modes(q2, stroke)
            stroke *= AMPLITUDES[0] / model_tone(trial, MEASURED[0]).amplitude
            q2 = brentq(lambda q: model_tone(with_modes(q, stroke), MEASURED[1]).amplitude
                        - AMPLITUDES[1], 1.0, 1000.0, xtol=1e-6)
        final = with_modes(q2, stroke)
        result = {"free_stroke": stroke, "quality_first": QUALITY_FIRST, "quality_second": q2,
                  "tone_first": model_tone(final, MEASURED[0]).amplitude,
                  "tone_second": model_tone(final, MEASURED[1]).amplitude}
    finally:
        if not write:
            path.write_text(original)
    return result


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="rewrite the modes file")
    for key, value in identify(parser.parse_args().write).items():
        print(f"{key} = {value:.6g}")
