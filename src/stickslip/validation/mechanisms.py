"""Mechanisms and the M-SPA motors of thesis §7.3 (Fig.7.4-7.8), thrust-axis offset (§3.1.1.4).

Each M-SPA preset against the numbers §7.3 states (within ±20 %; the designs are confidential,
so the presets are built from the tribometer's module with marked assumptions), the
equivalences the mechanisms rest on (a rotary body is the slider of mass J/r²; equal drives on
the 3-DoF platform give pure heave) and the thrust-axis offset's asymmetry: zero when co-located
(the M-SPA's reason to exist, §7.3) and beyond the classical SPA's 10–15 % (Fig.2.12) for an
offset of 1.5 mm on a 10 mm lever, as §3.1.1.4 reports for the tribometer (Fig.3.10, where the
figure itself is not digitised).
"""

from __future__ import annotations

import dataclasses
import functools
from importlib import resources

import numpy as np

from ..compile import compile_motor, discretise
from ..config import load_preset
from ..experiments.batch import steady_speeds
from ..motor import ThrustOffset
from . import check

TOLERANCE = 0.20  # ±20 % on each M-SPA preset's stated numbers (issue acceptance)


@functools.lru_cache(maxsize=None)
def _speeds(name: str) -> tuple[float, float, float, float]:
    """(v+, v−, step+, step−) of a preset's drive and of its reverse [m/s, m]."""
    motor = load_preset(name)
    forward, backward = steady_speeds([motor, motor.with_drive(motor.drive.reversed())])
    return forward.mean_speed, backward.mean_speed, forward.step_size, backward.step_size


def _speed_check(name, figure, direction, reference, text):
    sense = "+" if direction > 0 else "−"

    @check(f"{name.lower()}-speed-{'forward' if direction > 0 else 'backward'}",
           quantity=f"{name} mean speed, direction {sense}1 ({text})",
           source=f"thesis §7.3, {figure}", reference=reference, unit="mm/s",
           rel_tol=TOLERANCE)
    def _():
        v_plus, v_minus, _, _ = _speeds(name)
        return abs(v_plus if direction > 0 else v_minus)


_speed_check("MSPA-linear", "Fig.7.4", 1, 16.9e-3, "10-cm linear stage")
_speed_check("MSPA-linear", "Fig.7.4", -1, 16.3e-3, "10-cm linear stage")
_speed_check("MSPA-rotary", "Fig.7.5", 1, 1.8e-3, "rotary stage, kg payload, tangential")
_speed_check("MSPA-rotary", "Fig.7.5", -1, 1.8e-3, "rotary stage, kg payload, tangential")
_speed_check("MSPA-rotary-infinite", "Fig.7.6", 1, 15e-3, "infinite rotary, tangential")
_speed_check("MSPA-rotary-infinite", "Fig.7.6", -1, 15e-3, "infinite rotary, tangential")


@check("mspa-force-no-load-speed", quantity="MSPA-force no-load output speed (after the gear)",
       source="thesis §7.3.2, Fig.7.7: 80 µm/s", reference=80e-6, unit="µm/s",
       rel_tol=TOLERANCE)
def _():
    return _speeds("MSPA-force")[0] / load_preset("MSPA-force").mechanism.ratio


@check("mspa-force-resolution", quantity="MSPA-force output step (resolution)",
       source="thesis §7.3.2, Fig.7.7: 250 nm", reference=250e-9, unit="nm", rel_tol=TOLERANCE)
def _():
    return _speeds("MSPA-force")[2] / load_preset("MSPA-force").mechanism.ratio


@check("mspa-force-blocked-at-rest", quantity="MSPA-force blocked force at rest, static "
       "friction through the gear N·μs·F_N/(2 - 1/η)",
       source="thesis §7.3.2: 450 N", reference=450.0, unit="N", rel_tol=TOLERANCE)
def _():
    motor = load_preset("MSPA-force")
    static = motor.contact.friction.parameters["static_coefficient"] * motor.contact.normal_force
    return motor.mechanism.blocked_force_at_rest(static)


@check("mspa-force-actuation-force", quantity="MSPA-force actuation force: the output force "
       "η·N·F of the contact's blocked force (load curve, upwards)",
       source="thesis §7.3.2: 100 N (text; Fig.7.7's caption says 40 N)", reference=100.0,
       unit="N", rel_tol=TOLERANCE, quick=False)
