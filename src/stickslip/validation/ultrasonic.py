"""Ultrasonic SPA (§6.2.4): Table 6.3's modes, Eq.6.11's weights, Fig.6.18/6.21 speeds, Fig.6.20."""

from __future__ import annotations

import dataclasses
import functools
import math

from .. import ultrasonic as us
from ..config import load_preset
from ..fem import sizing
from ..fem.geometries import load_geometry
from ..heating import heating
from ..simulate import simulate
from . import Measured, check

PERIODS = 300  # 13.6 ms at 22 kHz: the start-up (12 cycles) and the speed (~140) settled


@functools.lru_cache(maxsize=None)
def _nominal() -> tuple[float, float]:
    return sizing.actuation_frequencies(load_geometry("us-spa"))


@functools.lru_cache(maxsize=None)
def _preset():
    return load_preset("US-SPA")


@functools.lru_cache(maxsize=None)
def _tuned(direction: int):
    """The automatic tuning on the thesis' hybrid model (Fig.6.18: the friction line on the
    thrust axis, no offset)."""
    motor = us.co_located(_preset())
    return simulate(us.tuned_motor(motor, us.tune_from_model(motor, direction=direction)),
                    periods=PERIODS)


@functools.lru_cache(maxsize=None)
def _directions(offset: bool, reversal: str):
    """The thesis' C = 1, D = 0.34, Φ = π and its reversal, with or without the thrust offset."""
    motor = _preset() if offset else us.co_located(_preset())
    return us.directions(motor, reversal, periods=PERIODS)


def _asymmetry(offset: bool, reversal: str) -> Measured:
    result = _directions(offset, reversal)
    return Measured(result["asymmetry"], detail=f"{result['forward_speed'] * 1e3:.2f} / "
                    f"{result['backward_speed'] * 1e3:.2f} mm/s")


@check("table6.3-us-spa-f1", quantity="US-SPA first actuation mode (us-spa geometry, "
       "embedded FEM, default mesh)", source="thesis Table 6.3 (FEM)", reference=21.9e3,
       unit="kHz", rel_tol=0.03, quick=False)
def _():
    return _nominal()[0]


@check("table6.3-us-spa-f2", quantity="US-SPA second actuation mode (us-spa geometry, "
       "embedded FEM, default mesh)", source="thesis Table 6.3 (FEM)", reference=42.2e3,
       unit="kHz", rel_tol=0.03, quick=False)
def _():
    return _nominal()[1]


@check("table6.3-us-spa-ratio-error", quantity="US-SPA: f2 below the ideal 2·f1",
       source="thesis §6.2.4 (42.2 against 43.8 kHz: 3.7 %)", reference=0.037, unit="",
       abs_tol=0.02, quick=False)
def _():
    return sizing.ratio_error(*_nominal())


@check("fig6.17-us-spa-sizing", quantity="f2/f1 after sizing the shaft thickness by FEM",
       source="§6.2.4, Fig.6.17: f2 = 2·f1 sought (issue: within 0.5 %)", reference=2.0,
       unit="", rel_tol=0.005, quick=False)
def _():
    result = sizing.size_shell("us-spa", "shaft_thickness", bounds=(0.33e-3, 0.39e-3))
    return Measured(result.achieved_ratio, detail=f"shaft thickness {result.value * 1e3:.4f} mm,"
                    f" f1 {result.first / 1e3:.2f} kHz, f2 {result.second / 1e3:.2f} kHz, "
                    f"{len(result.evaluations)} FEM runs")


@check("us-spa-mesh-convergence", quantity="US-SPA f2: change from refinement 2 to 3",
       source="mesh refinement study (issue: < 1 %)", reference=0.0, unit="", abs_tol=0.01,
       quick=False)
def _():
    study = sizing.refinement_study("us-spa", (1, 2, 3))
    changes = study.relative_changes()
    return Measured(max(changes[-1]), detail=", ".join(
        f"r{r}: {f1 / 1e3:.3f}/{f2 / 1e3:.3f} kHz" for r, f1, f2 in
        zip(study.refinements, study.first, study.second)))


@check("s6.2.4-qst-weight-d", quantity="ultrasonic QST weight D from tones 2.78/2.76 µm",
       source="thesis §6.2.4 (C = 1, D = 0.34)", reference=0.34, unit="", abs_tol=0.005)
def _():
    tuning = us.tune_qst(us.ToneResponse(22.0e3, 2.78e-6), us.ToneResponse(45.1e3, 2.76e-6))
    return tuning.second_mode_weight


@check("s6.2.4-tuned-harmonic-ratio", quantity="US-SPA: displacement harmonic ratio with the "
       "automatic tuning", source="Eq.6.4 (1/3; issue: within 2 %)", reference=1 / 3, unit="",
       rel_tol=0.02)
def _():
    return us.harmonic_content(_tuned(1).dataset)["ratio"]


