"""Load and power curves by the hanging-mode spring test, and load capacity (§2.2.4)."""

import dataclasses

import numpy as np
import pytest

from stickslip import metrics
from stickslip.config import load_preset
from stickslip.errors import SimulationError
from stickslip.experiments.loadcurve import (
    blocked_force_bound, load_capacity, load_curve, load_curves, plot_load_curves,
    spring_independence, with_load)
from stickslip.motor import STANDARD_GRAVITY
from stickslip.simulate import simulate
from stickslip.validation import asymmetry


@pytest.fixture(scope="module")
def spa35xs():
    # At Fig.2.12's full 150 V (Fig.2.15's curves are full-voltage ones). The preset's own drive
    # is Fig.5.6's 43.3 V, just above the threshold: there the motor steps 1.4 µm per period
    # against free oscillations as large, and the load curve is no longer close to a line.
    preset = load_preset("SPA35XS")
    return preset.with_drive(dataclasses.replace(preset.drive, amplitude=150.0))


@pytest.fixture(scope="module")
def curves(spa35xs):
    return load_curves(spa35xs)


@pytest.fixture(scope="module")
def tribometer_curve():
    return load_curve(load_preset("SPA-tribometer"))


def test_blocked_force_is_positive_and_below_static_friction(spa35xs, curves, tribometer_curve):
    for curve in curves.values():
        assert 0.05 * blocked_force_bound(spa35xs) < curve.blocked_force \
            < blocked_force_bound(spa35xs)
    tribometer = load_preset("SPA-tribometer")
    assert 0 < tribometer_curve.blocked_force < blocked_force_bound(tribometer)


def test_no_load_speed_matches_the_plain_no_load_simulation(spa35xs, curves, tribometer_curve):
    for direction, curve in curves.items():
        driven = spa35xs if direction == 1 else spa35xs.with_drive(spa35xs.drive.reversed())
        plain = metrics.mean_speed(simulate(driven).dataset)
        assert curve.direction == np.sign(plain) == direction
        assert curve.no_load_speed == pytest.approx(abs(plain), rel=0.02)
    plain = metrics.mean_speed(simulate(load_preset("SPA-tribometer")).dataset)
    assert tribometer_curve.no_load_speed == pytest.approx(plain, rel=0.03)


def test_speed_falls_with_the_force_and_power_vanishes_at_both_ends(curves):
    for curve in curves.values():
        assert curve.force[0] == 0 and curve.speed[-1] == 0
        assert curve.power[0] == 0 and curve.power[-1] == 0
        assert np.all(curve.power[1:-1] > 0)
        assert np.all(np.diff(curve.force) > 0)
        # a stick-slip load curve is close to a line (Fig.2.15): P = F·v peaks near F_b/2
        assert curve.max_power_force == pytest.approx(curve.blocked_force / 2, rel=0.15)
        assert curve.max_power == pytest.approx(curve.power.max())


@pytest.mark.xfail(strict=True, reason=(
    "departure: the load curves bulge above the line v0·(1 - F/F_b): P_max = 1.14 (forward) and "
    "1.13 (backward) × v0·F_b/4 at 150 V, beyond the 10 % of a line; the power maximum still "
    "lies at F_b/2 (0.53); it came with the damped casing (Q = 2) that makes Fig.2.10's speed "
    "linear in voltage"))
def test_the_power_maximum_is_that_of_a_line(curves):
    for curve in curves.values():
        assert curve.max_power <= curve.no_load_speed * curve.blocked_force / 4 * 1.1


def test_both_directions_are_mirror_images_on_the_axis(curves):
    backward = curves[-1]
    assert backward.direction == -1
    assert np.all(backward.thrust <= 0) and np.all(backward.velocity <= 0)
    assert backward.velocity[0] < 0 and backward.thrust[-1] < 0
    # the x² drive reversed by its voltage mirror (Fig.2.12) on a symmetric motor: the preset
    # without its actuator asymmetry (contraction_force_ratio 1)
    symmetric = load_curves(asymmetry.fig_2_12_motor(symmetric=True))
    assert symmetric[-1].blocked_force == pytest.approx(symmetric[1].blocked_force, rel=0.02)
    assert symmetric[-1].no_load_speed == pytest.approx(symmetric[1].no_load_speed, rel=0.02)