def _():
    from ..experiments.loadcurve import load_curve

    motor = load_preset("MSPA-force")
    curve = load_curve(motor)
    return motor.mechanism.output_force_of(curve.blocked_force)


@check("mspa-3dof-resolution", quantity="MSPA-3dof tilt of one step of one motor at its fine "
       "drive (10 V)", source="thesis §7.3.3, Fig.7.8: 'a resolution down to a few µrad' "
       "(read as 1-5 µrad)", reference=3e-6, unit="µrad", abs_tol=2e-6, quick=False)
def _():
    from ..mechanisms.platform import calibrate, load_platform, single_step_tilt

    path = resources.files("stickslip") / "data" / "platforms" / "MSPA-3dof.toml"
    platform = load_platform(path)
    return single_step_tilt(platform, calibrate(platform, 6).forward_step)


@check("mechanism-rotary-equals-slider", quantity="rotary body (J, r, bearing and load torque) "
       "in (θ, ω) against the slider of mass J/r²: largest |r·θ - u| / max |u|",
       source="closed form: kinetic energy ½Jθ̇² = ½(J/r²)u̇², u = rθ", reference=0.0, unit="",
       abs_tol=1e-9)
def _():
    from ..mechanisms import rotary_part
    from ..simulate import run_compiled

    motor = load_preset("MSPA-rotary")
    body = dataclasses.replace(motor.mechanism, bearing_torque=2e-4, bearing_damping=1e-4,
                               load_torque=-3e-3)
    motor = motor.replace(slider=body.driven_slider(), mechanism=body)
    compiled = compile_motor(motor, 3)
    x, _, _ = run_compiled(compiled)
    own = rotary_part(motor)
    matrices = tuple(np.ascontiguousarray(np.stack(p))
                     for p in zip(*[discretise(own, h) for h in compiled.grid.h_values]))
    theta, _, _ = run_compiled(dataclasses.replace(compiled, part=own, matrices=matrices))
    index = compiled.part.state_names.index("moving_displacement")
    return float(np.max(np.abs(body.radius * theta[:, index] - x[:, index]))
                 / np.max(np.abs(x[:, index])))


@check("mechanism-platform-pure-heave", quantity="MSPA-3dof, equal drives on the three "
       "motors: largest |θx|, |θy|", source="symmetry of three motors at 120° (Fig.7.8)",
       reference=0.0, unit="µrad", abs_tol=1e-9)
def _():
    from ..mechanisms.platform import load_platform, simulate_platform

    path = resources.files("stickslip") / "data" / "platforms" / "MSPA-3dof.toml"
    platform = load_platform(path)
    data = simulate_platform(platform, np.ones((3, len(platform.mounts))))
    return float(max(np.max(np.abs(data["theta_x"].values)),
                     np.max(np.abs(data["theta_y"].values))))


def _offset_asymmetry(offset: float) -> float:
    from .asymmetry import speed_asymmetry

    motor = load_preset("SPA-tribometer")
    contact = dataclasses.replace(motor.contact, thrust_offset=ThrustOffset(offset, 10e-3))
    return speed_asymmetry(motor.replace(contact=contact))[2]


@check("thrust-offset-colocated-symmetric", quantity="SPA-tribometer speed asymmetry with the "
       "friction line on the thrust axis (offset 0), less that of the motor without an offset",
       source="§7.3, Fig.7.2: co-location removes the moment (no asymmetry from it)",
       reference=0.0, unit="%", abs_tol=1e-6)
def _():
    from .asymmetry import speed_asymmetry

    return _offset_asymmetry(0.0) - speed_asymmetry(load_preset("SPA-tribometer"))[2]


@check("thrust-offset-tribometer-asymmetry", quantity="SPA-tribometer |speed asymmetry| with "
       "the friction line 1.5 mm off the thrust axis on a 10 mm lever",
       source="§3.1.1.4, Fig.3.10: more important than on classical SPA (Fig.2.12: 10-15 %); "
              "band 15-20 % assumed, the figure not being digitised",
       reference=0.175, unit="%", abs_tol=0.025)
def _():
    return abs(_offset_asymmetry(1.5e-3))


__all__: list[str] = []
