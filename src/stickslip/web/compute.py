"""What the workbench computes, each a call of the library with its inputs bounded.

Nothing here is physics: a run is :func:`stickslip.simulate.simulate`, the load curve
:func:`stickslip.experiments.loadcurve.load_curve`, the FRF :func:`stickslip.experiments.frf.frf`,
the noise :func:`stickslip.noise.estimate_noise`, the speed map
:func:`stickslip.experiments.speedmap.speed_map` (its resumable store gives the progress); the
results are cut down to what the page plots.
"""

from __future__ import annotations

import tempfile
import threading
from pathlib import Path

import numpy as np

from ..errors import ConfigError, ResourceLimitError

MAX_PERIODS = 400  # drive periods of one run from the page
DEFAULT_PERIODS = 20  # stickslip simulate's default
MAX_CURVE_POINTS = 4000  # samples of a displacement curve sent to the page
MAX_MAP_POINTS = 10
# Drive periods of the page's load curve (one direction): SPA35XS stalls in ~2000 periods
# (~20 s on one core), ~6000 at a 7 N preload (~3 min); longer runs go to stickslip loadcurve.
MAX_LOADCURVE_PERIODS = 3000  # frequencies, and voltages, of the page's speed map
FRF_GRID = "10Hz:20kHz:600log"  # the page's FRF (stickslip frf's range, fewer points)
FIGURE_LOCK = threading.Lock()  # pyplot is not thread-safe: one figure at a time


def checked_periods(value) -> int:
    """Drive periods of a run: an integer in 1..MAX_PERIODS."""
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise ConfigError(f"periods: expected a whole number, got {value!r:.40}")
    try:
        number = float(value)
    except ValueError:
        raise ConfigError(f"periods: expected a whole number, got {value!r:.40}") from None
    if not number.is_integer():
        raise ConfigError(f"periods: expected a whole number, got {value!r:.40}")
    periods = int(number)
    if not 1 <= periods <= MAX_PERIODS:
        raise ResourceLimitError(f"periods: {periods} is outside 1..{MAX_PERIODS}, what one run "
                                 "of the workbench may take; use `stickslip simulate` for more")
    return periods


