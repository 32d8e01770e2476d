"""Distributed sweeps give the serial sweep's numbers: the Dask backend and the zarr grid."""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from ..config import load_preset
from . import check

FREQUENCIES = [300.0, 900.0]
VOLTAGES = [60.0, 150.0]
GRID_FREQUENCIES = [600.0]
GRID_VOLTAGES = [50.0, 75.0, 100.0, 125.0, 150.0]  # 10 points: two chunks of the sweep engine


class _Interrupted(Exception):
    pass


class _StopAfterFirst:
    """A serial backend stopped after its first chunk (a killed run)."""

    def map(self, function, chunks):
        for index, chunk in enumerate(chunks):
            if index == 1:
                raise _Interrupted
            yield index, function(chunk)


@check("dask-map-equals-serial", quantity="SPA35XS speed map on a Dask LocalCluster of 2 "
       "worker processes: largest |speed − serial speed|", source="the serial sweep engine on "
       "the same points (same kernel, so bit for bit)", reference=0.0, unit="mm/s", abs_tol=0.0,
       quick=False)
def _():
    from ..experiments.distributed import Dask
    from ..experiments.speedmap import speed_map
    from ..experiments.sweep import use_backend

    motor = load_preset("SPA35XS")
    serial = speed_map(motor, FREQUENCIES, VOLTAGES, workers=1, progress=False)
    with Dask("local", workers=2) as backend, use_backend(backend):
        spread = speed_map(motor, FREQUENCIES, VOLTAGES, progress=False)
    return float(np.max(np.abs(spread["mean_speed"].values - serial["mean_speed"].values)))


@check("zarr-grid-resumed-equals-map", quantity="SPA35XS speed map's zarr grid, written while "
       "an interrupted sweep ran and after its resumption: largest |grid speed − map speed|",
       source="the finished speed map (the sweep's own record)", reference=0.0, unit="mm/s",
       abs_tol=0.0)
def _():
    from ..experiments.speedmap import speed_map
    from ..experiments.sweep import use_backend
    from ..experiments.zarrgrid import speed_map_grid

    import xarray as xr

    motor = load_preset("SPA35XS")
    with tempfile.TemporaryDirectory() as folder:
        store, path = Path(folder) / "map.jsonl", Path(folder) / "map.partial.zarr"
        try:
            with use_backend(_StopAfterFirst()):
                speed_map(motor, GRID_FREQUENCIES, GRID_VOLTAGES, store=store, progress=False,
                          sink=speed_map_grid(path, motor, GRID_FREQUENCIES, GRID_VOLTAGES, (1, -1)))
        except _Interrupted:
            pass
        finished = speed_map(motor, GRID_FREQUENCIES, GRID_VOLTAGES, store=store, workers=1,
                             progress=False,
                             sink=speed_map_grid(path, motor, GRID_FREQUENCIES, GRID_VOLTAGES, (1, -1)))
        grid = xr.open_zarr(path).load()
        if int(grid["computed"].sum()) != grid["computed"].size:
            return float("nan")  # a point missing from the grid: an error outcome
        return float(np.max(np.abs(grid["mean_speed"].values - finished["mean_speed"].values)))
