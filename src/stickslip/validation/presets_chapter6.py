"""Checks of the SPA-noise preset against Fig.6.13 (§6.2.3.2): the chapter-6 SPA on its housing
driven at 800 Hz by x², QST-2f and QST-3f (Fig.6.9), hanging-mode load curves (Fig.6.12)."""

from __future__ import annotations

from functools import cache

from ..config import load_preset
from ..experiments.batch import steady_speeds
from ..experiments.compare import THESIS_FIG_6_13, compare_signals
from ..experiments.loadcurve import load_curve
from ..signals import make_signal
from . import check

FIG_6_13 = dict(zip(("x2", "qst2", "qst3"), THESIS_FIG_6_13))
FREQUENCY, AMPLITUDE = 800.0, 150.0  # Fig.6.9, Fig.2.12
QST2_SPRING = 20.0  # [N/m]: the default spring is too stiff to resolve QST-2f's small force
FORCE_DEPARTURE = ("the fitted motor moves at the thesis' speeds but loses its step after slip "
                   "at loads far below μd·F_N: forces 0.10 / 0.015 / 0.08 N; no plausible "
                   "lumped set found reaches 2 N on x² at 800 Hz (≤ 0.8 N over I_lim 1-5 A, "
                   "Q 1-20, F_N 5-10 N)")
LEVEL_DEPARTURE = ("the fitted casing-on-housing mode (~920 Hz) passes QST's strong 800 Hz line "
                   "into the housing force; noise.py's rigid housing has no modal landscape "
                   "of the housing (Fig.6.10)")


def _driven(name: str):
    motor = load_preset("SPA-noise")
    return motor.with_drive(make_signal(name, frequency=FREQUENCY, amplitude=AMPLITUDE))


@cache
def _speeds() -> dict[str, float]:
    return dict(zip(FIG_6_13, (s.mean_speed for s in steady_speeds(
        [_driven(name) for name in FIG_6_13]))))


@cache
def _levels() -> dict[str, float]:
    comparison = compare_signals(load_preset("SPA-noise"), list(FIG_6_13),
                                 calibration="80dBA:x2@800Hz", forces=False)
    return {name: comparison.row(name).noise.dba for name in FIG_6_13}


def _blocked_force(name: str) -> float:
    return load_curve(_driven(name), 1,
                      spring_stiffness=QST2_SPRING if name == "qst2" else None).blocked_force


for _name, _label in (("x2", "x²"), ("qst2", "QST-2f"), ("qst3", "QST-3f")):
    check(f"fig6.13-spa-noise-speed-{_name}", quantity=f"SPA-noise no-load speed, {_label} 800 Hz",
          source="thesis Fig.6.13", reference=FIG_6_13[_name].speed, unit="mm/s",
          rel_tol=0.30)(lambda name=_name: _speeds()[name])
    check(f"fig6.13-spa-noise-force-{_name}", quantity=f"SPA-noise blocked force, {_label} 800 Hz",
          source="thesis Fig.6.13", reference=FIG_6_13[_name].force, unit="N", rel_tol=0.50,
          quick=False, departure=FORCE_DEPARTURE)(lambda name=_name: _blocked_force(name))

for _name, _label in (("qst2", "QST-2f"), ("qst3", "QST-3f")):
    check(f"fig6.13-spa-noise-level-{_name}",
          quantity=f"SPA-noise sound level at 30 cm, {_label} (x² calibrated to 80 dBA)",
          source="thesis Fig.6.13", reference=FIG_6_13[_name].dba, unit="dBA", abs_tol=4.0,
          quick=False, departure=LEVEL_DEPARTURE)(lambda name=_name: _levels()[name])
