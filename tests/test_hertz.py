"""Hertz contact of the pin on its pad: Table 3.2, Appendix A, stiffnesses, materials table."""

import math

import pytest

from stickslip.contact import (
    Material,
    bristle_stiffness_estimate,
    cylinder_on_flat,
    effective_modulus,
    friction_measurements,
    hertz_contact,
    material,
    material_pair,
    materials,
    sphere_on_flat,
    wear_rate,
)
from stickslip.errors import ConfigError, UnknownNameError

COMPOSITE, TI = material_pair("composite/ti6al4v")


def tribometer_contact():
    """Table 3.2: R30 x 10 mm composite cylinder pin, 5 N, on a coated Ti-6Al-4V pad."""
    return cylinder_on_flat(radius=30e-3, length=10e-3, normal_force=5.0, body1=COMPOSITE, body2=TI)


def test_table_3_2_pressures_within_3_percent():
    contact = tribometer_contact()
    assert contact.mean_pressure == pytest.approx(6.9e6, rel=0.03)
    assert contact.max_pressure == pytest.approx(8.8e6, rel=0.03)
    assert contact.mean_pressure == pytest.approx(math.pi / 4 * contact.max_pressure, rel=1e-12)


def test_table_3_2_contact_width():
    # Table 3.2 rounds the width to 70 um; its own pressures imply 2b = 4F/(pi p0 L) = 72.3 um,
    # which the Hertz formula reproduces. 72.3 um is 3.3 % above the rounded 70 um.
    contact = tribometer_contact()
    implied = 4 * 5.0 / (math.pi * 8.8e6 * 10e-3)
    assert contact.contact_width == pytest.approx(implied, rel=0.03)
    assert contact.contact_width == pytest.approx(70e-6, rel=0.035)


def test_effective_modulus_of_the_tribometer_pair():
    expected = 1 / ((1 - 0.39**2) / 14e9 + (1 - 0.33**2) / 114e9)
    assert effective_modulus(COMPOSITE, TI) == pytest.approx(expected, rel=1e-12)
    assert effective_modulus(TI, COMPOSITE) == pytest.approx(expected, rel=1e-12)


def test_cylinder_normal_stiffness_is_the_derivative_of_the_approach():
    def approach(force):
        return cylinder_on_flat(30e-3, 10e-3, force, COMPOSITE, TI).approach

    step = 1e-4
    numeric = 2 * step / (approach(5.0 + step) - approach(5.0 - step))
    assert tribometer_contact().normal_stiffness == pytest.approx(numeric, rel=1e-6)


def test_cylinder_approach_matches_the_finite_length_form():
    contact = tribometer_contact()
    e_star, force, length, radius = contact.effective_modulus, 5.0, 10e-3, 30e-3
    johnson = (
        force
        / (math.pi * e_star * length)
        * (math.log(4 * math.pi * e_star * length**3 / (force * radius)) - 1)
    )
    assert contact.approach == pytest.approx(johnson, rel=1e-12)


def test_appendix_a_sphere_keeps_about_10_mpa():
    # Appendix A: the 300 mm sphere is sized for "around 10 MPa", like the cylinder pin.
    sphere = sphere_on_flat(radius=300e-3, normal_force=5.0, body1=COMPOSITE, body2=TI)
    assert sphere.mean_pressure < 10e6 < sphere.max_pressure
    assert sphere.max_pressure == pytest.approx(1.5 * sphere.mean_pressure, rel=1e-12)
    a = sphere.half_width
    assert a == pytest.approx((3 * 5.0 * 0.3 / (4 * sphere.effective_modulus)) ** (1 / 3))
    assert sphere.approach == pytest.approx(a**2 / 0.3)
    assert sphere.contact_width == pytest.approx(2 * a)


def test_sphere_stiffnesses_hertz_and_mindlin():
    sphere = sphere_on_flat(300e-3, 5.0, COMPOSITE, TI)

    def approach(force):
        return sphere_on_flat(300e-3, force, COMPOSITE, TI).approach

    step = 1e-4
    numeric = 2 * step / (approach(5.0 + step) - approach(5.0 - step))
    assert sphere.normal_stiffness == pytest.approx(numeric, rel=1e-6)
    assert sphere.normal_stiffness == pytest.approx(
        2 * sphere.half_width * sphere.effective_modulus
    )
    # Mindlin, identical bodies: k_t / k_n = 2 (1 - nu) / (2 - nu).
    steel = Material("steel", "steel", 210e9, 0.3, "test")
    same = sphere_on_flat(10e-3, 10.0, steel, steel)
    assert same.tangential_stiffness / same.normal_stiffness == pytest.approx(2 * 0.7 / 1.7)


