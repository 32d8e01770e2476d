"""Checks of parameter identification: known parameters recovered, a closed form, identifiability.

Targets are synthesised from the SPA35XS preset (Table 5.1, §5.3.1), the fit starts from the
parameters perturbed by a factor 2; the Dahl pair is the model's own product μ·F_N.
"""

from __future__ import annotations

import functools

from . import check

TRUE_GROUND_STIFFNESS = 7.4e5  # [N/m] the SPA35XS preset's K_ground
TRUE_ACTUATOR_STIFFNESS = 4.9e5  # [N/m] §5.3.1 footnote 3
FAST = {"method": "multistart", "samples": 8, "starts": 1, "sensitivity": False}


@functools.lru_cache(maxsize=1)
def _recovery():
    """Fit K_ground and the actuator stiffness of SPA35XS to its own stuck-mode frequencies and
    BVD resonance, starting from twice the true values."""
    from ..config import load_preset
    from ..identify import FreeParameter, Target, identify, model, paths

    motor = load_preset("SPA35XS")
    kinds = (Target("free_oscillation", 1.0), Target("resonance", 1.0, mode=2),
             Target("resonance_admittance", 1.0))
    targets = [Target(t.kind, float(v[0]), mode=t.mode, label=t.kind)
               for t, v in zip(kinds, model.evaluate(motor, kinds))]
    start = paths.with_values(motor, {"structure.ground_stiffness": 2 * TRUE_GROUND_STIFFNESS,
                                      "actuator.stiffness": 2 * TRUE_ACTUATOR_STIFFNESS})
    free = [FreeParameter("structure.ground_stiffness", 1e5, 3e6),
            FreeParameter("actuator.stiffness", 1e5, 2e6)]
    return identify(start, targets, free, **FAST)


@check("identify-recovery-ground-stiffness", quantity="SPA35XS K_ground recovered from its "
       "stuck modes and BVD f_r (start ×2)", source="closed loop: targets synthesised from the "
       "preset", reference=TRUE_GROUND_STIFFNESS, unit="N/m", rel_tol=0.02)
def _():
    return _recovery().values["structure.ground_stiffness"]


@check("identify-recovery-actuator-stiffness", quantity="SPA35XS actuator stiffness recovered "
       "from its stuck modes and BVD f_r (start ×2)", source="closed loop: §5.3.1 footnote 3 "
       "value", reference=TRUE_ACTUATOR_STIFFNESS, unit="N/m", rel_tol=0.02)
def _():
    return _recovery().values["actuator.stiffness"]


@check("identify-bvd-capacitance",
       quantity="C0 fitted to f_a = 3 kHz against C_m/((f_a/f_r)²−1)",
       source="thesis Eq.1.10 (lossless BVD)", reference=1.0, unit="-", rel_tol=1e-4)
def _():
    from ..config import load_preset
    from ..electrical import bvd_from_motor
    from ..identify import FreeParameter, Target, identify, paths

    motor = paths.with_values(load_preset("SPA35XS"), {"actuator.damping": 0.0})
    fit = identify(motor, [Target("antiresonance", 3000.0)],
                   [FreeParameter("actuator.capacitance", 1e-8, 1e-5)], **FAST)
    bvd = bvd_from_motor(motor)
    closed = bvd.motional_capacitance / ((3000.0 / bvd.resonance_frequency) ** 2 - 1)
    return fit.values["actuator.capacitance"] / closed


@check("identify-product-not-separable", quantity="|correlation| of F_N and μ under Dahl "
       "friction (only μ·F_N enters)", source="model structure: Dahl (1968) with F_c = μ·F_N",
       reference=1.0, unit="-", abs_tol=0.05)
def _():
    from ..config import load_preset
    from ..friction import FrictionLaw
    from ..identify import FreeParameter, Target, identify, model, paths
    from ..motor import Contact

    base = load_preset("SPA35XS")
    dahl = base.replace(contact=Contact(5.0, FrictionLaw.create("dahl", sigma0=8e7,
                                                                dynamic_coefficient=0.3)))
    kinds = (Target("speed", 1.0), Target("speed", 1.0, frequency=1000.0))
    targets = [Target("speed", float(v[0]), frequency=t.frequency)
               for t, v in zip(kinds, model.evaluate(dahl, kinds))]
    free = [FreeParameter("contact.normal_force", 1.0, 20.0, log=True),
            FreeParameter("contact.friction.dynamic_coefficient", 0.05, 1.0, log=True)]
    fit = identify(paths.with_values(dahl, {"contact.normal_force": 2.5}), targets, free, **FAST)
    return abs(float(fit.correlation[0, 1]))
