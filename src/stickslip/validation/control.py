"""Checks of the closed loops: positioning to the sensor resolution (§2.2.5), the scanning gain,
the environments of §8.1, the tribotronic layer model and its surrogate (§8.5)."""

from __future__ import annotations

import numpy as np

from . import check

RESOLUTION = 10e-9  # [m] an encoder count of the checks


def _spa35xs():
    from ..config import load_preset

    return load_preset("SPA35XS")


@check("control-positioning-final-error", quantity="SPA35XS closed-loop positioning to 45 µm: "
       "final error", source="§2.2.5: stepping then scanning mode, resolution of the "
       "electronics (sensor count 10 nm)", reference=0.0, unit="nm", abs_tol=RESOLUTION)
def _():
    from ..control import Sensor, position

    return position(_spa35xs(), 45e-6, Sensor(resolution=RESOLUTION)).summary["final_error"]


@check("control-positioning-success-rate", quantity="SPA35XS positioning: share of 40 random "
       "targets (±100 µm) and loads within the sensor resolution", source="closed-loop "
       "positioning acceptance: >= 95 %", reference=1.0, unit="%", abs_tol=0.05, quick=False)
def _():
    from ..control import Sensor, position
    from ..motor import Load

    rng = np.random.default_rng(7)
    motor, sensor, within = _spa35xs(), Sensor(resolution=RESOLUTION), 0
    for _ in range(40):
        load = Load("constant", force=float(rng.uniform(-0.1, 0.1)))
        summary = position(motor, float(rng.uniform(-100e-6, 100e-6)), sensor,
                           load=load).summary
        within += summary["converged"] and abs(summary["final_error"]) <= RESOLUTION
    return within / 40


@check("control-scanning-static-gain", quantity="SPA35XS scanning move of 60 V: displacement "
       "per volt", source="stuck motor's static gain −c·A⁻¹·b (free_stroke/max_voltage for a "
       "free moving mass, Eq.1.6)", reference=40e-6 / 150.0, unit="nm/V", rel_tol=5e-3)
def _():
    from ..control.loop import Plant, Scanning

    plant = Plant(_spa35xs())
    plant.apply(Scanning(60.0, ramp=5e-3, hold=20e-3))
    return plant.position / 60.0


def _environment_speed(name: str) -> float:
    from ..config import load_preset
    from ..control.environments import in_environment
    from ..simulate import simulate

    tribometer = load_preset("SPA-tribometer")
    return simulate(in_environment(tribometer, name), 20).metrics()["mean_speed"]


for _name in ("cold", "hot", "vacuum"):
    def _register(name=_name):
        @check(f"control-environment-{name}-speed-changes",
               quantity=f"SPA-tribometer in the {name} environment: speed / ambient speed",
               source="§8.1, Belly et al. (2011): SPA work cold, hot and in vacuum, speed changes "
                      "(no number given: the check asks that the motor still moves, a ratio in "
                      "(0, 2); the factors are assumptions)",
               reference=1.0, unit="", rel_tol=1.0, quick=False)
        def _():
            return _environment_speed(name) / _environment_speed("ambient")

    _register()


@check("control-tribotronic-fragmentation-period", quantity="3rd-body layer under x²: cycles "
       "between two fragmentations of a full layer", source="Fig.4.16 (LT1): the drop just "
       "before 3e5 cycles (the layer model's damage rate)", reference=2.9e5, unit="",
       rel_tol=1e-6)
def _():
    from ..control.tribotronic import LayerModel, LayerState, advance

    model, state, cycles = LayerModel(), LayerState(coverage=1.0), 0.0
    while state.fragmentations == 0:
        state = advance(state, model, "sharp", 1e3, 0.0, 1.0)
        cycles += 1e3
    # Bisection inside the last block: find the fragmentation cycle exactly.
    low, high = cycles - 1e3, cycles
    for _ in range(40):
        middle = 0.5 * (low + high)
        fragmented = advance(LayerState(coverage=1.0), model, "sharp", middle, 0.0,
                             1.0).fragmentations
        low, high = (low, middle) if fragmented else (middle, high)
    return high


@check("control-tribotronic-surrogate-error", quantity="tribometer x² speed surrogate vs full "
       "simulation at friction factors 0.68 and 0.97: largest relative error",
       source="surrogate verification (monotone cubic through 9 simulated factors)",
       reference=0.0, unit="%", abs_tol=0.01, quick=False)
def _():
    from ..config import load_preset
    from ..control.tribotronic import speed_surrogate, surrogate_error

    tribometer = load_preset("SPA-tribometer")
    surrogate = speed_surrogate(tribometer, "x2")
    return float(np.max(np.abs(surrogate_error(tribometer, surrogate, [0.68, 0.97]))))
