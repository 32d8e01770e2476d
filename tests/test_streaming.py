"""Long runs streamed in chunks (stickslip.streaming): the same run as one kept whole, in
constant memory, with full-rate samples only where ``record`` asks."""

import json
import tracemalloc

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from stickslip import load_preset, simulate
from stickslip.cli import main
from stickslip.errors import ConfigError
from stickslip.streaming import Record, parse_record, stream

PERIODS = 24


@pytest.fixture(scope="module")
def motor():
    return load_preset("SPA35XS")


@pytest.fixture(scope="module")
def whole(motor):
    return simulate(motor, PERIODS)


def _close(a, b, rel=1e-9):
    return abs(a - b) <= rel * max(abs(a), abs(b), 1e-300)


@pytest.mark.parametrize("chunk", [1, 5, 7, PERIODS])
def test_streamed_metrics_equal_the_recorded_run(motor, whole, chunk):
    streamed = stream(motor, PERIODS, "none", periods_per_chunk=chunk)
    expected, got = whole.metrics(), streamed.metrics()
    assert expected.keys() == got.keys()
    for key, value in expected.items():
        if isinstance(value, float):
            assert _close(value, got[key]), (key, value, got[key])
        else:
            assert value == got[key], key
    # The position at every period start is the recorded run's, to rounding.
    boundaries = whole.dataset["moving_displacement"].values[::whole.dataset.sizes["time"] // PERIODS]
    np.testing.assert_allclose(streamed.dataset["pattern_displacement"].values, boundaries,
                               rtol=0, atol=1e-12 * np.abs(boundaries).max())
    assert streamed.dataset.sizes["time"] == 0
    np.testing.assert_allclose(streamed.final_state.state, whole.final_state.state, rtol=1e-9,
                               atol=1e-15)


def test_a_window_over_the_whole_run_is_the_whole_run_sample_by_sample(motor, whole):
    streamed = simulate(motor, PERIODS, record=f"window:0:{PERIODS}")
    assert streamed.dataset.sizes["time"] == whole.dataset.sizes["time"]
    chunked = stream(motor, PERIODS, f"window:0:{PERIODS}", periods_per_chunk=5)
    for name, variable in whole.dataset.data_vars.items():
        scale = np.abs(variable.values).max() or 1.0
        np.testing.assert_allclose(chunked.dataset[name].values, variable.values, rtol=0,
                                   atol=1e-9 * scale, err_msg=name)
    np.testing.assert_allclose(chunked.dataset["time"].values, whole.dataset["time"].values,
                               rtol=0, atol=1e-12 * whole.dataset.attrs["period"])


def test_every_n_records_one_pattern_in_n_at_full_rate(motor, whole):
    streamed = stream(motor, PERIODS, "every:5", periods_per_chunk=7)
    period = motor.drive.period
    per = (whole.dataset.sizes["time"] - 1) // PERIODS
    time = streamed.dataset["time"].values
    pattern = np.floor(time / period + 1e-9).astype(int)
    assert set(pattern) == {0, 5, 10, 15, 20}
    assert time.size == 5 * per
    expected = whole.dataset["moving_displacement"].values[(pattern * per)
                                                           + np.tile(np.arange(per), 5)]
    np.testing.assert_allclose(streamed.dataset["moving_displacement"].values, expected,
                               rtol=0, atol=1e-12 * np.abs(expected).max())


def test_a_streamed_run_continues_a_run_exactly(motor):
    first = simulate(motor, 10)
    continued = simulate(motor, 14, start=first.final_state, record="none")
    whole = simulate(motor, 24, record="none")
    steps = np.diff(whole.dataset["pattern_displacement"].values)[10:]
    np.testing.assert_allclose(np.diff(continued.dataset["pattern_displacement"].values), steps,
                               rtol=1e-8, atol=1e-15)
    assert continued.dataset.attrs["start_time"] == pytest.approx(10 * motor.drive.period)


def test_memory_does_not_grow_with_the_patterns(motor):
    peaks = []
    for periods in (20, 120):
        tracemalloc.start()
        stream(motor, periods, "none", periods_per_chunk=10)
        peaks.append(tracemalloc.get_traced_memory()[1])
        tracemalloc.stop()
    # Six times the patterns: only the per-pattern metrics (3 floats each) are added.
    assert peaks[1] < 1.2 * peaks[0] + 100 * 24


@given(st.text(max_size=30))
@settings(max_examples=200, deadline=None)
def test_any_record_text_is_a_record_or_a_config_error(text):
    try:
        record = parse_record(text)
    except ConfigError as error:
        assert "record" in str(error) and "\n" not in str(error)
        return
    assert isinstance(record, Record)
    assert parse_record(str(record)) == record


@given(st.integers(1, 10_000), st.integers(0, 10_000), st.integers(1, 10_000))
@settings(max_examples=100, deadline=None)
def test_recorded_patterns_follow_the_syntax(every, start, length):
    patterns = np.arange(20_001)  # the window may end at the last pattern
    assert np.array_equal(parse_record(f"every:{every}").recorded(patterns),
                          patterns % every == 0)
    window = parse_record(f"window:{start}:{start + length}").recorded(patterns)
    assert window.sum() == length and window[start] and not window[start + length]


def test_bad_record_inputs_are_config_errors(motor):
    with pytest.raises(ConfigError, match="record"):
        simulate(motor, 4, record=3)
    with pytest.raises(ConfigError, match="only 4 patterns"):
        simulate(motor, 4, record="window:4:8")
    with pytest.raises(ConfigError, match="output_every"):
        simulate(motor, 4, record="none", output_every=2)


def test_cli_record(capsys, tmp_path):
    code = main(["simulate", "--periods", "6", "--record", "none", "--json"])
    out, err = capsys.readouterr()
    payload = json.loads(out)
    assert code == 0 and err == "" and payload["record"] == "none"
    assert payload["mean_speed"] > 0
    path = tmp_path / "run.nc"
    assert main(["simulate", "--periods", "6", "--record", "every:3", "--out", str(path),
                 "--quiet"]) == 0
    import xarray as xr

    with xr.open_dataset(path) as written:
        assert written.sizes["pattern"] == 6 and written.sizes["pattern_boundary"] == 7
    capsys.readouterr()
    for bad in ("every:0", "window:3:1", "sometimes"):
        assert main(["simulate", "--periods", "4", "--record", bad]) == 2
        err = capsys.readouterr().err
        assert err.startswith("stickslip: error: --record") and err.count("\n") == 1
