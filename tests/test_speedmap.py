"""Speed map: thresholds, trends, regions, and the resumable sweep engine."""

import dataclasses
import json
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr

from stickslip.config import load_preset
from stickslip.experiments import sweep
from stickslip.experiments.speedmap import speed_map

VOLTAGES = np.linspace(10, 150, 8)


def test_threshold_exists_and_rises_with_preload():
    motor = load_preset("SPA35XS")
    pressed = motor.replace(contact=dataclasses.replace(motor.contact, normal_force=10.0))
    kwargs = dict(frequencies=[300.0], voltages=VOLTAGES, directions=(1,), workers=1,
                  progress=False)
    light = speed_map(motor, **kwargs)["threshold_voltage"].item()
    heavy = speed_map(pressed, **kwargs)["threshold_voltage"].item()
    assert 10 < light < 150  # below it the motor does not move (§2.2.3.2)
    assert heavy > light


def test_speed_grows_linearly_with_frequency_below_resonance():
    # Below the first resonance the step is nearly constant, so speed ∝ frequency (Fig.2.10).
    motor = load_preset("SPA35XS")
    frequencies = np.array([100.0, 200.0, 300.0, 400.0])
    speed = speed_map(motor, frequencies, [150.0], directions=(1,), dead_time=0.0, workers=1,
                      progress=False)["mean_speed"].values[0, :, 0]
    slope, intercept = np.polyfit(frequencies, speed, 1)
    residual = speed - (slope * frequencies + intercept)
    assert slope > 0
    assert np.max(np.abs(residual)) < 0.1 * speed.max()
    assert abs(intercept) < 0.15 * speed.max()


def test_map_dataset_both_directions_and_regions():
    motor = load_preset("SPA35XS")
    frequencies = np.array([500.0, 2300.0, 2900.0])
    dataset = speed_map(motor, frequencies, [60.0, 150.0], workers=1, progress=False)
    assert dataset["mean_speed"].dims == ("direction", "frequency", "voltage")
    forward = dataset["mean_speed"].sel(direction=1).values
    backward = dataset["mean_speed"].sel(direction=-1).values
    assert np.all(forward[:, -1] > 0) and np.all(backward[:, -1] < 0)
    # the asymmetry is (|v+| - |v-|)/mean of the map's own speeds; the preset carries Fig.2.12's
    # actuator asymmetry (10-15 % at 2 kHz + dead time), which stays of that order on the map
    mean = 0.5 * (np.abs(forward) + np.abs(backward))
    np.testing.assert_allclose(dataset["asymmetry"].values,
                               (np.abs(forward) - np.abs(backward)) / mean, rtol=1e-9)
    assert np.all(np.abs(dataset["asymmetry"].values[:, -1]) <= 0.15)
    # 2300 Hz sits on the stuck actuation mode (2302 Hz), 500 Hz does not.
    assert dataset["resonance_region"].values.tolist() == [False, True, False]
    # Partial slip: the moving mass' inertia beats static friction at high frequency and voltage.
    slip = dataset["partial_slip"].values
    assert not slip[0].any() and slip[2, 1]


def count_evaluate(log, cases):
    """Evaluate a chunk, recording which cases were computed (for the resume test)."""
    with open(log, "a") as handle:
        for case in cases:
            handle.write(json.dumps(case) + "\n")
    return [{"value": case["x"] ** 2} for case in cases]


class Interrupt(Exception):
    pass


class InterruptAfter:
    """A backend that stops, as a killed process would, after ``chunks`` chunks."""

    def __init__(self, chunks):
        self.chunks = chunks

    def map(self, function, chunks):
        for index, chunk in enumerate(chunks):
            if index == self.chunks:
                raise Interrupt
            yield index, function(chunk)


