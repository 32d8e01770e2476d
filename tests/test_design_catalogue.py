"""Actuator catalogue: every value sourced, the thesis' numbers, loader errors."""

import pytest

from stickslip.design.catalogue import load_catalogue, parse_ceramic, select
from stickslip.errors import ConfigError, FileFormatError, UnknownNameError

NAMED = {"APA35XS", "APA60S", "APA120S", "APA40SM", "APA60SM", "APA30uXS", "US-SPA"}


def test_catalogue_holds_the_thesis_actuators_with_a_source_for_every_value():
    catalogue = load_catalogue()
    assert NAMED <= set(catalogue)
    for actuator in catalogue.values():
        for key in ("stiffness", "free_stroke", "blocked_force", "capacitance", "resonance",
                    "ceramic", "mass"):
            source = actuator.sources[key]
            assert source.strip(), (actuator.name, key)


def test_thesis_values():
    c = load_catalogue()
    assert c["APA60S"].stiffness == 1.8e6 and c["APA60S"].capacitance == pytest.approx(1.2e-6)
    assert c["APA35XS"].stiffness == 4.9e5 and c["APA30uXS"].stiffness == 8.0e4
    assert c["APA40SM"].amplification == pytest.approx(2.6)  # Fig.2.5
    assert c["APA60SM"].amplification == pytest.approx(4.0)  # Fig.2.5
    assert c["US-SPA"].resonance == pytest.approx(21.9e3)  # Table 6.3
    five = select(c, ceramic=parse_ceramic("5x5x20 mm"))
    assert set(five) == {"APA60S", "APA120S", "APA40SM", "APA60SM"}  # §3.1.1.1


def test_blocked_force_is_stiffness_times_stroke_where_assumed():
    for actuator in load_catalogue().values():
        if "k·free_stroke" in actuator.sources["blocked_force"]:
            assert actuator.blocked_force == pytest.approx(
                actuator.stiffness * actuator.free_stroke, rel=0.01)


def test_loader_errors(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text('[A]\nstiffness = "1e6 N/m"\n')
    with pytest.raises(ConfigError, match=r"\[A\] free_stroke is required"):
        load_catalogue(path)
    path.write_text('[A]\nstifness = "1e6 N/m"\n')
    with pytest.raises(ConfigError, match="unknown key 'stifness'"):
        load_catalogue(path)
    with pytest.raises(FileFormatError, match="not found"):
        load_catalogue(tmp_path / "missing.toml")
    with pytest.raises(UnknownNameError, match="APA999"):
        select(load_catalogue(), names=["APA999"])
    with pytest.raises(ConfigError, match="ceramic"):
        parse_ceramic("5 by 5")
