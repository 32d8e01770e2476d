"""Periodic steady state by shooting and streamed long runs, against brute force."""

from __future__ import annotations

import dataclasses

from ..config import load_preset
from ..experiments.speedmap import drive_at
from ..experiments.steady import brute_force_step, periodic_orbit
from ..simulate import simulate
from ..streaming import stream
from . import Measured, check

BRUTE_FORCE_PERIODS = 200


@check("steady-shooting-vs-brute-force", quantity="SPA35XS steady step per pattern: Newton "
       "shooting over 200 brute-force patterns − 1", source="the motor's own long run (issue: "
       "steady state verified against brute force to 0.1 %)", reference=0.0, unit="",
       abs_tol=1e-3)
def _():
    motor = load_preset("SPA35XS")
    orbit = periodic_orbit(motor)
    reference = brute_force_step(motor, BRUTE_FORCE_PERIODS)
    return Measured(orbit.step_size / reference - 1,
                    detail=f"{orbit.patterns} patterns for shooting, "
                           f"{BRUTE_FORCE_PERIODS} for brute force")


@check("steady-direction-symmetry", quantity="SPA35XS at 400 Hz, 120 V: (v+ + v−)/v+ of the "
       "periodic orbits, the preset made symmetric", source="symmetry: a motor without direction "
       "asymmetry (§2.2.3.3; the preset's Fig.2.12 actuator ratio set to 1)", reference=0.0,
       unit="", abs_tol=1e-6)
def _():
    preset = load_preset("SPA35XS")
    motor = preset.replace(actuator=dataclasses.replace(preset.actuator,
                                                        contraction_force_ratio=1.0))
    forward = periodic_orbit(drive_at(motor, 400.0, 120.0, 1)).mean_speed
    backward = periodic_orbit(drive_at(motor, 400.0, 120.0, -1)).mean_speed
    return (forward + backward) / forward


@check("streamed-run-vs-recorded", quantity="SPA35XS 30 patterns streamed in chunks of 7: "
       "mean speed over the recorded run's − 1", source="the same run kept whole "
       "(chained RunState continuations)", reference=0.0, unit="", abs_tol=1e-9)
def _():
    motor = load_preset("SPA35XS")
    recorded = simulate(motor, 30).metrics()["mean_speed"]
    streamed = stream(motor, 30, "none", periods_per_chunk=7).metrics()["mean_speed"]
    return streamed / recorded - 1
