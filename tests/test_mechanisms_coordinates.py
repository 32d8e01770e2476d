"""Plots, maps and datasheets in the mechanism's own coordinate (issue 13): mrad/s and N·m for
a rotary body, the output side after a gear, mm/s and N for a linear motor."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from stickslip.config import load_preset
from stickslip.experiments.loadcurve import LoadCurve, plot_load_curves
from stickslip.experiments.speedmap import plot_speed_curves, plot_speed_map, speed_map
from stickslip.mechanisms import coordinate_of, datasheet_rows


def _map(name):
    motor = load_preset(name)
    f, v = motor.drive.frequency, motor.drive.amplitude
    return motor, speed_map(motor, [0.8 * f, f], [0.8 * v, v], directions=(1,), workers=1,
                            progress=False)


def _colorbar_label(figure):
    return [axis.get_ylabel() for axis in figure.axes if axis.get_label() == "<colorbar>"]


def test_a_rotary_map_carries_mrad_per_second(tmp_path):
    from stickslip.cf import to_netcdf

    motor, dataset = _map("MSPA-rotary")
    r = motor.mechanism.radius
    assert np.allclose(dataset["angular_speed"].values, dataset["mean_speed"].values / r,
                       rtol=1e-12, equal_nan=True)
    path = tmp_path / "map.nc"
    to_netcdf(dataset, path, title="map")
    written = xr.open_dataset(path)
    assert written["angular_speed"].attrs["units"] == "rad/s"
    assert written["angular_speed"].attrs["display_units"] == "mrad/s"
    assert written.attrs["coordinate_unit"] == "rad"
    written.close()
    figure = plot_speed_map(dataset, None)
    assert _colorbar_label(figure) == ["mean angular speed [mrad/s]"]
    mesh = figure.axes[0].collections[0].get_array()
    assert np.nanmax(mesh) == pytest.approx(np.nanmax(dataset["angular_speed"].values) * 1e3)
    curves = plot_speed_curves(dataset, None)
    assert curves.axes[0].get_ylabel() == "|mean angular speed [mrad/s]|"


def test_a_linear_map_stays_in_mm_per_second():
    motor, dataset = _map("MSPA-linear")
    assert dataset["mean_speed"].attrs["display_units"] == "mm/s"
    assert "angular_speed" not in dataset and "output_speed" not in dataset
    figure = plot_speed_map(dataset, None)
    assert _colorbar_label(figure) == ["mean speed [mm/s]"]


def test_a_gear_map_is_on_the_output_side():
    motor, dataset = _map("MSPA-force")
    gear = motor.mechanism
    assert np.allclose(dataset["output_speed"].values, dataset["mean_speed"].values / gear.ratio,
                       rtol=1e-12, equal_nan=True)
    assert dataset["output_speed"].attrs["display_units"] == "µm/s"
    assert _colorbar_label(plot_speed_map(dataset, None)) == ["mean output speed [µm/s]"]


def _curve(direction):
    force = np.linspace(0.0, 1.0, 5)
    return LoadCurve(direction, force, 0.01 * (1 - force), 0.01 * force * (1 - force), 0.01, 1.0,
                     0.0025, 1e3)


@pytest.mark.parametrize("name, force, speed, force_per_newton, speed_per_mps", [
    ("MSPA-rotary", "torque [N·m]", "angular speed [mrad/s]", 0.04, 1e3 / 0.04),
    ("MSPA-force", "output force [N]", "output speed [µm/s]", 0.95 * 330, 1e6 / 330),
    ("MSPA-linear", "force [N]", "speed [mm/s]", 1.0, 1e3)])
def test_load_curves_are_plotted_in_the_mechanism_coordinate(name, force, speed,
                                                             force_per_newton, speed_per_mps):
    motor = load_preset(name)
    curves = {1: _curve(1), -1: _curve(-1)}
    figure = plot_load_curves(curves, None, coordinate_of(motor))
    axis = figure.axes[0]
    assert (axis.get_xlabel(), axis.get_ylabel()) == (force, speed)
    x, y = axis.lines[0].get_data()
    assert x[-1] == pytest.approx(1.0 * force_per_newton, rel=1e-3)
    assert y[0] == pytest.approx(0.01 * speed_per_mps, rel=1e-3)


def test_the_datasheet_gives_the_rotary_load_curve_in_torque_and_mrad_per_second():
    motor = load_preset("MSPA-rotary")
    metrics = {"mean_speed": 1.8e-3, "step_size": 1e-6}
    rows = {row[0]: row[1:] for row in datasheet_rows(motor, metrics, {1: _curve(1),
                                                                       -1: _curve(-1)})}
    r = motor.mechanism.radius
    assert rows["no-load angular speed +"][:2] == (pytest.approx(0.01 / r * 1e3), "mrad/s")
    assert rows["blocked torque −"][:2] == (pytest.approx(1.0 * r), "N·m")