def _stride(size: int) -> int:
    return max(1, -(-size // MAX_CURVE_POINTS))


def run_summary(motor, result, periods: int) -> dict:
    """The numbers the page shows for a run (SI), and the curves of both masses."""
    dataset = result.dataset
    metrics = result.metrics()
    index = slice(None, None, _stride(dataset.sizes["time"]))
    drive = motor.drive
    return {
        "motor": motor.name, "signal": drive.name, "frequency": drive.frequency,
        "amplitude": drive.amplitude, "dead_time": drive.dead_time,
        "direction": drive.direction, "normal_force": motor.contact.normal_force,
        "periods": periods,
        "metrics": metrics,
        "time": dataset["time"].values[index].tolist(),
        "moving_displacement": dataset["moving_displacement"].values[index].tolist(),
        "oscillating_displacement": dataset["oscillating_displacement"].values[index].tolist(),
    }


def simulate_motor(motor, periods: int, progress=None):
    """:func:`stickslip.simulate.simulate` from rest, ``progress(done, total)`` as it runs."""
    from ..simulate import simulate

    return simulate(motor, periods=periods, progress=progress)


def load_curve_run(motor, direction: int = 1) -> tuple[float, int]:
    """(spring stiffness [N/m], periods) of the page's load curve: the library's default soft
    spring and run length (sized by its pilot run, :func:`expected_blocked_force`), refused
    before the long run when it would exceed MAX_LOADCURVE_PERIODS."""
    from ..experiments.loadcurve import (default_spring_stiffness, expected_blocked_force,
                                         periods_to_stall, unloaded_run)

    unloaded = unloaded_run(motor, direction)
    stiffness = default_spring_stiffness(unloaded)
    periods = periods_to_stall(unloaded, expected_blocked_force(unloaded, stiffness), stiffness)
    if periods > MAX_LOADCURVE_PERIODS:
        raise ResourceLimitError(
            f"load curve: {periods} drive periods to stall against the soft spring, over the "
            f"workbench's {MAX_LOADCURVE_PERIODS}; run `stickslip loadcurve` for this motor")
    return stiffness, periods


def load_curve_summary(motor) -> dict:
    """The load curve of the drive as set (hanging-mode spring test, Fig.6.12/Fig.2.15)."""
    from ..experiments.loadcurve import load_curve

    stiffness, periods = load_curve_run(motor)
    curve = load_curve(motor, 1, spring_stiffness=stiffness, periods=periods)
    return {"force": curve.force, "speed": curve.speed, "power": curve.power,
            "no_load_speed": curve.no_load_speed, "blocked_force": curve.blocked_force,
            "max_power": curve.max_power, "spring_stiffness": curve.spring_stiffness,
            "periods": curve.periods}


def frf_summary(motor) -> dict:
    """Oscillating-mass velocity per volt with the contact stuck (Fig.5.7)."""
    from ..cli.options import read_grid
    from ..experiments.frf import frf

    dataset = frf(motor, read_grid(FRF_GRID, "frequency", "FRF"))
    return {"frequency": dataset["frequency"].values.tolist(),
            "magnitude": dataset["magnitude"].values.tolist(),
            "phase": dataset["phase"].values.tolist(),
            "resonances": np.asarray(dataset.attrs["resonances"]).tolist(),
            "modes": np.asarray(dataset.attrs["modes"]).tolist()}


def noise_summary(motor) -> dict:
    """Relative sound spectrum and A-weighted level of the drive (§6.2, relative dBA)."""
    from ..noise import estimate_noise

    estimate = estimate_noise(motor)
    return {"frequency": estimate.frequencies.tolist(), "pressure": estimate.pressure.tolist(),
            "dba": estimate.dba, "unit": estimate.unit,
            "acoustic_fundamental": estimate.acoustic_fundamental,
            "mean_speed": estimate.mean_speed}


def map_grids(frequencies: str, voltages: str):
    """The speed map's grids (``START:STOP:N``, the command line's grid language), bounded."""
    from ..cli.options import read_grid

    grids = []
    for text, kind, name in ((frequencies, "frequency", "map frequencies"),
                             (voltages, "voltage", "map voltages")):
        if not isinstance(text, str):
            raise ConfigError(f"{name}: expected START:STOP:N, got {text!r:.40}")
        grid = read_grid(text, kind, name)
        if grid.size > MAX_MAP_POINTS:
            raise ResourceLimitError(f"{name}: {grid.size} points, more than the "
                                     f"{MAX_MAP_POINTS} of the workbench's small map; use "
                                     "`stickslip map` for larger ones")
        if not np.all(grid > 0):
            raise ConfigError(f"{name}: every value must be > 0")
        grids.append(grid)
    return grids


def speed_map_summary(motor, frequencies, voltages, job=None) -> dict:
    """Forward steady speed over (frequency, voltage); ``job.report`` follows the store."""
    from ..experiments.speedmap import speed_map

    total = frequencies.size * voltages.size
    with tempfile.TemporaryDirectory(prefix="stickslip-web-map-") as folder:
        store = Path(folder) / "map.jsonl"
        done = threading.Event()

        def follow() -> None:  # the sweep engine appends one line per finished point
            while not done.wait(0.2):
                if job is not None and store.exists():
                    lines = store.read_text(encoding="utf-8").count("\n")
                    job.report(max(0, lines - 1), total)

        watcher = threading.Thread(target=follow, daemon=True)
        watcher.start()
        try:
            dataset = speed_map(motor, frequencies, voltages, directions=(1,), store=store,
                                workers=1, progress=False)
        finally:
            done.set()
            watcher.join()
    speed = dataset["mean_speed"].sel(direction=1).values
    return {"frequency": frequencies.tolist(), "voltage": voltages.tolist(),
            "mean_speed": speed,
            "threshold_voltage": dataset["threshold_voltage"].sel(direction=1).values}


def netcdf_bytes(run) -> bytes:
    """The run's Dataset as netCDF-4 with CF attributes (:func:`stickslip.cf.write_dataset`)."""
    from ..cf import write_dataset

    with tempfile.TemporaryDirectory(prefix="stickslip-web-") as folder:
        target = Path(folder) / "result.nc"
        write_dataset(run.result.dataset, target,
                      f"stickslip simulation of {run.result.motor.name}", what="workbench",
                      metrics=run.result.metrics())
        return target.read_bytes()


def figure_bytes(run) -> bytes:
    """The displacement figure of the run (:func:`stickslip.plotting.plot_displacements`), PNG."""
    with tempfile.TemporaryDirectory(prefix="stickslip-web-") as folder:
        target = Path(folder) / "displacements.png"
        with FIGURE_LOCK:  # written, then released, by plotting.finish
            run.result.plot(target)
        return target.read_bytes()
