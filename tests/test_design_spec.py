"""Specification file: examples parse, bad input is one precise error."""

from importlib import resources

import pytest
from hypothesis import given
from hypothesis import strategies as st

from stickslip.design.spec import load_spec, spec_from_dict
from stickslip.errors import ConfigError

SPECS = resources.files("stickslip") / "data" / "specs"
BASE = {"targets": {"speed": "20 mm/s"}, "supply": {"voltage": "150 V", "current_limit": "1 A"}}


def with_(section, **values):
    data = {k: dict(v) for k, v in BASE.items()}
    data.setdefault(section, {}).update(values)
    return data


def test_tribometer_spec():
    spec = load_spec(SPECS / "tribometer.toml")
    assert spec.speed.value == pytest.approx(20e-3) and spec.speed.tolerance == 0.25
    assert spec.frequency.value == 1000.0 and spec.normal_force.value == 5.0
    assert spec.ceramic == pytest.approx((5e-3, 5e-3, 20e-3))
    assert spec.voltage == (-20.0, 150.0) and spec.mounting_stiffness == 3.7e6
    assert spec.signal_family == "x2"


def test_noise_priority_selects_qst3_family():
    spec = load_spec(SPECS / "quiet.toml")
    assert spec.noise_priority and spec.signal_family == "qst3"
    assert set(spec.signals) == {"x2", "qst3"}


def test_required_and_unknown_keys():
    with pytest.raises(ConfigError, match=r"\[targets\] speed is required"):
        spec_from_dict({"supply": BASE["supply"]})
    with pytest.raises(ConfigError, match=r"\[supply\] current_limit is required"):
        spec_from_dict({"targets": BASE["targets"], "supply": {"voltage": "150 V"}})
    with pytest.raises(ConfigError, match="unknown key 'sped'"):
        spec_from_dict(with_("targets", sped="1 mm/s"))
    with pytest.raises(ConfigError, match="unknown section 'tragets'"):
        spec_from_dict({**BASE, "tragets": {}})
    with pytest.raises(ConfigError, match="priority.dba"):
        spec_from_dict(with_("priority", noise=True, dba="60"))
    with pytest.raises(ConfigError, match="targets.speed"):
        spec_from_dict(with_("targets", speed="20 N"))


@given(st.floats(allow_nan=False, allow_infinity=False))
def test_tolerance_outside_unit_interval_is_refused(tolerance):
    data = with_("targets", speed={"value": "20 mm/s", "tolerance": tolerance})
    if 0.0 <= tolerance < 1.0:
        assert spec_from_dict(data).speed.tolerance == tolerance
    else:
        with pytest.raises(ConfigError, match="targets.speed.tolerance"):
            spec_from_dict(data)


@given(st.one_of(st.text(max_size=8), st.integers(-5, 5), st.booleans()))
def test_noise_flag_must_be_boolean(value):
    data = with_("priority", noise=value)
    if isinstance(value, bool):
        assert spec_from_dict(data).noise_priority is value
    else:
        with pytest.raises(ConfigError, match="priority.noise"):
            spec_from_dict(data)


@given(st.lists(st.floats(-1.0, 1.0), min_size=0, max_size=3))
def test_search_ranges(values):
    data = with_("search", oscillating_mass=values)
    if len(values) == 2 and 0 <= values[0] < values[1]:
        assert spec_from_dict(data).oscillating_mass == tuple(values)
    else:
        with pytest.raises(ConfigError, match="search.oscillating_mass"):
            spec_from_dict(data)


@given(st.one_of(st.floats(max_value=0.0, allow_nan=False), st.just("-5 mm"),
                 st.just("5 N"), st.just("zero")))
def test_a_bad_guidance_length_is_one_error_naming_it(value):
    with pytest.raises(ConfigError, match="budget.guidance"):
        spec_from_dict(with_("budget", guidance=value))


def test_guidance_and_lifetime_parse_in_si():
    spec = spec_from_dict({**with_("budget", guidance="10 cm"),
                           "targets": {"speed": "20 mm/s", "lifetime": "1e6",
                                       "stroke": "90 mm"}})
    assert spec.guidance == pytest.approx(0.1) and spec.lifetime == 1e6
    assert spec.stroke == pytest.approx(0.09)
