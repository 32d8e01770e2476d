"""Design helpers and milestones against the thesis: hinge of §3.1.1.2 (Eq.3.1-3.5), springs in
series, dovetail (Eq.3.6), pin sizing (Table 3.2), and the lumped sizing of Fig.3.3 / Fig.3.8
through the design search's own evaluation, the sliding of the lifetime milestone (§3.3).

Where §3.1.1.2's printed numbers do not follow from its own equations and inputs, the check
keeps the thesis' number and tolerance and declares the departure with the arithmetic.
"""

from __future__ import annotations

import functools
import math

from ..design import mechanics as mech
from ..design.milestones import pin_size
from . import check

# §3.1.1.2: e = 200 µm, r = 10·e = 2 mm, b = 10 mm, Ti-6Al-4V; the APA60S is 1.8e6 N/m.
THICKNESS, RADIUS, WIDTH = 200e-6, 2e-3, 10e-3
APA60S_STIFFNESS = 1.8e6  # [N/m] §3.1.1.2
FEM_HINGE_STIFFNESS = 3.7e6  # [N/m] Fig.3.5
PRINTED_TENSION_STIFFNESS = 1.3e7  # [N/m] Eq.3.5 as printed
OM_ARM, WEAR = 45e-3, 100e-6  # [m] §3.1.1.2: OM length, anticipated wear


@check("eq3.4-hinge-angular-stroke", quantity="circular-notch hinge α_lim at r = 10e (Eq.3.4)",
       source="thesis §3.1.1.2 (0.19°)", reference=math.radians(0.19), unit="rad",
       rel_tol=0.05,
       departure="Eq.3.4 = M_lim/K_αM = 3π(σ_lim/S)√r/(4E√e) gives 0.147°·√(r/e) with "
                 "σ_lim = 240 MPa, S = 2, E = 110 GPa, i.e. 0.47° at r = 10e; the printed "
                 "constant 5.9e-2° is 2.5× lower (no printed input reproduces it); the design "
                 "keeps the wear angle 0.13° below either")
def _():
    return mech.angular_stroke(THICKNESS, RADIUS)


@check("eq3.5-hinge-tension-stiffness", quantity="hinge K_T-C = 0.353·E·b·√(e/r) (Eq.3.5)",
       source="thesis §3.1.1.2 (1.3e7 N/m)", reference=PRINTED_TENSION_STIFFNESS, unit="N/m",
       rel_tol=0.1,
       departure="with E = 110 GPa (Ti-6Al-4V), b = 10 mm, r = 10e Eq.3.5 gives 1.23e8 N/m, 10× "
                 "the printed 1.3e7; the printed E = 1.1e9 N/m² gives 1.23e6 N/m, below the "
                 "APA60S (contradicting the text); 1.3e7 follows from E·b = 1.2e8 N/m only")
def _():
    return mech.tension_stiffness(WIDTH, THICKNESS, RADIUS)


@check("s3.1.1.2-series-stiffness-analytic", quantity="APA60S in series with the hinge's "
       "printed K_T-C (footnote 2)", source="thesis §3.1.1.2 (1.5e6 N/m)", reference=1.5e6,
       unit="N/m", rel_tol=0.06)
def _():
    return mech.series_stiffness(APA60S_STIFFNESS, PRINTED_TENSION_STIFFNESS)


@check("s3.1.1.2-series-stiffness-fem", quantity="APA60S in series with the FEM-corrected "
       "hinge 3.7e6 N/m (footnote 2)", source="thesis §3.1.1.2, Fig.3.5 (1.2e6 N/m)",
       reference=1.2e6, unit="N/m", rel_tol=0.02)
def _():
    return mech.series_stiffness(APA60S_STIFFNESS, FEM_HINGE_STIFFNESS)


@check("s3.1.1.2-wear-angle", quantity="hinge rotation for 100 µm of wear at 45 mm",
       source="thesis §3.1.1.2 (0.13°)", reference=math.radians(0.13), unit="rad",
       rel_tol=0.03)
def _():
    return mech.wear_angle(WEAR, OM_ARM)


