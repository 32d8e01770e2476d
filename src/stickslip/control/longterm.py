"""Long-term tests under an elastic load (§8.2, Fig.8.1-8.5): speed and force per direction over
the operating cycles.

The harsh-environment bench of Fig.8.1 monitors the mean speed and, through two springs and a
load cell, the thrust in hanging mode (Fig.2.13) all along a long test. The model's test: at each
checkpoint of the cycles the 3rd-body layer's coverage (``tribotronic.LayerModel``, the signal's
formation rate) scales the friction coefficients, and the hanging-mode load curve of each
direction (``experiments.loadcurve``) gives its no-load speed and blocked force. Asymmetry
sources are the motor's: the thrust-axis offset (``[contact.thrust_offset]``, §3.1.1.4, §8.2:
"attributed to the momentum between the friction contact point and the APA thrust axis"), the
amplifier's rise/fall asymmetry, the actuator's tension/compression asymmetry, a
direction-dependent preload (``[contact] reverse_normal_force``, a direction-dependent μ·F_N as a
worn track gives).

Speeds and forces are signed on the axis: forward positive, backward negative (Fig.8.2-8.3).
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from ..errors import ConfigError
from ..motor import Motor
from ..units import positive
from .tribotronic import LayerModel, LayerState, with_friction_factor, advance

MAX_CHECKPOINTS = 200


def long_term_test(motor: Motor, cycles: float = 1e6, checkpoints: int = 6, role: str = "sharp",
                   model: LayerModel | None = None, spring_stiffness: float | None = None,
                   layer: bool = True) -> xr.Dataset:
    """Speed and force of both directions at ``checkpoints`` cycles from 0 to ``cycles``.

    ``role``: the signal's class for the layer model ("sharp": the motor's x², "smooth");
    ``layer`` False keeps the friction as the motor file gives it (no running-in).
    Returns a Dataset over ``cycles`` with ``speed_forward``, ``speed_backward`` [m/s],
    ``force_forward``, ``force_backward`` [N] (signed on the axis), ``coverage`` and the
    asymmetries |backward|/forward of speed and force as attributes of the last checkpoint.
    """
    from ..experiments.loadcurve import load_curve

    if not isinstance(motor, Motor):
        raise ConfigError(f"motor: expected a Motor, got {type(motor).__name__}")
    positive(cycles, "cycles")
    if isinstance(checkpoints, bool) or not isinstance(checkpoints, int) \
            or not 1 <= checkpoints <= MAX_CHECKPOINTS:
        raise ConfigError(f"checkpoints: an integer in 1..{MAX_CHECKPOINTS}, got {checkpoints!r}")
    if role not in ("sharp", "smooth"):
        raise ConfigError(f"role: 'sharp' or 'smooth', got {role!r}")
    model = LayerModel() if model is None else model
    at = np.linspace(0.0, cycles, checkpoints) if checkpoints > 1 else np.array([cycles])
    rows, state, previous = [], LayerState(), 0.0
    for c in at:
        state = advance(state, model, role, c - previous, 0.0, 0.0) if c > previous else state
        previous = c
        factor = model.friction_factor(state.coverage) if layer else 1.0
        worn = with_friction_factor(motor, factor) if layer else motor
        forward = load_curve(worn, 1, spring_stiffness)
        backward = load_curve(worn, -1, spring_stiffness)
        rows.append((state.coverage, forward.direction * forward.no_load_speed,
                     backward.direction * backward.no_load_speed,
                     forward.direction * forward.blocked_force,
                     backward.direction * backward.blocked_force))
    coverage, v_forward, v_backward, f_forward, f_backward = (np.array(c) for c in zip(*rows))
    dataset = xr.Dataset(
        {"coverage": ("cycles", coverage, {"long_name": "3rd-body layer coverage", "units": "1"}),
         "speed_forward": ("cycles", v_forward, {"units": "m/s"}),
         "speed_backward": ("cycles", v_backward, {"units": "m/s"}),
         "force_forward": ("cycles", f_forward, {"units": "N"}),
         "force_backward": ("cycles", f_backward, {"units": "N"})},
        coords={"cycles": ("cycles", at, {"long_name": "operating cycles", "units": "1"})})
    dataset.attrs = {"motor": motor.name,
                     "speed_asymmetry": float(abs(v_backward[-1]) / abs(v_forward[-1])),
                     "force_asymmetry": float(abs(f_backward[-1]) / abs(f_forward[-1]))}
    return dataset
