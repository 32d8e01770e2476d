"""Forward/backward speed asymmetry from the sources of thesis §2.2.3.3 (Fig.2.11, Fig.2.12).

Fig.2.12 measures a 10–15 % displacement asymmetry on SPA35XS; the thesis names its possible
sources without separating them. Each source is an option of the motor (symmetric by default);
each check states the parameter value that gives an asymmetry inside that band on the SPA35XS
preset at Fig.2.12's operating point (its 0 V -> 150 V patterns; x² + dead time at 2 kHz,
Fig.5.6's signal; the preset's own drive is Fig.5.6's 43.3 V) and the sense physics gives it:

* amplifier rise/fall asymmetry: ``falling_current_limit`` = 0.7 A against 1 A rising (a 43 %
  slower falling response; Breguet's 2.3 µs/4 µs would be 0.575 A). The forward x² slips on the
  falling edge: slewed more slowly, it gives a weaker kick and a smaller forward step,
  |v+| < |v−|.
* actuator tension/compression asymmetry: ``contraction_force_ratio`` = 0.8 (a 20 % weaker
  force factor below mid-range), the preset's own value. The backward fast phase starts from
  0 V, in the contraction half, so the backward kick is the weaker one: |v+| > |v−|.
* direction-dependent normal force: ``reverse_normal_force`` = 1.08 × the preload (8 %). More
  friction against the slider slipping backwards on the driver (the backward slip phase, and the
  backward creep of the forward stick phase): |v+| > |v−|.

The asymmetry is (|v+| - |v−|) / ((|v+| + |v−|)/2).

Attribution (§2.2.3.3): the actuator source, which the SPA35XS preset carries
(``contraction_force_ratio`` 0.8: +12.8 % at 150 V, with Fig.5.6's 1.4 mm/s identified at 43.3 V).
Fig.2.12's asymmetry shows on the OM displacement (dashed curves) and the text calls it "inherent
to the motor vibratory behaviour", depending "on conception and manufacturing processes"; §8.2
attributes it "to the dynamic behaviour of actuator (section 2.2.3.3)" -- the actuator's, not the
amplifier's (Breguet's 2.3/4 µs electrical response times are 10-20 times shorter than the
SPA35XS amplifier's slew at Fig.2.12's 150 V, C·ΔV/I_lim = 45 µs, and its falling limit would
have to be 30 % lower) nor the friction interface's (which would leave the OM curves symmetric;
the thrust-axis offset that makes the preload depend on the direction is what §3.1.1.4 blames for
the tribometer's asymmetry, "more important than that on classical SPA"). ``fig_2_12_motor()`` is the
preset made symmetric (ratio 1), the base each source is put on alone.
"""

from __future__ import annotations

import dataclasses

from ..config import load_preset
from ..experiments.batch import steady_speeds
from . import check

# Parameter values giving a 10–15 % asymmetry on SPA35XS (found with speed_asymmetry).
FALLING_CURRENT_LIMIT = 0.7  # [A], rising 1 A (SPA35XS preset): -12.2 %
CONTRACTION_FORCE_RATIO = load_preset("SPA35XS").actuator.contraction_force_ratio  # 0.8: +12.8 %
REVERSE_NORMAL_FACTOR = 1.08  # +12.9 %
FIG_2_12_AMPLITUDE = 150.0  # [V], Fig.2.12's 0 V -> 150 V patterns


def fig_2_12_motor(symmetric: bool = True):
    """SPA35XS at Fig.2.12's operating point: its x² drive at the full 150 V; ``symmetric``:
    without the preset's actuator asymmetry (contraction_force_ratio 1)."""
    motor = load_preset("SPA35XS")
    if symmetric:
        motor = motor.replace(actuator=dataclasses.replace(motor.actuator,
                                                           contraction_force_ratio=1.0))
    return motor.with_drive(dataclasses.replace(motor.drive, amplitude=FIG_2_12_AMPLITUDE))


def speed_asymmetry(motor) -> tuple[float, float, float]:
    """(v+, v−, asymmetry): steady speeds of the drive and of its reverse [m/s], and
    (|v+| - |v−|) / mean(|v+|, |v−|)."""
    forward, backward = steady_speeds([motor, motor.with_drive(motor.drive.reversed())])
    v_plus, v_minus = forward.mean_speed, backward.mean_speed
    mean = 0.5 * (abs(v_plus) + abs(v_minus))
    return v_plus, v_minus, (abs(v_plus) - abs(v_minus)) / mean


def asymmetric_motors(motor) -> dict:
    """The motor with each asymmetry source at the value of this module, by source name."""
    return {
        "amplifier": motor.replace(amplifier=dataclasses.replace(
            motor.amplifier, falling_current_limit=FALLING_CURRENT_LIMIT)),
        "actuator": motor.replace(actuator=dataclasses.replace(
            motor.actuator, contraction_force_ratio=CONTRACTION_FORCE_RATIO)),
        "normal force": motor.replace(contact=dataclasses.replace(
            motor.contact,
            reverse_normal_force=REVERSE_NORMAL_FACTOR * motor.contact.normal_force)),
    }


@check("asymmetry-symmetric-spa35xs", quantity="SPA35XS speed asymmetry at 150 V, symmetric motor",
       source="§2.2.3.3: theoretically totally reversible", reference=0.0, unit="%",
       abs_tol=1e-5)
def _():
    return speed_asymmetry(fig_2_12_motor())[2]


def _register(source: str, value: str, sense: str):
    @check(f"asymmetry-{source.replace(' ', '-')}-spa35xs",
           quantity=f"SPA35XS speed asymmetry at 150 V from the {source} ({value}, {sense})",
           source="Fig.2.12: 10-15 %", reference=0.125 if sense == "|v+| > |v-|" else -0.125,
           unit="%", abs_tol=0.025)
    def _():
        return speed_asymmetry(asymmetric_motors(fig_2_12_motor())[source])[2]


_register("amplifier", f"falling_current_limit {FALLING_CURRENT_LIMIT} A", "|v+| < |v-|")
_register("actuator", f"contraction_force_ratio {CONTRACTION_FORCE_RATIO}", "|v+| > |v-|")
_register("normal force", f"reverse_normal_force {REVERSE_NORMAL_FACTOR} F_N", "|v+| > |v-|")