def test_bristle_stiffness_estimate_is_the_order_of_table_5_1():
    sigma_0 = bristle_stiffness_estimate(tribometer_contact())
    assert sigma_0 == tribometer_contact().tangential_stiffness
    assert 1e7 < sigma_0 < 8e7 * 3  # Table 5.1: sigma_0 = 80e6 N/m on the SPA35XS


def test_stiffer_pair_gives_a_narrower_contact():
    glass_on_ti = cylinder_on_flat(30e-3, 10e-3, 5.0, material("glass"), TI)
    assert glass_on_ti.contact_width < tribometer_contact().contact_width
    assert glass_on_ti.max_pressure > tribometer_contact().max_pressure


def test_materials_table_has_table_3_2_values_with_sources():
    table = materials()
    assert (table["ti6al4v"].youngs_modulus, table["ti6al4v"].poisson_ratio) == (114e9, 0.33)
    assert (table["composite"].youngs_modulus, table["composite"].poisson_ratio) == (14e9, 0.39)
    assert (table["b270"].youngs_modulus, table["b270"].poisson_ratio) == (72e9, 0.22)
    assert all("Table 3.2" in table[key].source for key in ("ti6al4v", "composite", "b270"))
    # The thesis gives no modulus for the carbon fibre composite: marked as an assumption.
    assert table["cf-composite"].assumption
    assert material("Carbon") is table["cf-composite"]
    assert material("TI-6AL-4V") is table["ti6al4v"]


def test_measured_friction_coefficients():
    lt2 = [m for m in friction_measurements(pin="ti6al4v", pad="composite") if m.test == "LT2"]
    assert lt2[0].friction_coefficient == (0.5, 0.5)
    start = [m for m in friction_measurements(pin="composite") if m.test == "Fig.3.13"]
    assert start[0].friction_coefficient == (0.4, 0.4)
    assert {m.test for m in friction_measurements()} >= {"ST1", "ST2", "ST3", "ST4", "LT2"}
    assert all(
        0 < m.friction_coefficient[0] <= m.friction_coefficient[1] < 1
        for m in friction_measurements()
    )


def test_wear_rates_are_marked_assumptions():
    rate = wear_rate("composite", "ti")
    assert rate.assumption and rate.source
    assert wear_rate("carbon", "ti").specific_wear_rate < rate.specific_wear_rate  # Fig.4.25


@pytest.mark.parametrize(
    "kwargs, field",
    [
        (dict(youngs_modulus=0.0, poisson_ratio=0.3), "youngs_modulus"),
        (dict(youngs_modulus=1e9, poisson_ratio=0.5), "poisson_ratio"),
        (dict(youngs_modulus=1e9, poisson_ratio=-1.0), "poisson_ratio"),
    ],
)
def test_invalid_elastic_constants_name_the_field(kwargs, field):
    with pytest.raises(ConfigError, match=field) as error:
        Material("x", "x", source="test", **kwargs)
    assert "\n" not in str(error.value)


@pytest.mark.parametrize(
    "radius, force, field", [(0.0, 5.0, "radius"), (0.03, -1.0, "normal_force")]
)
def test_invalid_geometry_or_load_names_the_field(radius, force, field):
    with pytest.raises(ConfigError, match=field):
        cylinder_on_flat(radius, 10e-3, force, COMPOSITE, TI)
    with pytest.raises(ConfigError, match=field):
        sphere_on_flat(radius, force, COMPOSITE, TI)


def test_cylinder_needs_a_length_and_unknown_names_are_listed():
    with pytest.raises(ConfigError, match="length"):
        hertz_contact("cylinder", 30e-3, 5.0, COMPOSITE, TI)
    with pytest.raises(UnknownNameError, match="ti6al4v"):
        material("unobtainium")
    with pytest.raises(ConfigError, match="PIN/PAD"):
        material_pair("composite")


def test_cli_hertz_json_reproduces_table_3_2(capsys):
    import json

    from stickslip.cli import main

    rc = main(
        [
            "contact",
            "hertz",
            "--geometry",
            "cylinder",
            "--radius",
            "30mm",
            "--length",
            "10mm",
            "--force",
            "5N",
            "--pair",
            "composite/ti6al4v",
            "--json",
        ]
    )
    assert rc == 0
    payload = json.loads(capsys.readouterr().out)
    assert payload["contact_width"] == pytest.approx(72.3e-6, rel=0.01)
    assert payload["mean_pressure"] == pytest.approx(6.9e6, rel=0.03)
    assert payload["max_pressure"] == pytest.approx(8.8e6, rel=0.03)
    for key in ("approach", "normal_stiffness", "tangential_stiffness", "effective_modulus"):
        assert payload[key] > 0


