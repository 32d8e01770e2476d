"""Linearised speed/voltage transfer function, the contact a spring (Fig.5.7)."""

import dataclasses

import numpy as np
import pytest

from stickslip.compile import linear_part, stuck_modes
from stickslip.config import load_preset
from stickslip.experiments.frf import (
    frequency_response, frf, plot_frf, static_displacement_per_volt)
from stickslip.friction import FrictionLaw
from stickslip.motor import Contact
from stickslip.signals import make_signal
from stickslip.simulate import simulate
from stickslip.units import linspace_spec

GRID = linspace_spec("10Hz:20kHz:2000", "Hz", "grid")


@pytest.fixture(scope="module")
def spa35xs():
    return load_preset("SPA35XS")


@pytest.fixture(scope="module")
def transfer(spa35xs):
    return frf(spa35xs, GRID)


def test_low_frequency_limit_is_static_compliance_times_force_factor_times_j_omega(spa35xs):
    actuator = spa35xs.actuator
    frequency = np.array([0.1, 1.0])
    response = frequency_response(spa35xs, frequency)
    static = static_displacement_per_volt(spa35xs)
    # nothing loads the oscillating mass: it moves by the free stroke, the casing stays put
    assert static == pytest.approx(actuator.force_factor / actuator.stiffness, rel=1e-9)
    assert static == pytest.approx(actuator.free_stroke / actuator.max_voltage, rel=1e-9)
    expected = 1j * 2 * np.pi * frequency * static
    assert np.allclose(response, expected, rtol=1e-4)


def test_resonances_of_the_lumped_spa35xs_are_those_of_fig_5_7(transfer):
    first, second = transfer.attrs["modes"]
    assert first == pytest.approx(2400, rel=0.05) and second == pytest.approx(5742, rel=0.05)
    # Independent check: the two-mass chain with the moving mass locked on the oscillating one
    # (σ0 -> ∞): M_c M ω⁴ - (M_c k + M (K_g + k)) ω² + K_g k = 0.
    casing, moving, k_g, k = 1e-3, 0.5e-3 + 0.72e-3, 7.4e5, 4.9e5
    omega2 = np.roots([casing * moving, -(casing * k + moving * (k_g + k)), k_g * k])
    locked = np.sort(np.sqrt(omega2)) / (2 * np.pi)
    assert [first, second] == pytest.approx(locked, rel=5e-3)
    assert transfer.attrs["resonances"][0] == pytest.approx(2400, rel=0.05)
    assert transfer["magnitude"].attrs["units"] == "m/s/V"


def test_peaks_are_the_eigenvalues(spa35xs, transfer):
    modes, _ = stuck_modes(spa35xs, linear_part(spa35xs))
    peaks = transfer.attrs["resonances"]
    assert peaks.size == 2
    assert peaks[0] == pytest.approx(modes[0], rel=0.005)
    # Q = 5 everywhere: the weak second peak rides on the first mode's tail and sits 4 % above
    # |λ|/2π; with a tenth of the damping both peaks fall on the eigenvalues
    assert peaks[1] == pytest.approx(modes[1], rel=0.06)
    p = spa35xs.contact.friction.parameters
    light = spa35xs.replace(
        actuator=dataclasses.replace(spa35xs.actuator, damping=spa35xs.actuator.damping / 10),
        structure=dataclasses.replace(spa35xs.structure,
                                      ground_damping=spa35xs.structure.ground_damping / 10),
        contact=Contact(spa35xs.contact.normal_force, FrictionLaw.create(
            "lugre", **{**p, "sigma1": p["sigma1"] / 10, "sigma2": p["sigma2"] / 10})))
    lightly_damped = frf(light, GRID)
    assert np.allclose(lightly_damped.attrs["resonances"], lightly_damped.attrs["modes"],
                       rtol=0.01)


def test_a_small_sine_through_the_kernel_gives_the_linear_response(spa35xs):
    # the linear response of a linear actuator: the preset without Fig.2.12's contraction
    # ratio, whose force factor changes slope at mid-range (not a linear system)
    spa35xs = spa35xs.replace(actuator=dataclasses.replace(spa35xs.actuator,
                                                           contraction_force_ratio=1.0))
    frequency, amplitude = 2000.0, 1.0  # near the first mode, far below any slip
    driven = spa35xs.with_drive(make_signal("sine", frequency=frequency, amplitude=amplitude))
    dataset = simulate(driven, 30).dataset
    settled = dataset["time"].values > 20 / frequency
    velocity = dataset["oscillating_velocity"].values[settled]
    measured = 0.5 * np.ptp(velocity) / (amplitude / 2)  # the sine swings ±ΔV/2
    expected = abs(frequency_response(spa35xs, [frequency])[0])
    assert measured == pytest.approx(expected, rel=0.02)
    relative = dataset["moving_displacement"] - dataset["oscillating_displacement"]
    assert np.max(np.abs(relative.values)) < 1e-9  # stuck: the contact only deflects


def test_moving_mass_follows_the_oscillating_mass_at_low_frequency(spa35xs):
    low = np.array([1.0])
    oscillating = frequency_response(spa35xs, low, "oscillating_displacement")
    moving = frequency_response(spa35xs, low, "moving_displacement")
    assert moving == pytest.approx(oscillating, rel=1e-6)


def test_plot_and_grid_errors(transfer, spa35xs, tmp_path):
    path = tmp_path / "frf.png"
    plot_frf(transfer, path)
    assert path.read_bytes()[:4] == b"\x89PNG"
    with pytest.raises(ValueError, match="increasing"):
        frf(spa35xs, [100.0, 50.0, 200.0])
