"""Interop: python-control / scipy.signal models, ParaView meshes, CF-annotated datasets."""

import functools
import json
import math
import warnings

import numpy as np
import pytest
import xarray as xr
from hypothesis import given, settings
from hypothesis import strategies as st

from stickslip import load_preset
from stickslip.cli import main
from stickslip.errors import ConfigError

MOTOR = load_preset("SPA35XS")


def _frf_json(capsys, *extra):
    assert main(["frf", "--json", *extra]) == 0
    return json.loads(capsys.readouterr().out)


def test_linear_model_reproduces_stickslip_frf(capsys):
    control = pytest.importorskip("control")
    payload = _frf_json(capsys, "--frequencies", "10Hz:20kHz:400")
    frequency = np.array(payload["frequency"])
    model = MOTOR.linear_model()
    assert model.input_labels == ["voltage"]
    assert "oscillating_velocity" in model.output_labels
    assert model.state_labels[-2:] == ["moving_displacement", "moving_velocity"]
    response = control.frequency_response(model, 2 * np.pi * frequency)
    velocity = model.output_labels.index("oscillating_velocity")
    magnitude = response.magnitude[velocity, 0]
    phase = np.degrees(np.angle(np.exp(1j * response.phase[velocity, 0])))
    np.testing.assert_allclose(magnitude, payload["magnitude"], rtol=1e-9)
    np.testing.assert_allclose(phase, payload["phase"], rtol=0, atol=1e-9 * 180)


def test_linear_model_static_gain_is_the_free_stroke_per_volt():
    # Stuck and unloaded, the moving mass follows the actuator's free stroke (Eq.1.6):
    # the DC gain of voltage -> moving displacement is free_stroke / max_voltage.
    control = pytest.importorskip("control")
    model = MOTOR.linear_model()
    gain = control.dcgain(model)[model.output_labels.index("moving_displacement")]
    expected = MOTOR.actuator.free_stroke / MOTOR.actuator.max_voltage
    assert float(np.squeeze(gain)) == pytest.approx(expected, rel=1e-9)


def test_scipy_and_control_models_agree_in_time():
    control = pytest.importorskip("control")
    from scipy import signal

    model = MOTOR.linear_model()
    system = MOTOR.linear_model("scipy")
    assert system.input_names == ("voltage",) and system.output_names[1] == "oscillating_velocity"
    assert len(system.state_names) == system.A.shape[0]
    time = np.linspace(0, 2e-3, 4001)
    voltage = 75 * (1 - np.cos(2 * np.pi * 1000 * time))
    _, scipy_out, _ = signal.lsim(system, voltage, time)
    response = control.forced_response(model, time, voltage)
    scale = np.max(np.abs(scipy_out), axis=0)
    np.testing.assert_allclose(response.outputs.T, scipy_out, rtol=0, atol=1e-6 * scale.max())
    assert scale[0] > 0


def test_linear_model_names_an_unknown_library():
    with pytest.raises(ConfigError, match="library: unknown 'octave'"):
        MOTOR.linear_model("octave")


def _box_volume(points, cells):
    """Sum of the volumes of straight-edged hexahedra (corners 0-7, VTK order), five tets each."""
    corners = points[cells[:, :8]]
    tets = [(0, 1, 3, 4), (1, 2, 3, 6), (1, 3, 4, 6), (1, 4, 5, 6), (3, 4, 6, 7)]
    volume = 0.0
    for a, b, c, d in tets:
        edges = corners[:, [b, c, d]] - corners[:, [a]]
        volume += np.sum(np.linalg.det(edges)) / 6
    return volume


