"""Sizing milestones and the consistency check: thesis numbers, refusals naming the milestone."""

import math
from importlib import resources
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from stickslip.contact.hertz import cylinder_on_flat
from stickslip.contact.materials import material
from stickslip.design import milestones as ms
from stickslip.design.catalogue import load_catalogue, select
from stickslip.design.spec import load_spec, spec_from_dict
from stickslip.electrical import max_frequency_at_full_voltage
from stickslip.errors import SpecificationError
from stickslip.signals import make_signal

SPECS = resources.files("stickslip") / "data" / "specs"
SUPPLY = {"voltage": "150 V", "current_limit": "1 A"}
WEAK = (Path(__file__).parent / "data" / "weak-catalogue.toml").read_text()


def spec(**targets):
    return spec_from_dict({"name": "s", "targets": {"speed": "5 mm/s", **targets},
                           "supply": SUPPLY})


def test_tribometer_spec_is_consistent_for_the_5x5x20_actuators():
    tribometer = load_spec(SPECS / "tribometer.toml")
    catalogue = select(load_catalogue(), ceramic=tribometer.ceramic)
    result = ms.check_consistency(tribometer, catalogue)
    assert "APA60S" in result.viable
    # §3.1.1.1: 20 mm/s at 1 kHz is a 20 µm step, a quarter of the APA60S stroke.
    speed = next(m for m in result.table["APA60S"] if m.key == "speed")
    assert speed.limit == pytest.approx(80e-6 * 7500)


def test_force_beyond_the_catalogue_is_refused_naming_the_force_milestone(tmp_path):
    path = tmp_path / "weak.toml"
    path.write_text(WEAK)
    with pytest.raises(SpecificationError, match=r"milestone 'force'") as error:
        ms.check_consistency(spec(force="2 N"), load_catalogue(path))
    assert "\n" not in str(error.value)
    # The same actuator carries 0.1 N: the force milestone is what refused it.
    assert ms.check_consistency(spec(force="0.1 N"), load_catalogue(path)).consistent


def test_speed_beyond_stroke_times_resonance_is_refused():
    fastest = max(ms.speed_limit(a) for a in load_catalogue().values())
    with pytest.raises(SpecificationError, match=r"milestone 'speed'"):
        ms.check_consistency(spec(speed=f"{fastest * 1.5} m/s", force="0.1 N"),
                             load_catalogue())


def test_frequency_beyond_the_supply_is_refused():
    weak_supply = spec_from_dict({"name": "s", "targets": {"speed": "5 mm/s",
                                                           "frequency": "2 kHz", "force": "0.5 N"},
                                  "supply": {"voltage": "150 V", "current_limit": "10 mA"}})
    with pytest.raises(SpecificationError, match=r"milestone 'supply'"):
        ms.check_consistency(weak_supply, load_catalogue())


def test_supply_frequency_reuses_the_electrical_bound():
    """x² with a dead time: the smooth rise bounds f to I/(2CΔV) (Eq.1.4), the drop must fit in
    the dead time (footnote of Eq.1.11)."""
    c, i, v = 1.2e-6, 1.0, 150.0
    smooth = i / (2 * c * v)
    assert ms.supply_frequency("x2", c, i, v, 1.0) == pytest.approx(smooth, rel=1e-6)
    slew = c * v / i
    assert ms.supply_frequency("x2", c, i, v, 0.2) == pytest.approx(0.2 / slew, rel=1e-9)
    probe = make_signal("qst3", frequency=1e3, amplitude=v)
    assert ms.supply_frequency("qst3", c, i, v, 0.0) == pytest.approx(
        max_frequency_at_full_voltage(probe, c, i))