@check("s3.1.1.2-hinge-vertical-stiffness", quantity="hinge stiffness at the contact, "
       "K_αM/L² (Eq.3.3, L = 45 mm)", source="thesis §3.1.1.2 (1.0 kN/m)", reference=1.0e3,
       unit="N/m", rel_tol=0.2,
       departure="Eq.3.3 with E = 110 GPa, b = 10 mm, e = 0.2 mm, r = 2 mm gives K_αM = 0.98 "
                 "N·m/rad, 486 N/m at the 45 mm arm (273 N/m at 60 mm): the printed 1.0 kN/m is "
                 "2.1× stiffer; the thesis does not give the arm it used (31 mm would match)")
def _():
    return mech.vertical_stiffness(mech.bending_stiffness(WIDTH, THICKNESS, RADIUS), OM_ARM)


@check("eq3.6-dovetail-angle", quantity="air-bearing dovetail angle (Eq.3.6: 30 N thrust, 5 N "
       "preload, 36 g MM)", source="thesis §3.1.1.2, Fig.3.7 (65°)", reference=math.radians(65),
       unit="rad", abs_tol=math.radians(1.0))
def _():
    return mech.dovetail_angle(5.0, 36e-3)


@check("s7.2-pin-sizing-table3.2", quantity="cylinder pin radius sized for the Table 3.2 max Hertz "
       "pressure (8.8 MPa, 5 N, 10 mm long)", source="thesis Table 3.2 (R30 mm)",
       reference=30e-3, unit="m", rel_tol=0.03)
def _():
    return pin_size(5.0, pressure=8.8e6).radius


@functools.lru_cache(maxsize=None)
def _sizing_speed(oscillating_mass: float, moving_mass: float) -> float:
    from ..design.catalogue import load_catalogue
    from ..design.search import Settings, evaluate_case
    from ..design.spec import spec_from_dict

    spec = spec_from_dict({"name": "tribometer", "targets": {"speed": "20 mm/s"},
                           "supply": {"voltage": ["-20 V", "150 V"], "current_limit": "1 A"},
                           "mounting": {"stiffness": "3.7e6 N/m"}})
    catalogue = load_catalogue()
    case = {"actuator": "APA60S", "oscillating_mass": oscillating_mass,
            "moving_mass": moving_mass, "normal_force": 5.0, "signal": "x2",
            "frequency": 1000.0, "dead_fraction": 3.0}
    result = evaluate_case(Settings(spec, tuple(catalogue.values())), case)
    return result["forward_speed"]


@check("fig3.3-design-speed", quantity="design evaluation of APA60S, OM 10 g, MM 40 g, x² 1 kHz "
       "+ 3 ms, 5 N", source="thesis §3.1.1.1, Fig.3.3 (≈ 15 mm/s)", reference=15e-3,
       unit="mm/s", rel_tol=0.15, quick=False)
def _():
    return _sizing_speed(10e-3, 40e-3)


@check("fig3.8-design-speed", quantity="design evaluation of APA60S, OM 12 g, MM 36 g, x² 1 kHz "
       "+ 3 ms, 5 N", source="thesis §3.1.1.3, Fig.3.8 (20 mm/s)", reference=20e-3,
       unit="mm/s", rel_tol=0.10, quick=False)
def _():
    return _sizing_speed(12e-3, 36e-3)


@check("s3.3-lifetime-sliding", quantity="pin sliding of the lifetime milestone over 1e6 "
       "operating cycles (ideal stick-slip, no stroke given: the 2 mm cycle)",
       source="thesis §3.3 notes 11-12 (1e6 cycles are 2 km of equivalent sliding)",
       reference=2e3, unit="m", rel_tol=1e-9)
def _():
    from ..design import milestones as ms
    from ..design.spec import spec_from_dict

    spec = spec_from_dict({"name": "lifetime", "targets": {"speed": "20 mm/s",
                                                           "normal_force": "5 N",
                                                           "lifetime": 1e6},
                           "supply": {"voltage": "150 V", "current_limit": "1 A"}})
    return ms.pin_wear(5.0, spec.lifetime, ms.cycle_path(spec)).sliding_distance
