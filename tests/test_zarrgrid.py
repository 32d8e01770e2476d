"""A sweep's zarr grid, written while the sweep runs: what is there matches the record, a rerun
fills the rest, the finished map replaces it."""

import json

import numpy as np
import pytest
import xarray as xr

from stickslip.config import load_preset
from stickslip.errors import OutputExistsError
from stickslip.experiments import sweep
from stickslip.experiments.speedmap import speed_map
from stickslip.experiments.zarrgrid import CHUNK_POINTS, _chunks, speed_map_grid
from test_speedmap import Interrupt, InterruptAfter  # a serial backend stopped after N chunks

FREQUENCIES = [300.0, 700.0, 1100.0]
VOLTAGES = [50.0, 100.0, 150.0]


def test_the_grid_holds_the_finished_points_while_the_sweep_runs(tmp_path):
    motor = load_preset("SPA35XS")
    store, path = tmp_path / "map.jsonl", tmp_path / "map.partial.zarr"
    args = (motor, FREQUENCIES, VOLTAGES)
    with pytest.raises(Interrupt), sweep.use_backend(InterruptAfter(1)):
        speed_map(*args, store=store, progress=False,
                  sink=speed_map_grid(path, motor, FREQUENCIES, VOLTAGES, (1, -1)))
    partial = xr.open_zarr(path).load()
    records = [json.loads(line) for line in store.read_text().splitlines()[1:]]
    # One chunk of the sweep engine: whole rows of voltages (continuation), three rows of three.
    assert int(partial["computed"].sum()) == len(records) == 9
    for record in records:
        case = record["case"]
        point = partial.sel(direction=case["direction"], frequency=case["frequency"],
                            voltage=case["voltage"])
        assert int(point["computed"]) == 1
        assert float(point["mean_speed"]) == record["result"]["mean_speed"]
    assert np.isnan(partial["mean_speed"].where(partial["computed"] == 0)).all()
    assert partial.attrs["Conventions"] == "CF-1.10" and partial["frequency"].attrs["units"] == "Hz"
    assert partial["mean_speed"].attrs["units"] == "m/s"

    finished = speed_map(*args, store=store, progress=False, workers=1,
                         sink=speed_map_grid(path, motor, FREQUENCIES, VOLTAGES, (1, -1)))
    full = xr.open_zarr(path).load()
    assert int(full["computed"].sum()) == full["computed"].size  # the record, then the rest
    np.testing.assert_array_equal(full["mean_speed"].values, finished["mean_speed"].values)
    np.testing.assert_array_equal(full["steady"].values.astype(bool), finished["steady"].values)


def test_a_foreign_folder_at_the_grid_path_is_never_deleted(tmp_path):
    path = tmp_path / "map.zarr.partial.zarr"
    path.mkdir()
    (path / "notes.txt").write_text("mine")
    with pytest.raises(OutputExistsError, match="not the partial grid"):
        speed_map_grid(path, load_preset("SPA35XS"), FREQUENCIES, VOLTAGES, (1,))
    assert (path / "notes.txt").read_text() == "mine"


def test_map_command_streams_into_zarr_and_replaces_it_by_the_finished_map(tmp_path):
    from stickslip.cli import main

    out = tmp_path / "map.zarr"
    assert main(["map", "--frequencies", "300Hz:900Hz:3", "--voltages", "60V:150V:3",
                 "--out", str(out), "--workers", "1", "--quiet"]) == 0
    assert sorted(p.name for p in tmp_path.iterdir() if not p.name.startswith(".")) == ["map.zarr"]
    written = xr.open_zarr(out)
    assert {"mean_speed", "threshold_voltage", "asymmetry"} <= set(written.data_vars)


@pytest.mark.parametrize("shape", [(2, 100, 100), (2, 1000, 500), (1, 1, 7), (3, 70000, 1)])
def test_chunks_cover_the_grid_within_the_bound(shape):
    chunks = _chunks(shape)
    assert all(1 <= c <= s for c, s in zip(chunks, shape))
    assert np.prod(chunks) <= max(CHUNK_POINTS, shape[-1])
