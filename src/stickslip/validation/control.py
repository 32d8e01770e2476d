"""Checks of the closed loops: positioning to the sensor resolution (§2.2.5), the scanning gain,
the environments of §8.1, the tribotronic layer model and its surrogate (§8.5)."""

from __future__ import annotations

import functools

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
       "free moving mass, Eq.1.6)",
       reference=_spa35xs().actuator.free_stroke / _spa35xs().actuator.max_voltage,
       unit="nm/V", rel_tol=5e-3)
def _():
    from ..control.loop import Plant, Scanning

    plant = Plant(_spa35xs())
    plant.apply(Scanning(60.0, ramp=5e-3, hold=20e-3))
    return plant.position / 60.0


@functools.lru_cache(maxsize=None)  # the ambient speed serves each environment's check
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


# -- long-term asymmetry (§8.2) ----------------------------------------------------------------
BENCH_PRELOAD = 50.0  # [N] assumption, see fig_8_bench
BENCH_OFFSET = 2e-3  # [m] on a 10 mm arm, assumption, see fig_8_bench


def fig_8_bench(offset: float = BENCH_OFFSET):
    """The harsh-environment bench of Fig.8.1 as the model sees it: the tribometer (the bench is
    its upgrade, §8.1) with a preload of BENCH_PRELOAD (assumption: the bench's preload is not
    given; 4-7 N of thrust need μs·F_N above 7 N, and the model's blocked force on this bench is
    0.14 of μs·F_N (2.87 N of 20 N; 0.19 without the offset), so 50 N puts its speeds at
    Fig.8.2's) and the friction line ``offset``
    off the thrust axis on a 10 mm arm (§3.1.1.4, §8.2; 2 mm: assumption sized to Fig.8.2's
    speed ratio 10/7)."""
    import dataclasses

    from ..config import load_preset
    from ..motor import ThrustOffset

    tribometer = load_preset("SPA-tribometer")
    contact = dataclasses.replace(
        tribometer.contact, normal_force=BENCH_PRELOAD,
        thrust_offset=ThrustOffset(offset, 10e-3) if offset else None)
    return tribometer.replace(contact=contact, name="Fig.8.1 bench (tribometer, 50 N)")


@functools.lru_cache(maxsize=None)  # one long-term test serves its four checks
def _long_term(offset: float):
    from ..control.longterm import long_term_test

    return long_term_test(fig_8_bench(offset), checkpoints=2)


_FORCE_DEPARTURE = (
    "the bench's load-curve blocked force is 0.14 of μs·F_N (2.87 N; 3.78 N without the "
    "offset) where the closed form of its x² + dead time drive on a rigid structure "
    "(experiments/coulomb_drive.py: 180 µs slewed drop, 36 g, 50 N) gives 13.7 N = 0.68 "
    "μs·F_N, and the bench reduced to that rigid drive gives 13.3 N: the compliant chain "
    "loses the thrust, not the load-curve method (validation/blocked_force.py). Without the "
    "offset, 3.78 N: a rigid casing 5.54 N, a 10x stiffer actuator 4.95 N, Coulomb friction "
    "3.91 N; the speeds, which the preload and offset were sized to, agree. No preload and "
    "offset meet all four (25-80 N, 1-4 mm): the forward force peaks near 4.0 N at 35 N, where "
    "the speeds are 11.6 / -13.3 mm/s, and the offset makes speed and force asymmetric alike "
    "(1.78 / 1.88 at 35 N, 4 mm) where Fig.8.2/8.3 have 1.43 and 1.75. A minimax fit of the "
    "four (stickslip identify --objective minimax, ±20 % bands) over preload and offset ends at "
    "1.42 (44 N, 2.6 mm: forces -28 %); with the tribometer's casing mass free as well (an "
    "assumption, plausible 2-15 g) it runs to its 2 g bound, where, the oscillating mass and "
    "stroke re-identified on Table 3.1 (21.23 g, 49.86 µm), 57.4 N and 2.33 mm meet all four "
    "within 18.4 % (6.89 / -10.87 mm/s, 3.27 / -5.71 N); freeing the actuator and hinge damping "
    "too runs them to their bounds, Q 2 and 1.5 (worst 0.44). Neither is adopted: values at "
    "their bounds, and the "
    "M-SPA presets built on the tribometer's values move with it (MSPA-force's default spring "
    "no longer resolves its load curve, the 3-DoF platform's calibrated 1 µm step lands at 0.76)")
for _key, _reference, _figure, _kind in (
        ("speed_forward", 7e-3, "Fig.8.2", "speed"), ("speed_backward", -10e-3, "Fig.8.2", "speed"),
        ("force_forward", 4.0, "Fig.8.3", "force"), ("force_backward", -7.0, "Fig.8.3", "force")):
    def _register(key=_key, reference=_reference, figure=_figure, kind=_kind):
        @check(f"control-long-term-{key.replace('_', '-')}",
               quantity=f"Fig.8.1 bench after 1e6 cycles under elastic load: {key.replace('_', ' ')}"
                        " (offset 2 mm)",
               source=f"{figure}: long-term test with the original 1st bodies", reference=reference,
               unit="mm/s" if kind == "speed" else "N", rel_tol=0.20, quick=False,
               departure=_FORCE_DEPARTURE if kind == "force" else "")
        def _():
            return float(_long_term(BENCH_OFFSET)[key].values[-1])

    _register()


@check("control-long-term-colocated-symmetric", quantity="Fig.8.1 bench with the friction line "
       "on the thrust axis: speed asymmetry |v−|/v+ − 1 after 1e6 cycles",
       source="§8.2, Fig.8.4-8.5: the symmetric test (the model is symmetric only without the "
              "offset: with the identical motor, the 1st bodies must have cancelled its effect)",
       reference=0.0, unit="%", abs_tol=0.01, quick=False)
def _():
    return _long_term(0.0).attrs["speed_asymmetry"] - 1.0


# -- resonance tracking (§8.4) -----------------------------------------------------------------
def _tracking(mode: int, drift: float):
    from ..config import load_preset
    from ..control.tracking import tracking_study

    from ..ultrasonic import co_located

    # Without the thrust-axis offset (tests/test_control.py says why).
    return tracking_study(co_located(load_preset("US-SPA")), drift=drift, blocks=6,
                          cycles_per_block=150, mode=mode)


for _mode, _drift in ((0, 0.02), (1, 0.05)):
    def _register(mode=_mode, drift=_drift):
        @check(f"control-tracking-mode{mode + 1}-{int(drift * 100)}pc",
               quantity=f"US-SPA (no thrust offset) with mode {mode + 1} drifting "
                        f"{drift * 100:g} % over the run: tracked drive's speed / undrifted "
                        "speed (last third)",
               source="§8.4: tracking the resonances and amplitude ratio in real time; "
                      "acceptance: within 10 % of the undrifted motor",
               reference=1.0, unit="%", abs_tol=0.10, quick=False)
        def _():
            return _tracking(mode, drift).attrs["tracked_speed_ratio"]

    _register()