def test_interrupted_sweep_resumes_without_lost_or_duplicated_points(tmp_path):
    import functools

    cases = [{"x": float(i)} for i in range(20)]
    store, log = tmp_path / "store.jsonl", tmp_path / "log.jsonl"
    evaluate = functools.partial(count_evaluate, str(log))
    with pytest.raises(Interrupt):
        sweep.run_cases(evaluate, cases, store=store, spec={"n": 20}, chunk_size=3,
                        backend=InterruptAfter(2), progress=False)
    first = [json.loads(line) for line in log.read_text().splitlines()]
    assert len(first) == 6
    log.unlink()
    results = sweep.run_cases(evaluate, cases, store=store, spec={"n": 20}, chunk_size=3,
                              workers=1, progress=False)
    second = [json.loads(line) for line in log.read_text().splitlines()]
    assert sorted(c["x"] for c in first + second) == [c["x"] for c in cases]  # each once
    assert [r["value"] for r in results] == [c["x"] ** 2 for c in cases]
    records = store.read_text().splitlines()[1:]
    assert len(records) == len(cases) == len({json.loads(r)["key"] for r in records})
    with pytest.raises(Exception, match="holds a sweep with other arguments"):
        sweep.run_cases(evaluate, cases, store=store, spec={"n": 21}, progress=False)


@pytest.mark.slow
def test_killed_map_command_resumes_with_the_same_values(tmp_path):
    out = tmp_path / "map.nc"
    argv = [sys.executable, "-m", "stickslip", "map", "--preset", "SPA35XS",
            "--frequencies", "200Hz:2kHz:6", "--voltages", "40V:150V:6", "--workers", "1",
            "--out", str(out), "--quiet"]
    partial = tmp_path / "map.nc.partial.jsonl"
    process = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 60
    while time.time() < deadline:
        if partial.exists() and len(partial.read_text().splitlines()) >= 17:  # 2 chunks done
            break
        time.sleep(0.05)
    process.send_signal(signal.SIGKILL)
    process.wait()
    kept = len(partial.read_text().splitlines()) - 1
    assert 0 < kept < 72 and not out.exists()
    assert subprocess.run(argv).returncode == 0
    assert out.exists() and not partial.exists()
    resumed = xr.open_dataset(out, engine="h5netcdf")
    fresh_out = tmp_path / "fresh.nc"
    assert subprocess.run(argv[:-3] + ["--out", str(fresh_out), "--quiet"]).returncode == 0
    fresh = xr.open_dataset(fresh_out, engine="h5netcdf")
    np.testing.assert_array_equal(resumed["mean_speed"].values, fresh["mean_speed"].values)
    assert np.isfinite(resumed["mean_speed"].values).all()


@pytest.mark.parametrize("argv, message", [
    (["--frequencies", "3kHz:1kHz:5"], "STOP (1kHz) is below START (3kHz)"),
    (["--frequencies", "1kHz:1kHz:5"], "empty range"),
    (["--voltages", "10V:150V:0"], "N must be >= 1"),
    (["--voltages", "10:150"], "expected START:STOP:N"),
    (["--frequencies", "1kg:2kg:3"], "wrong dimension, expected Hz"),
])
def test_map_bad_ranges(capsys, tmp_path, argv, message):
    from stickslip.cli import main

    base = ["map", "--preset", "SPA35XS", "--frequencies", "1kHz:2kHz:2", "--voltages",
            "100V:150V:2", "--out", str(tmp_path / "m.nc")]
    code = main(base + argv)
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and message in err


def test_map_refuses_to_overwrite(capsys, tmp_path):
    from stickslip.cli import main

    out = tmp_path / "m.nc"
    out.write_text("user data")
    code = main(["map", "--preset", "SPA35XS", "--frequencies", "1kHz:2kHz:2", "--voltages",
                 "100V:150V:2", "--out", str(out)])
    assert code == 2 and "exists; pass --overwrite" in capsys.readouterr().err
    assert out.read_text() == "user data"


def test_a_map_no_point_of_which_can_be_simulated_is_refused_with_the_reason(monkeypatch):
    # Each point needs more steps than the limit allows: a one-line error naming the cause
    # instead of a map of NaN written with exit 0.
    from stickslip.errors import ConfigError
    from stickslip.experiments.speedmap import speed_map

    monkeypatch.setenv("STICKSLIP_MAX_STEPS", "100")
    with pytest.raises(ConfigError, match=r"no point of the map could be simulated; .*"
                                          r"STICKSLIP_MAX_STEPS") as error:
        speed_map(load_preset("SPA35XS"), [1000.0, 2000.0], [150.0], directions=(1,),
                  workers=1, progress=False)
    assert "\n" not in str(error.value)
