"""Lifetime-test logs: reading, running-in, stable band, drops, failure; mu from acceleration."""

import numpy as np
import pytest

from stickslip.errors import ConfigError, FileFormatError
from stickslip.tribology.lifetime import (
    LifetimeLog,
    compare_tests,
    comparison_table,
    detect_events,
    friction_coefficient_from_acceleration,
    plot_lifetime,
    read_lifetime_log,
    synthetic_lt1_speed,
)

RUNNING_IN_END = 5e4  # cycles, where the synthetic rise ends
DROP = 3e5  # cycles, where the synthetic drop is placed


def fig_4_16_speed(cycles, seed=0, noise=0.4e-3):
    """A log shaped like Fig.4.16 (LT1) [m/s]: 15 -> 20 mm/s over the first 5e4 cycles, slow fall
    back to 15 mm/s, a sudden drop to 10 mm/s at 3e5 cycles, stable until 1e6, noise."""
    return synthetic_lt1_speed(cycles, seed, noise, running_in_end=RUNNING_IN_END, drop=DROP)


def fig_4_16_log(seed=0, samples=1000):
    cycles = np.linspace(1e3, 1e6, samples)
    speed = fig_4_16_speed(cycles, seed)
    columns = {"speed_forward": speed, "speed_backward": -0.9 * speed}
    return LifetimeLog(f"LT1-{seed}", cycles, columns)


@pytest.mark.parametrize("seed", range(5))
def test_fig_4_16_running_in_and_drop_found_within_10_percent(seed):
    events = detect_events(fig_4_16_log(seed))
    assert events.running_in_end == pytest.approx(RUNNING_IN_END, rel=0.10)
    assert len(events.drops) == 1
    assert events.drops[0] == pytest.approx(DROP, rel=0.10)
    assert events.failure is None
    # Stable phase between running-in and drop: 15-20 mm/s of speed_forward, 0.95 of it as mean.
    assert 0.95 * 15e-3 < events.stable_level < 0.95 * 20e-3
    assert events.stable_low < events.stable_level < events.stable_high


def test_log_spaced_samples_find_the_same_events():
    cycles = np.logspace(2, 6, 400)
    log = LifetimeLog("log-spaced", cycles, {"speed": fig_4_16_speed(cycles, seed=7)})
    events = detect_events(log)
    assert events.running_in_end == pytest.approx(RUNNING_IN_END, rel=0.10)
    assert events.drops and events.drops[0] == pytest.approx(DROP, rel=0.10)


def test_flat_log_has_no_running_in_drop_or_failure():
    cycles = np.linspace(1e3, 1e6, 800)
    speed = 20e-3 + np.random.default_rng(1).normal(0.0, 0.4e-3, cycles.size)
    events = detect_events(LifetimeLog("flat", cycles, {"speed": speed}))
    assert events.running_in_end == cycles[0]
    assert events.drops == () and events.failure is None
    assert events.stable_level == pytest.approx(20e-3, rel=0.01)
    # +/- 2 robust standard deviations of 0.4 mm/s noise.
    assert events.stable_high - events.stable_low == pytest.approx(4 * 0.4e-3, rel=0.15)


def test_stalled_motor_is_a_failure_with_one_drop():
    # Like LT1's first trial, which failed before 1e5 cycles.
    cycles = np.linspace(1e2, 1e5, 500)
    speed = np.where(cycles < 6e4, 18e-3, 0.0)
    speed = speed + np.random.default_rng(2).normal(0.0, 0.3e-3, cycles.size)
    events = detect_events(LifetimeLog("stall", cycles, {"speed": speed}))
    assert events.failure == pytest.approx(6e4, rel=0.05)
    assert len(events.drops) == 1 and events.drops[0] == pytest.approx(6e4, rel=0.05)
    assert events.stable_level == pytest.approx(18e-3, rel=0.02)


def test_repeated_drops_are_each_found():
    # LT3 (Fig.4.23): sudden decreases appear repeatedly after 5e6 cycles.
    cycles = np.linspace(1e4, 1e7, 2000)
    speed = np.full(cycles.size, 20e-3)
    for drop in (5e6, 7e6, 9e6):
        speed = speed - 4e-3 * (cycles >= drop)
    speed = speed + np.random.default_rng(3).normal(0.0, 0.3e-3, cycles.size)
    events = detect_events(LifetimeLog("LT3", cycles, {"speed": speed}), drop_fraction=0.15)
    assert len(events.drops) == 3
    assert np.allclose(events.drops, (5e6, 7e6, 9e6), rtol=0.02)


def test_compare_tests_side_by_side():
    events = compare_tests([fig_4_16_log(0), fig_4_16_log(1)])
    table = comparison_table(events)
    lines = table.splitlines()
    assert len(lines) == 3 and "running-in end" in lines[0]
    assert "LT1-0" in lines[1] and "mm/s" in lines[1]