def test_cli_hertz_explicit_constants_and_table(capsys):
    from stickslip.cli import main

    rc = main(
        [
            "contact",
            "hertz",
            "--geometry",
            "sphere",
            "--radius",
            "300mm",
            "--force",
            "5",
            "--e1",
            "14GPa",
            "--nu1",
            "0.39",
            "--e2",
            "114GPa",
            "--nu2",
            "0.33",
        ]
    )
    assert rc == 0
    out = capsys.readouterr().out
    assert "contact diameter (2a)" in out and "MPa" in out and "µm" in out
    assert "um" not in out.replace("µm", "")  # one spelling of micrometres


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--geometry", "cylinder", "--pair", "composite/ti6al4v"], "length"),
        (
            ["--geometry", "sphere", "--pair", "composite/kryptonite"],
            "unknown material 'kryptonite'",
        ),
        (
            [
                "--geometry",
                "sphere",
                "--e1",
                "14GPa",
                "--nu1",
                "0.6",
                "--e2",
                "1GPa",
                "--nu2",
                "0.3",
            ],
            "--nu1: must be > -1 and < 0.5",
        ),
        (["--geometry", "sphere", "--e1", "14GPa"], "--e1 --nu1 --e2 --nu2"),
    ],
)
def test_cli_hertz_bad_input_is_one_line_exit_2(capsys, extra, message):
    from stickslip.cli import main

    rc = main(["contact", "hertz", "--radius", "30mm", "--force", "5N", *extra])
    err = capsys.readouterr().err
    assert rc == 2
    assert message in err and err.count("\n") == 1


# -- the motor's contact geometry ([contact.geometry]) ------------------------------------------
def _hertz_json(capsys, *argv):
    import json

    from stickslip.cli import main

    rc = main(["contact", "hertz", *argv, "--json"])
    captured = capsys.readouterr()
    assert rc == 0, captured.err
    return json.loads(captured.out)


def test_the_tribometer_preset_alone_reproduces_table_3_2(capsys):
    payload = _hertz_json(capsys, "--preset", "SPA-tribometer")
    assert (payload["geometry"], payload["radius"], payload["length"]) == ("cylinder", 0.03, 0.01)
    assert payload["normal_force"] == pytest.approx(5.0)  # Fig.3.8, Table 3.2
    assert payload["contact_width"] == pytest.approx(72.3e-6, rel=0.01)  # Table 3.2: 70 µm
    assert payload["mean_pressure"] == pytest.approx(6.9e6, rel=0.03)  # Table 3.2: 6.9 MPa
    assert payload["max_pressure"] == pytest.approx(8.8e6, rel=0.03)  # Table 3.2: 8.8 MPa
    explicit = _hertz_json(capsys, "--preset", "SPA-tribometer", "--geometry", "cylinder",
                           "--radius", "30mm", "--length", "10mm", "--pair", "composite/ti6al4v")
    assert explicit == payload


def test_the_tribometer_geometry_values_cite_the_thesis():
    from stickslip.config import load_preset

    motor = load_preset("SPA-tribometer")
    geometry = motor.contact.geometry
    assert (geometry.pin.id, geometry.pad.id) == ("composite", "ti6al4v")  # §3.2.1.2
    for key in ("shape", "radius", "length", "pair"):
        assert "§3.2.1.2" in motor.provenance[f"contact.geometry.{key}"] or \
            "Table 3.2" in motor.provenance[f"contact.geometry.{key}"]
    assert "assumption" in motor.provenance["contact.geometry.length"]
    assert load_preset("SPA35XS").contact.geometry is None  # shaft clamp: not given


