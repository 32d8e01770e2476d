"""CF attributes on the Datasets stickslip writes (netCDF-4 and zarr), for other tools.

Every file gets ``Conventions = "CF-1.10"``, a ``title``, a ``history`` line (UTC time, the
stickslip version and what made it), ``source = "stickslip <version>"``; every variable and
coordinate a ``units`` attribute (``"1"`` for a dimensionless one, as UDUNITS writes it) that
pint and cf-xarray read; ``time`` the standard name and axis CF gives it. Run metrics are stored
as global attributes ``metric_<name>`` (SI, the unit in ``metric_<name>_units`` where known);
a numeric global attribute with a unit gets ``<name>_units`` too (``frequency_units = "Hz"``).
"""

from __future__ import annotations

import datetime
import math
from pathlib import Path

import numpy as np
import xarray as xr

from .errors import ConfigError

CONVENTIONS = "CF-1.10"
DATASET_SUFFIXES = (".nc", ".zarr")

# SI units of the metrics stickslip computes (metrics.summary and the experiments).
METRIC_UNITS = {
    "mean_speed": "m/s", "step_size": "m", "free_oscillation_frequency": "Hz",
    "peak_current": "A", "peak_housing_force": "N", "delay_after_slip": "s",
    "separations_per_period": "1", "duration": "s", "distance": "m", "stuck_fraction": "1",
}

# SI units of the global attributes stickslip's Datasets carry (simulate.to_dataset, frf, ...).
ATTRIBUTE_UNITS = {
    "frequency": "Hz", "amplitude": "V", "dead_time": "s", "period": "s", "step": "s",
    "normal_force": "N", "free_oscillation_frequency": "Hz", "start_time": "s",
    "resonances": "Hz", "modes": "Hz",
}

# Units of the variables that carry none of their own: indices and counts.
_DIMENSIONLESS = "1"


def _version() -> str:
    from . import __version__

    return __version__


def attribute_value(value):
    """A value netCDF and zarr can store as an attribute (bool -> int, None -> skipped)."""
    if value is None:
        return None
    if isinstance(value, (bool, np.bool_)):
        return int(value)
    if isinstance(value, (np.integer, int)):
        return int(value)
    if isinstance(value, (np.floating, float)):
        return float(value)
    if isinstance(value, str):
        return value
    if isinstance(value, (list, tuple, np.ndarray)):
        items = [attribute_value(v) for v in np.asarray(value).ravel().tolist()]
        return items if None not in items else None
    return str(value)


def annotate(dataset: xr.Dataset, title: str, *, what: str = "", metrics: dict | None = None
             ) -> xr.Dataset:
    """A copy of ``dataset`` with the CF attributes described in the module docstring."""
    annotated = dataset.copy()
    version = _version()
    stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    previous = str(annotated.attrs.get("history", ""))
    line = f"{stamp} stickslip {version}" + (f": {what}" if what else "")
    attrs = {}
    for key, value in annotated.attrs.items():
        stored = attribute_value(value)
        if stored is not None:
            attrs[key] = stored
            if key in ATTRIBUTE_UNITS and not isinstance(stored, str):
                attrs[f"{key}_units"] = ATTRIBUTE_UNITS[key]
    attrs.update({"Conventions": CONVENTIONS, "title": title,
                  "history": f"{previous}\n{line}" if previous else line,
                  "source": f"stickslip {version}"})
    for name, value in (metrics or {}).items():
        stored = attribute_value(value)
        if stored is None or (isinstance(stored, float) and not math.isfinite(stored)):
            continue  # an undefined metric is left out, never written as NaN
        attrs[f"metric_{name}"] = stored
        if name in METRIC_UNITS:
            attrs[f"metric_{name}_units"] = METRIC_UNITS[name]
    annotated.attrs = attrs
    for name in list(annotated.variables):
        variable = annotated[name]
        if "units" not in variable.attrs and variable.dtype.kind in "biuf":
            variable.attrs["units"] = _DIMENSIONLESS
        if variable.dtype.kind in "bO":  # netCDF has no bool; text as fixed strings
            annotated[name] = variable.astype(int if variable.dtype.kind == "b" else str)
            annotated[name].attrs.update(variable.attrs)
    if "time" in annotated.variables:
        annotated["time"].attrs.update({"standard_name": "time", "axis": "T"})
    return annotated


def write_dataset(dataset: xr.Dataset, path, title: str, *, what: str = "",
                  metrics: dict | None = None) -> Path:
    """Write ``dataset`` with CF attributes to ``path``: ``.nc`` (netCDF-4) or ``.zarr``.

    Written atomically (:func:`stickslip.outputs.write_dataset`); a zarr store in format 2 with
    consolidated metadata, which every reader (xarray, zarr 2 and 3) opens without a warning.
    """
    target = Path(path)
    if target.suffix not in DATASET_SUFFIXES:
        raise ConfigError(f"{target}: unknown format {target.suffix!r}; use .nc or .zarr")
    from .outputs import write_dataset as write_atomically

    return write_atomically(annotate(dataset, title, what=what, metrics=metrics), target)


def to_netcdf(dataset: xr.Dataset, path, title: str, metrics: dict | None = None) -> Path:
    """:func:`write_dataset` without the suffix check (netCDF-4 unless the path ends ``.zarr``)."""
    from .outputs import write_dataset as write_atomically

    return write_atomically(annotate(dataset, title, metrics=metrics), path)


def open_dataset(path) -> xr.Dataset:
    """Open a Dataset stickslip wrote (netCDF-4 or consolidated zarr), loaded into memory."""
    source = Path(path)
    if source.suffix == ".zarr":
        return xr.open_zarr(source, consolidated=True).load()
    with xr.open_dataset(source, engine="h5netcdf") as dataset:
        return dataset.load()
