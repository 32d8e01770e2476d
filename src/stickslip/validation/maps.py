"""The speed map's steady state (continuation along the voltages) against long brute-force runs."""

from __future__ import annotations

import numpy as np

from ..config import load_preset
from ..experiments.speedmap import drive_at
from ..experiments.steady import brute_force_step, steady_continuation
from . import Measured, check

BRUTE_FORCE_PERIODS = 60  # 60 decay times of the slowest stuck mode at 1.5 kHz (0.97 patterns)
FREQUENCY = 1500.0  # [Hz] a row of the map between the thesis' 500 Hz and the 2.3 kHz mode
VOLTAGES = (40.0, 60.0, 150.0)


@check("map-continuation-vs-brute-force", quantity="SPA35XS speed-map row at 1.5 kHz, "
       "40/60/150 V: largest |continuation step / 60-pattern brute-force step − 1|",
       source="the motor's own long runs (issue: steady state verified against brute force "
       "to 0.1 %)", reference=0.0, unit="", abs_tol=1e-3)
def _():
    motor = load_preset("SPA35XS")
    points = [drive_at(motor, FREQUENCY, v, 1) for v in VOLTAGES]
    walk = steady_continuation(points)
    reference = np.array([brute_force_step(p, BRUTE_FORCE_PERIODS) for p in points])
    steps = np.array([r.step_size for r in walk])
    return Measured(float(np.max(np.abs(steps / reference - 1))),
                    detail=f"{sum(r.periods for r in walk)} patterns for the row by "
                           f"continuation, {BRUTE_FORCE_PERIODS * len(points)} by brute force")
