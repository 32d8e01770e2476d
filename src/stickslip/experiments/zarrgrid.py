"""A chunked zarr store on a sweep's grid, filled as the sweep's chunks finish.

``ZarrGrid(path, coords, variables)`` writes the grid's coordinates, the CF attributes of
:func:`stickslip.cf.annotate` and every variable at its fill value (zarr does not store a chunk
that holds only the fill value, so an empty grid costs its metadata); given to
:func:`~stickslip.experiments.sweep.run_cases` as ``sink``, it then writes each finished chunk's
results at their grid points, and ``computed`` (1 at a finished point) tells a reader watching the
store which points are there. The JSON-lines store of the sweep stays the record a rerun resumes
from: the grid is rebuilt from it at every start, so a chunk file cut by a crash is rewritten.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np
import xarray as xr

from ..errors import OutputExistsError

CHUNK_POINTS = 65_536  # grid points per zarr chunk at most (512 kB of float64)


@dataclass(frozen=True)
class Variable:
    """One variable of the grid: its dtype, fill value, CF attributes and how a sweep result
    gives its value."""

    dtype: str
    fill: float
    attrs: dict
    value: Callable[[dict], float]


class ZarrGrid:
    """The zarr store at ``path`` on the grid ``coords`` (dimension -> (values, attrs), in the
    order of the dimensions), with ``variables`` (name -> :class:`Variable`); a case is placed
    by its value of each dimension (a key of the case dict)."""

    def __init__(self, path, coords: dict, variables: dict, title: str, what: str = "",
                 attrs: dict | None = None):
        from ..cf import annotate

        self.path = Path(path)
        self.title = title
        self.dims = tuple(coords)
        self.variables = dict(variables)
        shape = tuple(len(values) for values, _ in coords.values())
        self._index = [{value: i for i, value in enumerate(np.asarray(values).tolist())}
                       for values, _ in coords.values()]
        data = {name: (self.dims, np.full(shape, v.fill, dtype=v.dtype), v.attrs)
                for name, v in self.variables.items()}
        data["computed"] = (self.dims, np.zeros(shape, dtype="i1"),
                            {"long_name": "1 where the sweep has finished this point"})
        skeleton = annotate(xr.Dataset(data, coords={dim: (dim, np.asarray(values), attrs)
                                                     for dim, (values, attrs) in coords.items()},
                                       attrs=attrs or {}), title, what=what)
        chunks = _chunks(shape)
        encoding = {name: {"chunks": chunks} for name in data}
        self.remove()  # rebuilt from the sweep's record at every start
        skeleton.to_zarr(self.path, mode="w", consolidated=True, zarr_format=2,
                         encoding=encoding)
        import zarr

        self._group = zarr.open_group(str(self.path), mode="r+", zarr_format=2)

    def remove(self) -> None:
        """Delete the store (once the finished map is written); a folder at ``path`` that is not
        such a grid is refused, never deleted."""
        from ..outputs import _remove

        if not self.path.exists():
            return
        try:
            title = xr.open_zarr(self.path, consolidated=True).attrs.get("title")
        except Exception:  # noqa: BLE001 - unreadable as zarr: not ours
            title = None
        if title != self.title:
            raise OutputExistsError(f"{self.path} exists and is not the partial grid of this "
                                    f"sweep; move it away")
        _remove(self.path)

    def __call__(self, cases: list[dict], results: list[dict]) -> None:
        """Write ``results`` at the grid points of ``cases`` (the sweep engine's sink)."""
        if not cases:
            return
        where = tuple(np.array([index[case[dim]] for case in cases])
                      for dim, index in zip(self.dims, self._index))
        for name, variable in self.variables.items():
            values = np.array([variable.value(result) for result in results],
                              dtype=variable.dtype)
            self._group[name].vindex[where] = values
        self._group["computed"].vindex[where] = np.ones(len(cases), dtype="i1")


def _chunks(shape: tuple) -> tuple:
    """Whole trailing axes while they fit CHUNK_POINTS, then a part of the next one."""
    chunks = [1] * len(shape)
    room = CHUNK_POINTS
    for axis in reversed(range(len(shape))):
        take = max(1, min(shape[axis], room))
        chunks[axis] = take
        room = max(1, room // take)
        if take < shape[axis]:
            break
    return tuple(chunks)


def speed_map_grid(path, motor, frequencies, voltages, directions) -> ZarrGrid:
    """The zarr grid of :func:`~stickslip.experiments.speedmap.speed_map`'s sweep (its
    variables per point; the map's derived ones come with the finished map)."""
    nan = math.nan
    coords = {"direction": ([int(d) for d in directions], {}),
              "frequency": (np.asarray(frequencies, dtype=float), {"units": "Hz"}),
              "voltage": (np.asarray(voltages, dtype=float), {"units": "V"})}
    variables = {
        "mean_speed": Variable("f8", nan, {"units": "m/s", "long_name": "steady mean speed"},
                               lambda r: _number(r["mean_speed"])),
        "step_size": Variable("f8", nan, {"units": "m", "long_name": "step per period"},
                              lambda r: _number(r["step_size"])),
        "steady": Variable("i1", 0, {}, lambda r: int(bool(r["steady"]))),
        "amplifier_limited": Variable("i1", 0,
                                      {"long_name": "the amplifier cannot follow this drive"},
                                      lambda r: int(r["status"] == "amplifier")),
    }
    return ZarrGrid(path, coords, variables, f"stickslip speed map of {motor.name} (partial)",
                    what="map", attrs={"motor": motor.name, "signal": motor.drive.name})


def _number(value) -> float:
    return math.nan if value is None else float(value)
