"""The radiating housing (stickslip.housing): closed forms of compact-body radiation, the modes'
mobility, the rigid limit against noise.RigidHousing, housing files and their errors."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from stickslip.errors import ConfigError, StickslipError
from stickslip.housing import (AIR_DENSITY, REFERENCE_DISTANCE, SPEED_OF_SOUND, RadiatingHousing,
                               RadiatingMode, dipole_efficiency, largest_level_difference,
                               monopole_efficiency, preset_housing)
from stickslip.noise import RigidHousing, load_housing


def test_radiation_efficiencies_are_the_spheres_closed_forms():
    ka = np.array([1e-3, 0.1, 1.0, 10.0, 1e3])
    assert dipole_efficiency(1.0) == pytest.approx(0.2)  # 1/(4 + 1)
    assert monopole_efficiency(1.0) == pytest.approx(0.5)
    # compact source: σ_d ∝ (ka)⁴/4, σ_m ∝ (ka)²; both → 1 for a large body
    assert dipole_efficiency(1e-3) == pytest.approx(1e-12 / 4, rel=1e-9)
    assert monopole_efficiency(1e-3) == pytest.approx(1e-6, rel=1e-5)
    assert dipole_efficiency(1e3) == pytest.approx(1.0, rel=1e-9)
    assert np.all(np.diff(dipole_efficiency(ka)) > 0)
    assert np.all(np.diff(monopole_efficiency(ka)) > 0)


def test_a_compact_rigid_housing_is_the_rigid_dipole_of_the_noise_model():
    housing = RadiatingHousing(mass=0.05, radius=0.002)  # ka = 0.037 at 1 kHz
    f = np.array([100.0, 200.0, 400.0, 800.0])
    gain = housing.gain(f)
    # +6 dB per octave, the shape of RigidHousing (pressure ∝ dF/dt) up to a constant
    assert gain / gain[0] == pytest.approx(RigidHousing().gain(f) / RigidHousing().gain(f[0]),
                                           rel=2e-6)
    # oscillating sphere: p = ρ0·c·k²a³·U/(2r), U = F/(ωM)
    omega = 2 * math.pi * f
    k = omega / SPEED_OF_SOUND
    sphere = AIR_DENSITY * SPEED_OF_SOUND * k**2 * 0.002**3 / (
        2 * REFERENCE_DISTANCE * omega * 0.05)
    assert gain == pytest.approx(sphere, rel=1e-5)


def test_a_large_housing_radiates_its_velocity_with_unit_efficiency():
    housing = RadiatingHousing(mass=1.0, radius=0.5)
    f = 2e4  # ka = 183
    velocity = 1 / (2 * math.pi * f * 1.0)
    expected = AIR_DENSITY * SPEED_OF_SOUND * 0.5 / REFERENCE_DISTANCE * velocity
    assert housing.gain(f) == pytest.approx(expected, rel=1e-6)


def test_a_mode_peaks_at_its_frequency_with_its_q_and_adds_in_power():
    mode = RadiatingMode(frequency=3000.0, quality=20.0, modal_mass=0.01)
    omega = 2 * math.pi * 3000.0
    assert abs(mode.mobility(omega)) == pytest.approx(20.0 / (0.01 * omega))  # Q/(m·ω_i)
    f = np.geomspace(500.0, 12000.0, 200)
    magnitude = np.abs(mode.mobility(2 * math.pi * f))
    assert f[np.argmax(magnitude)] == pytest.approx(3000.0, rel=0.02)
    # half-power bandwidth f_i/Q
    fine = np.linspace(2800.0, 3200.0, 40001)
    m = np.abs(mode.mobility(2 * math.pi * fine))
    band = fine[m >= m.max() / math.sqrt(2)]
    assert band[-1] - band[0] == pytest.approx(3000.0 / 20.0, rel=0.01)
    rigid = RadiatingHousing(mass=0.05, radius=0.02)
    both = RadiatingHousing(mass=0.05, radius=0.02, modes=(mode,))
    alone = np.sqrt(both.gain(f) ** 2 - rigid.gain(f) ** 2)
    ka = 2 * math.pi * f * 0.02 / SPEED_OF_SOUND
    scale = AIR_DENSITY * SPEED_OF_SOUND * 0.02 / REFERENCE_DISTANCE
    assert alone == pytest.approx(scale * np.sqrt(monopole_efficiency(ka)) * magnitude, rel=1e-6)


def test_no_filter_beats_the_largest_line_ratio():
    rng = np.random.default_rng(4)
    a, b = rng.uniform(0.1, 1.0, 12), rng.uniform(0.1, 1.0, 12)
    bound = largest_level_difference(a, b)
    assert bound == pytest.approx(20 * math.log10(np.max(a / b)))
    for _ in range(200):
        g = rng.uniform(0, 1, 12) ** 8
        assert 10 * math.log10(np.sum(g**2 * a**2) / np.sum(g**2 * b**2)) <= bound + 1e-9
    g = (np.arange(12) == np.argmax(a / b)).astype(float)  # the filter passing that line only
    assert 10 * math.log10(np.sum(g**2 * a**2) / np.sum(g**2 * b**2)) == pytest.approx(bound)
    with pytest.raises(ConfigError):
        largest_level_difference(np.zeros(3), np.ones(3))


def test_housing_file_round_trip(tmp_path):
    housing = RadiatingHousing(mass=0.03, radius=0.015, modes=(
        RadiatingMode(2500.0, 15.0, 0.004), RadiatingMode(7100.0, 30.0, 0.02)))
    path = tmp_path / "housing.toml"
    path.write_text(housing.to_toml())
    loaded = load_housing(path)
    assert isinstance(loaded, RadiatingHousing)
    f = np.geomspace(100.0, 2e4, 50)
    assert loaded.gain(f) == pytest.approx(housing.gain(f), rel=1e-5)


def test_the_shipped_spa_noise_housing_and_bench_load():
    housing = preset_housing("SPA-noise")
    assert len(housing.modes) == 1 and housing.source.startswith("scripts/fit_housing.py")
    bench = preset_housing("SPA-noise-bench")
    assert len(bench.modes) == 1 and "Fig.6.13" in bench.source
    with pytest.raises(StickslipError, match="unknown preset housing 'nope'"):
        preset_housing("nope")


@pytest.mark.parametrize("text, message", [
    ('mass = "50 g"\n', "needs 'radius'"),
    ('mass = "50 g"\nradius = "2 cm"\ncolour = 1\n', "unknown key 'colour'"),
    ('mass = "50 g"\nradius = "2 cm"\n[[mode]]\nfrequency = 1000\nquality = 5\n',
     "mode 1 has no 'modal_mass'"),
    ('mass = "50 g"\nradius = "2 cm"\nmode = [1]\n', "mode 1 must be a [[mode]] table"),
    ('mass = "50 g"\nradius = "2 m"\n', "housing radius: 2 m is outside"),
    ('mass = "-1 kg"\nradius = "2 cm"\n', "housing mass: -1 kg is outside"),
    ('mass = "50 g"\nradius = "2 cm"\n[[mode]]\nfrequency = 1000\nquality = 5\n'
     'modal_mass = "0 kg"\n', "modal_mass: 0 kg is outside"),
    ('mass = "50 m"\nradius = "2 cm"\n', "mass"),
])
def test_bad_housing_files_give_one_line_errors(tmp_path, text, message):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(StickslipError, match=message.replace("[", r"\[").replace("]", r"\]")) \
            as error:
        load_housing(path)
    assert "\n" not in str(error.value)


@settings(max_examples=60, deadline=None)
@given(mass=st.floats(allow_nan=True, allow_infinity=True),
       radius=st.floats(min_value=1e-3, max_value=1.0))
def test_housing_mass_is_checked(mass, radius):
    if 1e-6 <= mass <= 100.0:
        gain = RadiatingHousing(mass=mass, radius=radius).gain(np.array([100.0, 5000.0]))
        assert np.all(np.isfinite(gain)) and np.all(gain > 0)
    else:
        with pytest.raises(ConfigError, match="housing mass"):
            RadiatingHousing(mass=mass, radius=radius)


@settings(max_examples=60, deadline=None)
@given(frequency=st.floats(allow_nan=True, allow_infinity=True),
       quality=st.floats(min_value=0.5, max_value=1e3))
def test_mode_frequency_is_checked(frequency, quality):
    if 1.0 <= frequency <= 1e6:
        mode = RadiatingMode(frequency, quality, 0.01)
        assert math.isfinite(abs(mode.mobility(np.array(1000.0))))
    else:
        with pytest.raises(ConfigError, match="housing mode frequency"):
            RadiatingMode(frequency, quality, 0.01)


def test_noise_cli_reads_a_radiating_housing_file(capsys, tmp_path):
    import json

    from stickslip.cli import main

    path = tmp_path / "housing.toml"
    path.write_text('mass = "50 g"\nradius = "2 cm"\n[[mode]]\nfrequency = "3 kHz"\n'
                    'quality = 10\nmodal_mass = "5 g"\norder = 2\n')
    code = main(["noise", "--preset", "SPA35XS", "--frequency", "800Hz", "--periods", "3",
                 "--signal", "x2,qst2", "--calibrate", "80dBA:x2@800Hz", "--housing", str(path),
                 "--json"])
    payload = json.loads(capsys.readouterr().out)
    assert code == 0 and [p["housing"] for p in payload] == ["radiating", "radiating"]
    assert payload[0]["dba"] == pytest.approx(80.0)
    path.write_text('mass = "50 g"\nradius = "2 cm"\n[[mode]]\nfrequency = "3 kHz"\n'
                    'quality = 10\nmodal_mass = "5 g"\norder = 5\n')
    code = main(["noise", "--preset", "SPA35XS", "--frequency", "800Hz", "--periods", "3",
                 "--signal", "x2", "--housing", str(path)])
    err = capsys.readouterr().err
    assert code == 2 and "mode 1 order must be 0" in err and err.count("\n") == 1


def test_a_quadrupole_mode_radiates_less_below_ka_1_than_a_monopole():
    f = np.array([500.0, 1000.0])  # ka 0.18, 0.37 at a = 2 cm
    gains = {order: RadiatingHousing(100.0, 0.02, (RadiatingMode(5000.0, 10.0, 0.01, order),))
             .gain(f) for order in (0, 1, 2)}  # a heavy rigid body: the mode alone radiates
    assert gains[0][0] > gains[1][0] > gains[2][0]
    # octave slope below the mode: accelerance-like mobility ∝ f times sqrt(σ) ∝ f^(n+1)
    for order, gain in gains.items():
        assert 20 * np.log10(gain[1] / gain[0]) == pytest.approx(6.02 * (order + 2), abs=0.6)


@settings(max_examples=80, deadline=None)
@given(mass=st.one_of(st.text(max_size=12), st.floats(), st.integers(-10, 10), st.booleans()),
       order=st.one_of(st.integers(-3, 5), st.floats(), st.text(max_size=3), st.booleans()))
def test_any_housing_file_loads_or_gives_one_line_error(tmp_path_factory, mass, order):
    import json

    path = tmp_path_factory.mktemp("h") / "housing.toml"
    value = json.dumps(mass) if not isinstance(mass, float) or math.isfinite(mass) else '"nan"'
    order_value = json.dumps(order) if not isinstance(order, float) or math.isfinite(order) \
        else '"inf"'
    path.write_text(f'mass = {value.lower() if isinstance(mass, bool) else value}\n'
                    f'radius = "2 cm"\n[[mode]]\nfrequency = "2 kHz"\nquality = 10\n'
                    f'modal_mass = "5 g"\n'
                    f'order = {order_value.lower() if isinstance(order, bool) else order_value}\n')
    try:
        housing = load_housing(path)
    except StickslipError as error:
        assert "\n" not in str(error)
    else:
        assert 1e-6 <= housing.mass <= 100.0 and housing.modes[0].order in (0, 1, 2)
        assert np.all(np.isfinite(housing.gain(np.array([100.0, 1e4]))))