def test_plot_writes_a_png(tmp_path):
    log = fig_4_16_log(0)
    cycles = log.cycles
    log.columns["friction_coefficient"] = 0.4 + 0.1 * (cycles > DROP)
    target = plot_lifetime([log], [detect_events(log)], tmp_path / "lt1.png", log_x=True)
    assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def write(tmp_path, text, name="log.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_csv_units_in_headers_are_converted_to_si(tmp_path):
    path = write(
        tmp_path,
        "# LT1 monitoring\ncycles,speed_forward[mm/s],speed_backward [mm/s],force[N],temperature\n"
        "0,15,-14,5,21\n1000,16,-15,5,21\n2000,,-15.5,5,22\n",
    )
    log = read_lifetime_log(path)
    assert np.array_equal(log.cycles, [0, 1000, 2000])
    assert np.allclose(log.columns["speed_forward"][:2], [15e-3, 16e-3])
    assert np.isnan(log.columns["speed_forward"][2])
    assert np.allclose(log.columns["speed_backward"], [-14e-3, -15e-3, -15.5e-3])
    assert "temperature" not in log.columns
    assert log.name == "log"


@pytest.mark.parametrize(
    "text, message",
    [
        ("speed\n1\n2\n", "log.csv:1: no 'cycles' column"),
        (
            "cycles,speed\n0,1\n10,1\n10,1\n",
            "log.csv:4: column 'cycles' must be strictly increasing",
        ),
        ("cycles,speed\n0,1\n10,fast\n", "log.csv:3: column 'speed': 'fast' is not a number"),
        ("cycles[mm],speed\n0,1\n", "log.csv:1: column 'cycles[mm]': takes no unit"),
    ],
)
def test_bad_logs_name_the_column_and_line(tmp_path, text, message):
    with pytest.raises(FileFormatError) as error:
        read_lifetime_log(write(tmp_path, text))
    assert message in str(error.value)
    assert "\n" not in str(error.value)


def test_a_speed_unit_of_the_wrong_dimension_names_the_column(tmp_path):
    with pytest.raises(ConfigError, match=r"log.csv:1: column 'speed\[mm\]'.*wrong dimension"):
        read_lifetime_log(write(tmp_path, "cycles,speed[mm]\n0,1\n"))


def test_missing_log_file(tmp_path):
    with pytest.raises(FileFormatError, match="no such file"):
        read_lifetime_log(tmp_path / "absent.csv")


def synthetic_acceleration(mu, moving_mass=36e-3, normal_force=5.0, noise=0.1, periods=8, seed=0):
    """Moving-mass acceleration of the tribometer (Table 3.2 timing: 1.25 ms ramp, 5 ms period).

    Stick during the ramp: the moving mass follows the oscillating mass (small, smooth
    acceleration); slip after the snap-back: a plateau at -mu F_N / m for 1.4 ms; a short forward
    slip at the start of the ramp at +mu F_N / m; then rest. Gaussian noise of ``noise`` times
    the plateau level.
    """
    plateau = mu * normal_force / moving_mass
    time = np.arange(0.0, periods * 5e-3, 1e-6)
    phase = time % 5e-3
    acceleration = 0.3 * plateau * np.sin(2 * np.pi * phase / 1.25e-3) * (phase < 1.25e-3)
    acceleration[phase < 0.04e-3] = plateau
    acceleration[(phase >= 1.25e-3) & (phase < 2.65e-3)] = -plateau
    rng = np.random.default_rng(seed)
    return time, acceleration + rng.normal(0.0, noise * plateau, time.size)


@pytest.mark.parametrize("mu", [0.3, 0.4, 0.5])
def test_friction_coefficient_from_acceleration_plateaus(mu):
    time, acceleration = synthetic_acceleration(mu)
    estimate = friction_coefficient_from_acceleration(time, acceleration, 36e-3, 5.0)
    assert estimate.friction_coefficient == pytest.approx(mu, rel=0.02)
    # 8 slip plateaus after the snap-back and 8 short forward slips; stick phases are not counted.
    assert estimate.plateau_coefficients.size == 16
    assert np.allclose(estimate.plateau_coefficients, mu, rtol=0.05)
    long = estimate.plateau_ends - estimate.plateau_starts > 1e-3
    assert np.count_nonzero(long) == 8


def test_friction_coefficient_without_plateau_is_an_error():
    time = np.linspace(0.0, 1e-2, 5000)
    with pytest.raises(ConfigError, match="no slip plateau"):
        friction_coefficient_from_acceleration(
            time, 50 * np.sin(2 * np.pi * 300 * time), 36e-3, 5.0
        )
    with pytest.raises(ConfigError, match="normal_force"):
        friction_coefficient_from_acceleration(time, time, 36e-3, 0.0)


def test_the_shipped_sample_log_is_the_seeded_generator(tmp_path):
    from stickslip.tribology.lifetime import SAMPLE_LOG, synthetic_lt1_log, write_sample_log

    shipped = read_lifetime_log(SAMPLE_LOG)
    fresh = read_lifetime_log(write_sample_log(tmp_path / "sample.csv"))
    np.testing.assert_array_equal(shipped.cycles, fresh.cycles)
    np.testing.assert_array_equal(shipped.columns["speed_forward"], fresh.columns["speed_forward"])
    generated = synthetic_lt1_log()
    np.testing.assert_allclose(shipped.columns["speed_forward"],
                               generated.columns["speed_forward"], atol=5e-8)  # 4 decimals
    assert "SYNTHETIC" in SAMPLE_LOG.read_text().splitlines()[0]


def test_lifetime_command_without_a_file_analyses_the_sample(capsys):
    import json

    from stickslip.cli import main
    from stickslip.tribology import lifetime

    assert main(["tribology", "lifetime", "--json"]) == 0
    (test,) = json.loads(capsys.readouterr().out)["tests"]
    # Fig.4.16: running-in over the first 3e4 cycles, the drop just before 3e5 cycles.
    assert test["running_in_end"] == pytest.approx(lifetime.LT1_RUNNING_IN_END, rel=0.10)
    assert test["drops"] == [pytest.approx(lifetime.LT1_DROP, rel=0.05)]
    assert test["failure"] is None
    assert main(["tribology", "lifetime", "--sample", "--json"]) == 0
    assert len(json.loads(capsys.readouterr().out)["tests"]) == 1