@check("fig6.18-us-spa-model-speed", quantity="US-SPA no-load speed, QST displacement "
       "(automatic tuning), the thesis' hybrid model: no thrust offset",
       source="thesis Fig.6.18 (hybrid model, ≈ 25 mm/s)",
       reference=25e-3, unit="mm/s", rel_tol=0.30)
def _():
    return _tuned(1).metrics()["mean_speed"]


@check("fig6.21-us-spa-measured-speed", quantity="US-SPA forward speed, the thesis' C = 1, "
       "D = 0.34 with the 44.0 vs 45.1 kHz mismatch and the thrust-axis offset",
       source="thesis Fig.6.21 (measured 30 mm/s forward)", reference=30e-3, unit="mm/s",
       rel_tol=0.30)
def _():
    return _directions(True, "harmonic")["forward_speed"]


@check("fig6.21-us-spa-asymmetry", quantity="US-SPA asymmetry (|v+| − |v−|)/mean, thesis "
       "C, D with Φ and Φ + π, the friction line 0.16 mm off the thrust axis (preset)",
       source="thesis Fig.6.21 (30/10 mm/s: +1.0), §6.2.4 'as previously, an asymmetry "
       "occurs' (the thrust-axis offset of §3.1.1.4)", reference=1.0, unit="", abs_tol=0.5)
def _():
    return _asymmetry(True, "harmonic")


@check("fig6.21-us-spa-asymmetry-two-way", quantity="US-SPA asymmetry as "
       "fig6.21-us-spa-asymmetry with the two-way modal coupling (the friction force acting on "
       "the modes)", source="thesis Fig.6.21 (30/10 mm/s: +1.0); §6.2.4 assumes the actuator "
       "does not see the moving mass: the offset's asymmetry must not rest on that",
       reference=1.0, unit="", abs_tol=0.5, quick=False)
def _():
    motor = _preset()
    two_way = motor.replace(structure=dataclasses.replace(motor.structure, coupling="two-way"))
    result = us.directions(two_way, "harmonic", periods=PERIODS)
    return Measured(result["asymmetry"], detail=f"{result['forward_speed'] * 1e3:.2f} / "
                    f"{result['backward_speed'] * 1e3:.2f} mm/s")


@check("s6.2.4-us-spa-colocated-mirror", quantity="US-SPA asymmetry without the thrust "
       "offset, thesis C, D, Φ = π reversed in time (= Φ + π at Φ = π)",
       source="closed form: linear modes and an odd friction law give mirror-image "
       "directions, the 45.1/44.0 kHz mismatch included", reference=0.0, unit="",
       abs_tol=0.01)
def _():
    return _asymmetry(False, "time")


@check("s6.2.4-us-spa-time-reversal-mistuning", quantity="US-SPA: displacement phase of the "
       "time-mirrored tuned drive less π − Φ_x + 2δ (δ = ψ2 − 2ψ1 from the tones at 22/44 kHz)",
       source="closed form: the time mirror maps Φ to π − Φ, so Φ_x = Φ + δ to π − Φ_x + 2δ",
       reference=0.0, unit="rad", abs_tol=0.02, quick=False)
def _():
    motor = us.co_located(_preset())
    tuned = us.tuned_motor(motor, us.tune_from_model(motor))
    result = us.directions(tuned, "time", periods=PERIODS)
    expected = math.pi - result["forward_displacement_phase"] + 2 * us.modal_phase_offset(motor)
    return Measured(us.wrap(result["backward_displacement_phase"] - expected),
                    detail=f"2δ = {math.degrees(2 * us.modal_phase_offset(motor)):.1f}°; "
                    f"{result['forward_speed'] * 1e3:.1f} / "
                    f"{result['backward_speed'] * 1e3:.1f} mm/s, asymmetry "
                    f"{result['asymmetry']:+.3f}")


@check("s6.2.4-us-spa-slip-slip", quantity="US-SPA: largest fraction of a steady cycle stuck (tuned, and "
       "the preset both ways)",
       source="§6.2.4: 'no more stick-slip is expected but only slip-slip'", reference=0.0,
       unit="", abs_tol=0.01)
def _():
    preset = _directions(True, "harmonic")  # both directions with the thrust offset
    return max(us.regime(_tuned(1).dataset)["largest_stuck_fraction"],
               preset["forward_largest_stuck_fraction"],
               preset["backward_largest_stuck_fraction"])


@check("fig6.20-us-spa-temperature", quantity="US-SPA steady temperature at 22 kHz, 150 V, "
       "in °C (lumped thermal model)", source="thesis Fig.6.20 (below the 190 °C Curie "
       "temperature); reference 105 ± 85: between the 20 °C ambient and 190 °C",
       reference=105.0, unit="", abs_tol=85.0)
def _():
    return heating(_preset()).steady_temperature