def test_modes_export_writes_a_vtu_with_the_mode_shapes(tmp_path, capsys):
    meshio = pytest.importorskip("meshio")
    from stickslip.fem.geometries import load_geometry
    from stickslip.fem.solver import frequency_analysis

    from stickslip.fem.export import export_modes, mode_name

    overrides = {"length": "12 mm", "height": "3 mm", "width": "2 mm", "divisions": [4, 1, 1]}
    out = tmp_path / "beam.vtu"
    deck = load_geometry("cantilever", overrides).deck
    modes = frequency_analysis(deck, 3)

    export_modes(deck, modes, out)
    mesh = meshio.read(out)
    assert mesh.points.shape == deck.coordinates.shape
    names = [mode_name(k, f) for k, f in enumerate(modes.frequencies, start=1)]
    assert [n for n in mesh.point_data if n.startswith("mode_")] == names
    for name, shape in zip(names, modes.shapes):
        np.testing.assert_allclose(mesh.point_data[name], shape, rtol=0, atol=1e-12)
    # The element order is right: the hexahedra tile the 12 x 3 x 2 mm box with positive volume.
    cells = mesh.cells_dict["hexahedron20"]
    assert _box_volume(mesh.points, cells) == pytest.approx(12e-3 * 3e-3 * 2e-3, rel=1e-9)
    # The clamped end (x = 0) does not move.
    clamped = np.isclose(mesh.points[:, 0], 0.0)
    assert clamped.any() and np.all(mesh.point_data[names[0]][clamped] == 0.0)


def test_modes_export_cli_and_xdmf(tmp_path, capsys):
    meshio = pytest.importorskip("meshio")
    out = tmp_path / "cantilever.xdmf"
    assert main(["modes", "export", "--geometry", "cantilever", "--modes", "2",
                 "--out", str(out)]) == 0
    assert f"wrote {out}" in capsys.readouterr().out
    mesh = meshio.read(out)
    assert sum(name.startswith("mode_") for name in mesh.point_data) == 2
    assert main(["modes", "export", "--geometry", "cantilever", "--out",
                 str(tmp_path / "x.obj")]) == 2
    assert "writes .vtu/.xdmf" in capsys.readouterr().err


@pytest.mark.parametrize("suffix", [".nc", ".zarr"])
def test_outputs_carry_cf_attributes_read_by_cf_xarray_and_pint(tmp_path, capsys, suffix):
    cf_xarray = pytest.importorskip("cf_xarray")  # noqa: F841 (registers the .cf accessor)
    pint_xarray = pytest.importorskip("pint_xarray")  # noqa: F841
    from stickslip import __version__
    from stickslip.cf import open_dataset

    out = tmp_path / f"run{suffix}"
    assert main(["simulate", "--periods", "3", "--out", str(out)]) == 0
    capsys.readouterr()
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no zarr/xarray warning on read
        dataset = open_dataset(out)
    assert dataset.attrs["Conventions"] == "CF-1.10"
    assert dataset.attrs["source"] == f"stickslip {__version__}"
    assert dataset.attrs["title"] and "simulate" in dataset.attrs["history"]
    assert dataset.attrs["metric_mean_speed_units"] == "m/s"
    assert math.isfinite(dataset.attrs["metric_mean_speed"])
    for name in dataset.variables:
        assert "units" in dataset[name].attrs, name
    assert dataset.cf["time"].name == "time"  # cf-xarray finds the time axis
    assert dataset.cf.axes["T"] == ["time"]
    quantified = dataset.pint.quantify()
    speed = quantified["moving_velocity"].pint.to("mm/s")
    assert str(speed.pint.units) == "millimeter / second"
    np.testing.assert_allclose(speed.pint.magnitude, dataset["moving_velocity"].values * 1e3)


def test_protocol_output_is_cf_and_has_the_step_index(tmp_path, capsys):
    pytest.importorskip("pint_xarray")
    protocol = tmp_path / "p.toml"
    protocol.write_text('[[steps]]\nkind = "drive"\nperiods = 2\n'
                        '[[steps]]\nkind = "hold"\nduration = "0.5 ms"\n')
    out = tmp_path / "p.zarr"
    assert main(["run", str(protocol), "--out", str(out)]) == 0
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        dataset = xr.open_zarr(out, consolidated=True).load()
    assert set(np.unique(dataset["step"].values)) == {0, 1}
    assert list(dataset["step_kind"].values) == ["drive", "hold"]
    assert dataset.attrs["metric_step1_kind"] == "hold"
    assert dataset.attrs["metric_step0_distance"] == pytest.approx(
        float(dataset["step_distance"][0]))
    dataset.pint.quantify()  # every unit string parses


def test_the_protocol_and_interop_checks_pass():
    from stickslip.validation import all_checks

    checks = [c for c in all_checks() if c.topic == "protocols_interop"]
    assert {c.id for c in checks} >= {"protocol-continuation", "tabulated-sawtooth",
                                      "linear-model-dc-gain", "linear-model-vs-frf"}
    for item in checks:
        value = item.compute()
        value = getattr(value, "value", value)
        assert item.within(value), (item.id, value)


