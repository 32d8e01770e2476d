"""Resonance tracking (§8.4): follow the drift of a two-mode motor's resonances and retune its
two-harmonic drive while it runs.

"Ultrasonic motor are very sensitive to mounting conditions and environment, so second step would
consist in tracking resonance frequency and relative amplitude in real time in order to set the
actuation signal efficiently" (§8.4). The ultrasonic SPA (``ultrasonic``) is driven at f and 2f
with the QST of Eq.6.11 tuned from the two modes' single-tone responses; when a mode drifts
(temperature, preload) a fixed drive no longer gives the 1 : 1/3 displacement pattern with the
sawtooth phase.

The study runs the motor in blocks of drive cycles, each from the state the last one left, while
the first mode's frequency drifts linearly (``drift`` over the run); after each block

* the **fixed** drive keeps the tuning made at the start;
* the **tracked** drive measures the first mode again — the frequency of the largest single-tone
  response within ±``search_span`` of the last one (what a phase-locked loop on the current or a
  vibrometer sweep finds) — drives at it, and retunes C, D, Φ from the tones at f and 2f
  (``ultrasonic.tune_qst``, the measured gains and phases);
* the **undrifted** reference runs the same blocks without drift.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import xarray as xr

from ..errors import ConfigError
from ..motor import Motor
from ..units import real

SEARCH_SPAN = 0.05  # ± share of the frequency searched for the drifted mode
GOLDEN_STEPS = 40
MAX_BLOCKS = 1_000


def with_mode_drift(motor: Motor, drift: float, mode: int = 0) -> Motor:
    """``motor`` with the ``mode``-th retained mode's frequency scaled by (1 + ``drift``)."""
    from ..structure.modal_structure import ModalStructure

    structure = motor.structure
    if not isinstance(structure, ModalStructure):
        raise ConfigError(f"{motor.name}: resonance tracking needs a modal structure (a two-mode "
                          "motor such as US-SPA)")
    drift = real(drift, "drift")
    if not -0.5 < drift < 0.5:
        raise ConfigError(f"drift: {drift:g} is beyond ±50 % of the mode's frequency")
    modes = structure.model.modes
    if not 0 <= mode < len(modes):
        raise ConfigError(f"mode: {mode} is not one of the {len(modes)} modes")
    shifted = dataclasses.replace(modes[mode], frequency=modes[mode].frequency * (1 + drift))
    model = dataclasses.replace(structure.model, modes=modes[:mode] + (shifted,) + modes[mode + 1:])
    return motor.replace(structure=dataclasses.replace(structure, model=model))


def measured_resonance(motor: Motor, around: float, span: float = SEARCH_SPAN) -> float:
    """The frequency [Hz] of the largest contact-point response per volt within ±``span`` of
    ``around`` (golden-section search on the single-tone gain)."""
    from ..ultrasonic import model_tone

    low, high = around * (1 - span), around * (1 + span)
    ratio = (math.sqrt(5) - 1) / 2
    a, b = high - ratio * (high - low), low + ratio * (high - low)
    gain_a, gain_b = model_tone(motor, a).gain, model_tone(motor, b).gain
    for _ in range(GOLDEN_STEPS):
        if gain_a > gain_b:
            high, b, gain_b = b, a, gain_a
            a = high - ratio * (high - low)
            gain_a = model_tone(motor, a).gain
        else:
            low, a, gain_a = a, b, gain_b
            b = low + ratio * (high - low)
            gain_b = model_tone(motor, b).gain
    return 0.5 * (low + high)


STRATEGIES = ("undrifted", "fixed", "tracked")


def tracking_study(motor: Motor, drift: float = 0.02, blocks: int = 10,
                   cycles_per_block: int = 200, mode: int = 0, direction: int = 1) -> xr.Dataset:
    """Speed per block of the three strategies (module docstring) under a linear drift of the
    ``mode``-th mode by ``drift`` over the run. Returns a Dataset over ``block``: the drift,
    each strategy's mean speed [m/s], the tracked drive's frequency [Hz] and weights C, D, Φ."""
    from ..simulate import simulate
    from ..ultrasonic import model_tone, tune_from_model, tune_qst, tuned_motor

    for name, value, top in (("blocks", blocks, MAX_BLOCKS), ("cycles_per_block",
                                                              cycles_per_block, 100_000)):
        if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= top:
            raise ConfigError(f"{name}: an integer in 1..{top}, got {value!r}")
    if direction not in (1, -1):
        raise ConfigError(f"direction: +1 or -1, got {direction!r}")
    with_mode_drift(motor, drift, mode)  # validates the motor, drift and mode
    start_tuning = tune_from_model(motor, direction=direction)
    fixed_drive = tuned_motor(motor, start_tuning).drive
    ramp = drift * (np.arange(blocks) + 0.5) / blocks
    speeds = {name: np.empty(blocks) for name in STRATEGIES}
    frequency = np.empty(blocks)
    weights = np.empty((blocks, 3))
    for strategy in STRATEGIES:
        state, tracked_frequency = None, motor.drive.frequency
        for k in range(blocks):
            plant = with_mode_drift(motor, 0.0 if strategy == "undrifted" else ramp[k], mode)
            if strategy == "tracked":
                tracked_frequency = measured_resonance(plant, tracked_frequency)
                tuning = tune_qst(model_tone(plant, tracked_frequency),
                                  model_tone(plant, 2 * tracked_frequency), direction=direction)
                drive = tuning.signal(tracked_frequency, motor.drive.amplitude)
                frequency[k] = tracked_frequency
                weights[k] = (tuning.first_mode_weight, tuning.second_mode_weight,
                              tuning.harmonic_phase)
            else:
                drive = fixed_drive
            result = simulate(plant.with_drive(drive), cycles_per_block, start=state)
            moving = result.dataset["moving_displacement"].values
            duration = float(result.dataset["time"].values[-1])
            speeds[strategy][k] = (moving[-1] - moving[0]) / duration
            state = result.final_state
    variables = {f"speed_{name}": ("block", speeds[name], {"units": "m/s"}) for name in STRATEGIES}
    variables.update({
        "drift": ("block", ramp, {"long_name": f"relative drift of mode {mode + 1}", "units": "1"}),
        "tracked_frequency": ("block", frequency, {"units": "Hz"}),
        "tracked_C": ("block", weights[:, 0], {"units": "1"}),
        "tracked_D": ("block", weights[:, 1], {"units": "1"}),
        "tracked_phi": ("block", weights[:, 2], {"units": "rad"})})
    dataset = xr.Dataset(variables, coords={"block": np.arange(blocks)})
    late = slice(blocks - max(1, blocks // 3), None)  # the last third: the largest drift
    reference = float(np.mean(speeds["undrifted"][late]))
    dataset.attrs = {"motor": motor.name, "drift": float(drift), "cycles_per_block": cycles_per_block,
                     "fixed_speed_ratio": float(np.mean(speeds["fixed"][late]) / reference),
                     "tracked_speed_ratio": float(np.mean(speeds["tracked"][late]) / reference)}
    return dataset