def test_overriding_one_option_changes_only_that(capsys):
    base = _hertz_json(capsys, "--preset", "SPA-tribometer")
    longer = _hertz_json(capsys, "--preset", "SPA-tribometer", "--length", "20mm")
    assert (longer["radius"], longer["length"]) == (base["radius"], 0.02)
    assert longer["effective_modulus"] == base["effective_modulus"]
    # b ~ sqrt(F R / (L E*)), mean pressure F/(2bL): both closed forms of the line contact.
    assert longer["contact_width"] == pytest.approx(base["contact_width"] / math.sqrt(2))
    assert longer["mean_pressure"] == pytest.approx(base["mean_pressure"] / math.sqrt(2))
    stiffer = _hertz_json(capsys, "--preset", "SPA-tribometer", "--e1", "28GPa")
    assert stiffer["pad"] == base["pad"] and stiffer["length"] == base["length"]
    pin = Material("pin", "pin", 28e9, COMPOSITE.poisson_ratio, "test")
    assert stiffer["effective_modulus"] == pytest.approx(effective_modulus(pin, TI))
    ratio = _hertz_json(capsys, "--preset", "SPA-tribometer", "--nu2", "0.3")
    pad = Material("pad", "pad", TI.youngs_modulus, 0.3, "test")
    assert ratio["effective_modulus"] == pytest.approx(effective_modulus(COMPOSITE, pad))
    sphere = _hertz_json(capsys, "--preset", "SPA-tribometer", "--geometry", "sphere",
                         "--radius", "300mm")
    assert sphere["length"] is None and sphere["pin"] == base["pin"]
    assert sphere["max_pressure"] == pytest.approx(
        sphere_on_flat(0.3, 5.0, COMPOSITE, TI).max_pressure)


def test_a_motor_file_with_explicit_moduli_matches_the_pair(tmp_path, capsys):
    from stickslip.config import preset_text

    text = preset_text("SPA-tribometer").replace(
        'pair = { value = "composite/ti6al4v"',
        'e1 = "14 GPa"\nnu1 = 0.39\ne2 = "114 GPa"\nnu2 = 0.33\nxpair = { value = ""')
    text = text.replace("xpair = ", "# ")
    path = tmp_path / "motor.toml"
    path.write_text(text)
    explicit = _hertz_json(capsys, "--config", str(path))
    tabulated = _hertz_json(capsys, "--preset", "SPA-tribometer")
    for key in ("contact_width", "max_pressure", "effective_modulus", "tangential_stiffness"):
        assert explicit[key] == pytest.approx(tabulated[key])


def test_a_motor_without_geometry_and_no_options_is_one_line(capsys):
    from stickslip.cli import main

    for argv in ([], ["--preset", "SPA35XS"], ["--preset", "SPA35XS", "--geometry", "sphere"]):
        rc = main(["contact", "hertz", *argv])
        err = capsys.readouterr().err
        assert rc == 2 and err.count("\n") == 1, err
        assert "SPA35XS" in err and ("--radius" in err or "[contact.geometry]" in err)


GEOMETRY_KEYS = ("shape", "radius", "length", "pair", "e1", "nu1", "e2", "nu2", "extra")


def test_a_bad_geometry_in_a_motor_file_is_one_line(tmp_path_factory):
    """Mutated [contact.geometry] values: loaded, or a one-line error naming the table."""
    import tomllib

    from hypothesis import HealthCheck, given, settings, strategies as st

    from stickslip.config import load_motor, preset_text
    from stickslip.errors import StickslipError

    text = preset_text("SPA-tribometer")
    values = st.one_of(
        st.sampled_from(['"nan"', "nan", "inf", "-1", "0", "1e300", '"-30 mm"', '"30 kg"',
                         '"cube"', '"sphere"', '"composite"', '"a/b"', '"/"', "true", "[1, 2]",
                         "{}", '""', '"0.6"', '"1e20 GPa"', '{ value = "1 mm" }', '"30 mm"']),
        st.floats().map(repr), st.text(max_size=8).map(lambda s: '"' + s.replace("\\", "")
                                                        .replace('"', "") + '"'))

    @settings(max_examples=150, deadline=None,
              suppress_health_check=[HealthCheck.function_scoped_fixture])
    @given(key=st.sampled_from(GEOMETRY_KEYS), value=values, drop=st.booleans())
    def check(key, value, drop):
        lines = text.splitlines()
        start = lines.index("[contact.geometry]")
        body = [line for line in lines[start + 1:start + 7]
                if not (drop and line.startswith(f"{key} ="))]
        mutated = [line for line in body if not line.startswith(f"{key} =")] + [f"{key} = {value}"]
        lines[start + 1:start + 7] = mutated
        path = tmp_path_factory.mktemp("geometry") / "motor.toml"
        path.write_text("\n".join(lines))
        try:
            tomllib.loads(path.read_text())
        except tomllib.TOMLDecodeError:
            return
        try:
            motor = load_motor(config=path)
        except StickslipError as error:
            message = str(error)
            assert "\n" not in message and message
            assert "geometry" in message or "material" in message or "PIN/PAD" in message, message
            return
        geometry = motor.contact.geometry
        assert geometry.shape in ("cylinder", "sphere")
        assert 1e-6 <= geometry.radius <= 10 and math.isfinite(geometry.hertz(5.0).max_pressure)

    check()