@functools.lru_cache(maxsize=1)
def _registry():
    import pint

    return pint.UnitRegistry()  # building one takes ~0.5 s: once per test session


UNITS = [("kHz", "Hz", 1e3), ("mm", "m", 1e-3), ("um", "m", 1e-6), ("gram", "kg", 1e-3),
         ("mN", "N", 1e-3), ("uF", "F", 1e-6), ("ms", "s", 1e-3), ("kV", "V", 1e3)]


@settings(max_examples=200, deadline=None)
@given(magnitude=st.floats(min_value=-1e12, max_value=1e12, allow_nan=False),
       unit=st.sampled_from(UNITS))
def test_a_pint_quantity_is_accepted_where_a_unit_string_is(magnitude, unit):
    from stickslip.units import quantity

    name, si, factor = unit
    registry = _registry()
    value = quantity(registry.Quantity(magnitude, name), si, "x")
    assert value == pytest.approx(quantity(f"{magnitude!r} {name}", si, "x"), rel=1e-12,
                                  abs=1e-300)
    assert value == pytest.approx(magnitude * factor, rel=1e-12, abs=1e-300)


def test_a_wrong_pint_quantity_is_a_unit_error():
    from stickslip.errors import UnitError
    from stickslip.units import quantity

    registry = _registry()
    with pytest.raises(UnitError, match="wrong dimension, expected m"):
        quantity(registry.Quantity(2, "kHz"), "m", "x")
    with pytest.raises(UnitError, match="expected a scalar quantity"):
        quantity(registry.Quantity(np.array([1.0, 2.0]), "m"), "m", "x")
    with pytest.raises(ConfigError, match="must be finite"):
        quantity(registry.Quantity(math.inf, "m"), "m", "x")


def test_result_to_netcdf_is_cf(tmp_path):
    from stickslip import simulate
    from stickslip.cf import open_dataset

    result = simulate(MOTOR, periods=2)
    result.to_netcdf(tmp_path / "r.nc")
    dataset = open_dataset(tmp_path / "r.nc")
    assert dataset.attrs["Conventions"] == "CF-1.10"
    assert dataset.attrs["frequency_units"] == "Hz" and dataset.attrs["frequency"] == 2000.0
    assert dataset.attrs["metric_step_size"] == pytest.approx(result.metrics()["step_size"])
    # Two periods are too few to be steady: the undefined period is left out, never NaN.
    assert dataset.attrs["metric_steady_state"] == 0
    assert "metric_steady_from_period" not in dataset.attrs
    np.testing.assert_array_equal(dataset["moving_displacement"],
                                  result.dataset["moving_displacement"])


@pytest.mark.skipif(__import__("shutil").which("ccx") is None,
                    reason="CalculiX (ccx) is not on PATH: apt-get install calculix-ccx")
def test_modes_export_of_calculix_results_on_their_deck(tmp_path, capsys):
    import subprocess

    meshio = pytest.importorskip("meshio")
    from stickslip.fem.deck import write_inp
    from stickslip.fem.geometries import load_geometry
    from stickslip.fem.importers import read_modes

    deck = load_geometry("cantilever", {"length": "12 mm", "height": "3 mm", "width": "2 mm",
                                        "divisions": [4, 1, 1]}).deck
    path = write_inp(deck, tmp_path / "beam.inp", n_modes=4)
    subprocess.run(["ccx", "-i", "beam"], cwd=tmp_path, check=True, capture_output=True,
                   timeout=120)
    out = tmp_path / "beam.vtu"
    assert main(["modes", "export", str(path), "--results", str(tmp_path / "beam.frd"),
                 "--out", str(out)]) == 0
    capsys.readouterr()
    modes = read_modes(tmp_path / "beam.frd")
    mesh = meshio.read(out)
    shapes = [mesh.point_data[n] for n in mesh.point_data if n.startswith("mode_")]
    assert len(shapes) == len(modes.frequencies) == 4
    rows = {int(node): row for row, node in enumerate(modes.node_ids)}
    order = [rows[int(node)] for node in mesh.point_data["node_id"]]
    for shape, expected in zip(shapes, modes.shapes):
        np.testing.assert_allclose(shape, expected[order], rtol=0, atol=1e-12)
