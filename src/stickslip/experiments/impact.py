"""Impact mode: what letting the contact open does to a motor (§5.5.2.2, Fig.4.5).

Runs the motor in both directions with its normal degree of freedom and with the normal force
held constant, and reports the separations per period, their delay after the stick-to-slip
transition, and the effect on speed and asymmetry (the thesis expected the pattern-dependent
preload to explain part of the speed asymmetry).
"""

from __future__ import annotations

import dataclasses

from .. import metrics
from ..errors import ConfigError
from ..motor import Motor
from ..simulate import simulate


def with_separation(motor: Motor, enabled: bool) -> Motor:
    """``motor`` with its normal degree of freedom turned on (``enabled``) or off."""
    separation = motor.contact.separation
    if separation is None:
        raise ConfigError(f"{motor.name} has no [contact.separation] parameters")
    contact = dataclasses.replace(motor.contact,
                                  separation=dataclasses.replace(separation, enabled=enabled))
    return motor.replace(contact=contact)


def impact_study(motor: Motor, periods: int = 8) -> dict:
    """Speeds ± and asymmetry with and without contact separation, and the separations."""
    report = {}
    for enabled in (True, False):
        speeds = {}
        for direction in (1, -1):
            candidate = with_separation(motor, enabled)
            if direction < 0:
                candidate = candidate.with_drive(candidate.drive.reversed())
            summary = simulate(candidate, periods=periods).metrics()
            speeds[direction] = summary["mean_speed"]
            if enabled:
                report[f"separations_{direction:+d}"] = {
                    key: summary[key] for key in ("separations_per_period", "delay_after_slip",
                                                  "separated_fraction")}
        key = "with_separation" if enabled else "constant_normal_force"
        report[key] = {"speed_forward": speeds[1], "speed_backward": speeds[-1],
                       "asymmetry": metrics.asymmetry(speeds[1], speeds[-1])}
    return report
