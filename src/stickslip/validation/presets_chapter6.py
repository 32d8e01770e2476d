"""Checks of the SPA-noise preset against Fig.6.13 (§6.2.3.2): the chapter-6 SPA on the Fig.6.12
load-curve bench driven at 800 Hz by x², QST-2f and QST-3f (Fig.6.9), its hanging-mode load
curves and its sound through the bench's radiator (``data/housing-SPA-noise-bench.toml``,
identified on Fig.6.13's levels); and the housing of Fig.6.5/6.10 (``data/housing-SPA-noise.toml``)
against the numbers it was identified on (scripts/fit_housing.py)."""

from __future__ import annotations

from functools import cache

import numpy as np

from .. import acoustics
from ..config import load_preset
from ..experiments.batch import steady_speeds
from ..experiments.compare import THESIS_FIG_6_13, compare_signals
from ..experiments.loadcurve import load_curve
from ..signals import make_signal
from . import check

FIG_6_13 = dict(zip(("x2", "qst2", "qst3"), THESIS_FIG_6_13))
FREQUENCY, AMPLITUDE = 800.0, 150.0  # Fig.6.9, Fig.2.12
# [Hz] Fig.6.5 is "centred on [1kHz;1.5kHz]"; the preset's amplifier (0.38 A into 0.3 µF)
# follows x² up to 840 Hz, so its 800 Hz run stands for it.
FIG_6_5_FREQUENCIES = (800.0,)
# [Hz] Fig.6.10's 100-2500 Hz sweep; the amplifier follows QST-2f up to 1865 Hz, so 2000 and
# 2500 Hz are left out (force_lines).
FIG_6_10_FREQUENCIES = (100.0, 200.0, 400.0, 800.0, 1250.0, 2000.0, 2500.0)
FIG_6_5_DIFFERENCE = 92.0 - 82.0  # [dB] fixed actuator (solid path) against moving (friction)
FIG_6_10_DIFFERENCE = 77.0 - 65.0  # [dB] x²+delay "around 77 dB", QST "until around 65 dB"
FIG_6_10_SPREAD = 6.0  # [dB] assumption: x²+delay "quite constant" read as within ±3 dB
# What the forces needed (measured on the fits): Table 5.1's 0.72 g moving mass on a soft mount
# (8.2e4 N/m, F_N 2.6 N) met the speeds with forces 0.10 / 0.015 / 0.08 N -- the slider rode the
# mount's resonance, F_b/v0 15 N·s/m against the thesis' 270; F_N 5-10 N alone kept x² at
# 0.13 N and stopped QST; σ0 1e6-3e8 N/m, a Stribeck velocity 1-10 mm/s, σ1 ×0.1-×10 changed
# the forces by < 25 %. The Fig.6.12 bench's moving mass (2.5 g) with F_N 8-9.5 N and a stiffer
# mount gives the forces; with it at 0.72 g QST stands still and x² runs backwards. Least
# squares on the six targets stopped at 1.19 / 0.30 / 0.45 N (QST-3f at -55 %), the minimax fit
# the preset has (data/targets/SPA-noise.toml) at 1.20 / 0.29 / 0.60 N, every band met.
# What bounds the forces (docs/noise.md, "The blocked forces"; validation/blocked_force.py),
# measured on the least-squares values: not the spring test (the same 1.19 N on springs of
# 161-1610 N/m and under a constant load), not the friction law at stall (Coulomb 1.30 N). The
# exact Coulomb solution of that x² drive on a rigid structure gives 1.385 N = 0.43 μs·F_N (its
# model reduction: 1.367 N): the 118 µs slewed drop lets the moving mass run ahead, turn and
# slide back after it, and at stall the period-mean friction is the load, so the stall lies
# below μd·F_N. The thesis' pair, 7.5 mm/s and 2 N, is that of a rigid drive with a 10 µm
# stroke and a 40 µs drop (closed form: 7.65 mm/s, 1.98 N).
FIG_6_5_DEPARTURE = (
    "no housing reaches it: on every harmonic of the drive the friction force into the housing "
    "is within 8.1 dB of the solid path's (the largest line ratio bounds any linear filter)")
