"""The signal optimiser rerun on the Fig.6.13 motor (SPA-noise at 800 Hz, x² calibrated to 80 dBA).

Issue 9's acceptance: on the chapter-6 motor the optimiser's QST-3f reference point moves forward
at Fig.6.13's speed (on SPA35XS at 150 V it runs backwards, −10 mm/s), so its speed/noise front
is measured against a QST-3f that drives the way the thesis measured it.
"""

from __future__ import annotations

from functools import cache

from ..config import load_preset
from ..experiments.compare import THESIS_FIG_6_13
from ..experiments.optimise import optimise_signals
from . import check

FIG_6_13_QST3 = THESIS_FIG_6_13[2]
FREQUENCY = 800.0  # Fig.6.9


@cache
def _optimised():
    # a small NSGA-II run: the references (x², QST-2f, QST-3f) are evaluated whatever the budget
    return optimise_signals(load_preset("SPA-noise"), budget=4, population=4, seed=3,
                            frequency=FREQUENCY, periods=3, workers=1, progress=False,
                            calibration="80dBA:x2@800Hz")


@check("fig6.13-optimiser-qst3-forward-speed",
       quantity="signal optimiser on SPA-noise: QST-3f reference speed, 800 Hz",
       source="thesis Fig.6.13 (QST-3f 7.5 mm/s forward)", reference=FIG_6_13_QST3.speed,
       unit="mm/s", rel_tol=0.30, quick=False)
def _():
    return _optimised().references["qst3"].result["speed"]