def test_noise_priority_needs_a_stiffer_actuator_and_halves_the_force():
    quiet = load_spec(SPECS / "quiet.toml")
    result = ms.consistency(quiet, load_catalogue())
    by_name = {n: {m.key: m for m in rows} for n, rows in result.table.items()}
    # QST-3f puts energy up to 3 f (§7.2): the soft APA30µXS (2 kHz) fails at 3 × 720 Hz...
    assert not by_name["APA30uXS"]["frequency"].passed
    loud = spec_from_dict({**{"name": "loud"}, "targets": {"speed": "5 mm/s", "force": "0.5 N",
                                                           "frequency": "800 Hz"},
                           "supply": SUPPLY})
    # ... which passes the same frequency milestone with x².
    assert next(m for m in ms.actuator_milestones(loud, load_catalogue()["APA30uXS"])
                if m.key == "frequency").passed
    # Fig.6.13: QST-3f gives half the x² force, so the noise spec needs twice the preload.
    assert ms.preload(quiet) == pytest.approx(2 * ms.preload(
        spec_from_dict({"targets": {"speed": "5 mm/s", "force": "0.5 N"}, "supply": SUPPLY})))


def test_preload_from_the_force_target_and_payload():
    assert ms.preload(spec(force="2 N")) == pytest.approx(0.9 * 2 / 0.5)  # F_N = F/μ, μ = 0.5
    uphill = spec_from_dict({"targets": {"speed": "5 mm/s", "force": "1 N",
                                         "payload": {"mass": "100 g", "angle": "90 deg"}},
                             "supply": SUPPLY})
    assert ms.required_force(uphill) == pytest.approx(0.9 + 0.1 * 9.80665)


def test_threshold_voltage_scales_with_friction():
    apa = load_catalogue()["APA35XS"]
    assert ms.threshold_voltage(apa, 5.0) == pytest.approx(150 * 0.5 * 5 / apa.blocked_force)
    assert ms.threshold_voltage(apa, 10.0) == pytest.approx(2 * ms.threshold_voltage(apa, 5.0))


def test_pin_sized_for_table_3_2():
    """R30 × 10 mm at 5 N gives 8.8 MPa max (Table 3.2); sizing for 8.8 MPa returns 30 mm."""
    pin = ms.pin_size(5.0, pressure=8.8e6)
    assert pin.radius == pytest.approx(30e-3, rel=0.01)
    direct = cylinder_on_flat(30e-3, 10e-3, 5.0, material("ti6al4v"), material("composite"))
    assert direct.max_pressure == pytest.approx(8.8e6, rel=0.01)
    assert "Ti-6Al-4V" in pin.pin_material  # §4.2: the coated Ti on the always-sliding pin


@given(st.floats(0.1, 100.0))
@settings(max_examples=25, deadline=None)
def test_pin_reaches_the_target_pressure(normal_force):
    assert ms.pin_size(normal_force).max_pressure == pytest.approx(ms.CONTACT_PRESSURE, rel=1e-9)


def test_amplification_window():
    catalogue = load_catalogue()
    assert ms.amplification(catalogue["APA60S"]).passed
    assert not ms.amplification(catalogue["US-SPA"]).passed  # not amplified


def test_slip_resonance_in_series_with_the_mounting():
    k = 1.8e6 * 3.7e6 / (1.8e6 + 3.7e6)
    assert ms.slip_resonance(1.8e6, 12e-3, 3.7e6) == pytest.approx(
        math.sqrt(k / 12e-3) / (2 * math.pi))


@given(st.floats(1e-4, 10.0), st.floats(1.01, 10.0))
@settings(max_examples=40, deadline=None)
def test_speed_margin_falls_as_the_target_rises(speed, factor):
    apa = load_catalogue()["APA60S"]
    low = ms.speed(spec(speed=f"{speed} m/s"), apa)
    high = ms.speed(spec(speed=f"{speed * factor} m/s"), apa)
    assert high.margin < low.margin
    assert low.passed == (0.9 * speed <= ms.speed_limit(apa))


@given(st.floats(1.01, 100.0))
@settings(max_examples=20, deadline=None)
def test_any_force_beyond_every_blocked_force_is_refused_as_force(factor):
    catalogue = load_catalogue()
    strongest = max(a.blocked_force for a in catalogue.values())
    target = f"{factor * strongest / 0.9} N"  # its lower tolerance bound above every actuator
    with pytest.raises(SpecificationError, match=r"milestone 'force'"):
        ms.check_consistency(spec(force=target), catalogue)