FIG_6_10_DEPARTURE = (
    "the fit trades it against Fig.6.5 (unreachable: 4.0 of 10 dB) and the spread; the rigid "
    "body alone gives 14.8 dB with a 9.2 dB spread")


def _driven(name: str, frequency: float = FREQUENCY):
    motor = load_preset("SPA-noise")
    return motor.with_drive(make_signal(name, frequency=frequency, amplitude=AMPLITUDE))


@cache
def _speeds() -> dict[str, float]:
    return dict(zip(FIG_6_13, (s.mean_speed for s in steady_speeds(
        [_driven(name) for name in FIG_6_13]))))


@cache
def _levels() -> dict[str, float]:
    from ..housing import preset_housing

    comparison = compare_signals(load_preset("SPA-noise"), list(FIG_6_13),
                                 calibration="80dBA:x2@800Hz", forces=False,
                                 housing=preset_housing("SPA-noise-bench"))
    return {name: comparison.row(name).noise.dba for name in FIG_6_13}


def _blocked_force(name: str) -> float:
    return load_curve(_driven(name), 1).blocked_force


def force_lines(motor, report=print) -> dict:
    """Force lines into the mounting, ``(frequencies [Hz], {"solid": [N], "friction": [N]})``
    per (signal, frequency) of Fig.6.5, Fig.6.10 and Fig.6.13, at 150 V; a drive the amplifier
    cannot follow is left out (``report`` says which)."""
    from ..compile import check_amplifier
    from ..errors import AmplifierLimitError
    from ..noise import RigidHousing, relative_estimate

    runs = [("x2", f) for f in FIG_6_5_FREQUENCIES]
    runs += [(s, f) for s in ("x2-delay", "qst2") for f in FIG_6_10_FREQUENCIES]
    runs += [(s, FREQUENCY) for s in FIG_6_13]
    lines = {}
    for name, frequency in dict.fromkeys(runs):
        driven = motor.with_drive(make_signal(name, frequency=frequency, amplitude=AMPLITUDE))
        try:
            check_amplifier(driven)
        except AmplifierLimitError as error:
            report(f"left out: {error}")
            continue
        estimate = relative_estimate(driven, include_friction=True)
        unfiltered = RigidHousing().gain(estimate.frequencies)  # undo its dF/dt: force lines
        lines[name, frequency] = (estimate.frequencies,
                                  {path: pressure / unfiltered
                                   for path, pressure in estimate.path_pressure.items()})
    return lines


def source_levels(motor, record: int = 40) -> dict[str, dict[str, float]]:
    """Fig.6.13's x², QST-2f and QST-3f levels [dBA] at 800 Hz, x² calibrated to 80 dBA, through
    the compact rigid dipole (pressure ∝ dF/dt) from two sources: ``"mount"``, the force into the
    mounting (the noise model's solid path), and ``"casing"``, m_c·a_c, the force that
    accelerates the casing DOF -- the radiating body when the casing mass carries the housing's
    effective mass, as SPA-noise's does (scripts/noise_source.py, docs/noise.md)."""
    from ..noise import RigidHousing, audible, steady_record

    raw: dict[str, dict[str, float]] = {"mount": {}, "casing": {}}
    for name in FIG_6_13:
        steady = steady_record(
            motor.with_drive(make_signal(name, frequency=FREQUENCY, amplitude=AMPLITUDE)), record)
        for source, variable in (("mount", "housing_force"), ("casing", "casing_displacement")):
            frequencies, lines = acoustics.spectrum(steady.samples(variable), steady.rate)
            if source == "casing":  # m_c·a_c = −ω²·m_c·X_c line by line
                lines = lines * motor.structure.casing_mass * (2 * np.pi * frequencies) ** 2
            heard = audible(frequencies)
            raw[source][name] = acoustics.weighted_level(
                frequencies[heard], lines[heard] * RigidHousing().gain(frequencies[heard]))
    return {source: {name: 80.0 - values["x2"] + values[name] for name in FIG_6_13}
            for source, values in raw.items()}


def _level(lines, housing, path="solid") -> float:
    frequencies, forces = lines
    return acoustics.weighted_level(frequencies, forces[path] * housing.gain(frequencies), "A")