def test_the_presets_asymmetry_shows_in_both_load_curves(spa35xs, curves):
    # Fig.2.12's asymmetry (the actuator weaker in its contraction half, which the backward kick
    # starts from): the backward curve lies inside the forward one, its no-load speeds are the
    # steady speeds of both senses (validation/asymmetry.py).
    forward, backward = curves[1], curves[-1]
    v_plus, v_minus, _ = asymmetry.speed_asymmetry(spa35xs)
    assert forward.no_load_speed == pytest.approx(v_plus, rel=0.02)
    assert backward.no_load_speed == pytest.approx(-v_minus, rel=0.02)
    assert backward.no_load_speed < forward.no_load_speed
    assert backward.blocked_force < forward.blocked_force


def test_result_does_not_depend_on_a_soft_enough_spring(spa35xs, curves):
    stiffness = curves[1].spring_stiffness
    study = spring_independence(spa35xs, [stiffness / 2, stiffness, 2 * stiffness])
    assert study["blocked_force_spread"] < 0.02
    assert study["blocked_force"][1] == pytest.approx(curves[1].blocked_force)
    # the curve joins its no-load end (the free run's speed) as the spring softens: the first
    # loaded period runs at 1.002 / 0.994 / 0.976 of it on the three springs
    first = [load_curve(spa35xs, spring_stiffness=k).speed[1] / curves[1].no_load_speed
             for k in study["spring_stiffness"]]
    assert abs(first[0] - 1.0) < 0.01 and first[0] > first[1] > first[2], first
    # what is left is the bias of a stiffer spring: its force swings by k times the excursion
    # within each period, and the motor stalls a little earlier (Hunstig et al. 2014)
    assert np.all(np.diff(study["blocked_force"]) < 0)


def test_a_spring_too_stiff_to_resolve_the_curve_is_refused(spa35xs, curves):
    with pytest.raises(SimulationError, match="too stiff"):
        load_curve(spa35xs, spring_stiffness=20 * curves[1].spring_stiffness)


def test_constant_load_capacity_equals_the_blocked_force(spa35xs, curves):
    carrying = load_capacity(spa35xs, "carrying")
    assert carrying["unit"] == "N" and carrying["speeds"][0] > 0 > carrying["speeds"][-1]
    assert carrying["capacity"] == pytest.approx(curves[1].blocked_force, rel=0.02)


def test_a_payload_heavier_than_the_blocked_force_is_not_lifted(spa35xs):
    lifting = load_capacity(spa35xs, "gravity")
    payload = lifting["capacity"]
    assert lifting["unit"] == "kg" and payload > 0
    # the payload rides on the moving mass: compare with the blocked force of that heavier slider
    loaded = with_load(spa35xs, mass=spa35xs.slider.mass + payload)
    blocked = load_curve(loaded).blocked_force
    assert lifting["capacity_force"] == pytest.approx(blocked, rel=0.03)
    heavier = 1.1 * blocked / STANDARD_GRAVITY - spa35xs.slider.mass
    speeds = load_capacity(spa35xs, "gravity", loads=[0.0, heavier])["speeds"]
    assert speeds[0] > 0 and speeds[1] <= 0


def test_kicking_capacity_exceeds_the_hanging_one(spa35xs, curves):
    # Yamagata and Higuchi (1995): hanging-mode capability is lower than kicking-mode (§2.2.4)
    kicking = load_capacity(spa35xs, "kicking")
    assert curves[1].blocked_force < kicking["capacity"] < blocked_force_bound(spa35xs)


def test_plot_has_both_directions(curves, tmp_path):
    path = tmp_path / "load.png"
    figure = plot_load_curves(curves, path)
    assert path.read_bytes()[:4] == b"\x89PNG"
    speed_lines = {line.get_label(): line for line in figure.axes[0].get_lines()}
    assert np.all(speed_lines["speed, backward"].get_xdata() <= 0)
    assert np.all(speed_lines["speed, forward"].get_ydata() >= 0)