def test_lifetime_wear_depth_follows_archard_and_the_shallow_flat_closed_form():
    """V = k·F_N·s with s = cycles × 2·stroke (ideal stick-slip: the pin slides by the travel,
    §4.3.1); a shallow flat on a cylinder holds V = L·(4/3)·√(2R)·h^(3/2)."""
    from stickslip.contact.materials import wear_rate

    asked = spec(normal_force="5 N", stroke="20 mm", lifetime="1e6")
    milestone = ms.lifetime(asked)
    wear = ms.pin_wear(5.0, 1e6, 2 * 20e-3)
    k = wear_rate("ti6al4v", "composite").specific_wear_rate  # §4.2 pair, an assumption
    assert wear.sliding_distance == pytest.approx(1e6 * 40e-3)
    assert wear.volume == pytest.approx(k * 5.0 * 40e3)
    pin = ms.pin_size(5.0)
    closed = (wear.volume / (pin.length * 4 / 3 * math.sqrt(2 * pin.radius))) ** (2 / 3)
    assert wear.depth == pytest.approx(closed, rel=0.01)
    assert milestone.value == pytest.approx(wear.depth)
    assert milestone.limit == ms.ALLOWABLE_WEAR_DEPTH == 100e-6  # §3.1.1.2
    assert milestone.passed == (wear.depth <= 100e-6)
    # Without a stroke the cycle is the thesis' 2 mm operating cycle (§3.3 note 11).
    assert ms.cycle_path(spec(normal_force="5 N", lifetime="1e6")) == pytest.approx(2e-3)


def test_lifetime_beyond_the_wear_allowance_is_refused_naming_the_lifetime_milestone():
    catalogue = load_catalogue()
    # Depth grows as (cycles)^(2/3): the cycles that wear exactly 100 µm, then ten times more.
    ok = spec(normal_force="5 N", stroke="20 mm", lifetime="1e6")
    depth = ms.lifetime(ok).value
    limit_cycles = 1e6 * (100e-6 / depth) ** 1.5
    assert ms.lifetime(spec(normal_force="5 N", stroke="20 mm",
                            lifetime=f"{0.9 * limit_cycles}")).passed
    worn = spec(normal_force="5 N", stroke="20 mm", lifetime=f"{10 * limit_cycles}")
    assert not ms.lifetime(worn).passed
    with pytest.raises(SpecificationError, match="milestone 'lifetime'"):
        ms.check_consistency(worn, catalogue)


def test_stroke_milestone_sizes_the_guidance_and_refuses_a_short_one():
    """The pin sweeps stroke + contact width over the pad (§4.3.1, tribology.wear); the
    guidance must allow it (§7.2: the M-SPA stroke is limited by the guidance)."""
    from stickslip.tribology.wear import _distances

    free = ms.stroke(spec(normal_force="5 N", stroke="90 mm"))
    width = ms.pin_size(5.0).contact_width
    assert free.passed and free.value == pytest.approx(90e-3 + width)
    assert free.value == pytest.approx(_distances(1.0, width, 90e-3).track_length)
    assert 50e-6 < width < 150e-6  # Table 3.2: 70 µm at 5 N on R30 (here the 10 MPa pin)

    def guided(length):
        return spec_from_dict({"name": "s", "targets": {"speed": "5 mm/s", "normal_force": "5 N",
                                                        "stroke": "90 mm"},
                               "supply": SUPPLY, "budget": {"guidance": length}})

    assert ms.stroke(guided("100 mm")).passed  # Fig.7.4: a 10-cm guidance
    short = guided("90 mm")  # the stroke alone, without the contact width
    assert not ms.stroke(short).passed
    with pytest.raises(SpecificationError, match="milestone 'stroke'"):
        ms.check_consistency(short, load_catalogue())
