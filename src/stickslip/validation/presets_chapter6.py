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
# What the forces needed (measured on the fits): Table 5.1's 0.72 g moving mass on a soft mount
# (8.2e4 N/m, F_N 2.6 N) met the speeds with forces 0.10 / 0.015 / 0.08 N -- the slider rode the
# mount's resonance, F_b/v0 15 N·s/m against the thesis' 270; F_N 5-10 N alone kept x² at
# 0.13 N and stopped QST; σ0 1e6-3e8 N/m, a Stribeck velocity 1-10 mm/s, σ1 ×0.1-×10 changed
# the forces by < 25 %. The Fig.6.12 bench's moving mass (2.5 g) with F_N 8 N and a stiffer mount
# gives 1.19 / 0.30 / 0.45 N; with it at 0.72 g QST stands still and x² runs backwards.
QST3_FORCE_DEPARTURE = ("QST-3f's force stays near 0.45 N wherever the fit keeps x²'s speed "
                        "within 30 % (x² 1.19 N, QST-2f 0.30 N meet ±50 %); the speeds under "
                        "half each force and the load-curve polish find no set with both")
LEVEL_DEPARTURE = ("the rigid housing (pressure ∝ dF/dt) radiates QST's strong 800 Hz line as "
                   "much as x²'s ringing: QST-2f 82.4, QST-3f 81.1 dBA; one housing mode at "
                   "3.15 kHz (Q 10, an assumption: Fig.6.10 gives no frequency) gives 66.2 / "
                   "76.3 dBA, QST-3f's slip ringing stays loud")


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
    return load_curve(_driven(name), 1).blocked_force


for _name, _label in (("x2", "x²"), ("qst2", "QST-2f"), ("qst3", "QST-3f")):
    check(f"fig6.13-spa-noise-speed-{_name}", quantity=f"SPA-noise no-load speed, {_label} 800 Hz",
          source="thesis Fig.6.13", reference=FIG_6_13[_name].speed, unit="mm/s",
          rel_tol=0.30)(lambda name=_name: _speeds()[name])
    check(f"fig6.13-spa-noise-force-{_name}", quantity=f"SPA-noise blocked force, {_label} 800 Hz",
          source="thesis Fig.6.13", reference=FIG_6_13[_name].force, unit="N", rel_tol=0.50,
          quick=False, departure=QST3_FORCE_DEPARTURE if _name == "qst3" else "")(
              lambda name=_name: _blocked_force(name))

for _name, _label in (("qst2", "QST-2f"), ("qst3", "QST-3f")):
    check(f"fig6.13-spa-noise-level-{_name}",
          quantity=f"SPA-noise sound level at 30 cm, {_label} (x² calibrated to 80 dBA)",
          source="thesis Fig.6.13", reference=FIG_6_13[_name].dba, unit="dBA", abs_tol=4.0,
          quick=False, departure=LEVEL_DEPARTURE)(lambda name=_name: _levels()[name])