def housing_numbers(lines: dict, housing) -> dict[str, float]:
    """Through ``housing``: Fig.6.5's solid − friction path level of x² [dB], Fig.6.10's mean
    x²+delay − QST-2f [dB] and the spread of x²+delay's level over the sweep [dB], and
    Fig.6.13's QST-2f and QST-3f levels [dBA] with x² calibrated to 80 dBA."""
    solid_vs_friction = np.mean([_level(lines["x2", f], housing)
                                 - _level(lines["x2", f], housing, "friction")
                                 for f in FIG_6_5_FREQUENCIES])
    sweep = [f for f in FIG_6_10_FREQUENCIES if ("x2-delay", f) in lines and ("qst2", f) in lines]
    delay = np.array([_level(lines["x2-delay", f], housing) for f in sweep])
    qst = np.array([_level(lines["qst2", f], housing) for f in sweep])
    x2 = _level(lines["x2", FREQUENCY], housing)
    return {"fig6.5": float(solid_vs_friction), "fig6.10": float(np.mean(delay - qst)),
            "spread": float(delay.max() - delay.min()),
            "qst2": 80.0 - x2 + _level(lines["qst2", FREQUENCY], housing),
            "qst3": 80.0 - x2 + _level(lines["qst3", FREQUENCY], housing)}


@cache
def _housing_numbers() -> dict[str, float]:
    from ..housing import preset_housing

    return housing_numbers(force_lines(load_preset("SPA-noise"), report=lambda text: None),
                           preset_housing("SPA-noise"))


for _name, _label in (("x2", "x²"), ("qst2", "QST-2f"), ("qst3", "QST-3f")):
    check(f"fig6.13-spa-noise-speed-{_name}", quantity=f"SPA-noise no-load speed, {_label} 800 Hz",
          source="thesis Fig.6.13", reference=FIG_6_13[_name].speed, unit="mm/s",
          rel_tol=0.30)(lambda name=_name: _speeds()[name])
    check(f"fig6.13-spa-noise-force-{_name}", quantity=f"SPA-noise blocked force, {_label} 800 Hz",
          source="thesis Fig.6.13", reference=FIG_6_13[_name].force, unit="N", rel_tol=0.50,
          quick=False)(
              lambda name=_name: _blocked_force(name))

# Fit targets: the bench's radiator is identified on these two levels (its file says why).
for _name, _label in (("qst2", "QST-2f"), ("qst3", "QST-3f")):
    check(f"fig6.13-spa-noise-level-{_name}",
          quantity=f"SPA-noise sound level at 30 cm, {_label} (x² calibrated to 80 dBA, the "
                   f"Fig.6.12 bench's radiator data/housing-SPA-noise-bench.toml; fit target)",
          source="thesis Fig.6.13", reference=FIG_6_13[_name].dba, unit="dBA", abs_tol=4.0,
          quick=False)(lambda name=_name: _levels()[name])

# The housing's fit targets: how far the identified housing meets the numbers it was fitted on.
check("fig6.5-spa-noise-solid-vs-friction-path",
      quantity="SPA-noise x² level, solid path minus friction path (fitted housing; fit target)",
      source="thesis Fig.6.5 (92 against 82 dBA)", reference=FIG_6_5_DIFFERENCE, unit="dB",
      abs_tol=3.0, quick=False, departure=FIG_6_5_DEPARTURE)(
          lambda: _housing_numbers()["fig6.5"])
check("fig6.10-spa-noise-delay-vs-qst",
      quantity="SPA-noise x²+delay minus QST-2f level, mean over 100-1250 Hz (fitted housing; "
               "fit target)",
      source="thesis Fig.6.10 (77 against 65 dB)", reference=FIG_6_10_DIFFERENCE, unit="dB",
      abs_tol=4.0, quick=False, departure=FIG_6_10_DEPARTURE)(
          lambda: _housing_numbers()["fig6.10"])
check("fig6.10-spa-noise-delay-flat",
      quantity="SPA-noise x²+delay level spread over 100-1250 Hz, fitted housing (fit target)",
      source="thesis Fig.6.10 ('quite constant')", reference=0.0, unit="dB",
      abs_tol=FIG_6_10_SPREAD, quick=False)(lambda: _housing_numbers()["spread"])
