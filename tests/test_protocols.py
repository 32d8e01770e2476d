"""Experiment protocols and tabulated (measured) waveforms."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from stickslip import load_preset, simulate
from stickslip.cli import main
from stickslip.errors import ConfigError, FileFormatError, ResourceLimitError
from stickslip.protocols import Protocol, Step, load_protocol, run_protocol
from stickslip.signals import TabulatedSignal, load_signal, load_waveform, make_signal

MOTOR = load_preset("SPA35XS")
TIME_VARIABLES = ("moving_displacement", "moving_velocity", "friction_force",
                  "bristle_deflection", "voltage", "oscillating_displacement")


def test_two_runs_of_ten_periods_are_one_run_of_twenty():
    # The kernel continues from the last state (contacts, amplifier voltage): no restart
    # transient, the same run to rounding. SPA35XS has a current-limited amplifier.
    assert not MOTOR.amplifier.ideal
    protocol = run_protocol(MOTOR, Protocol([Step.drive(10), Step.drive(10)]))
    single = simulate(MOTOR, periods=20).dataset
    assert protocol.sizes["time"] == single.sizes["time"]
    np.testing.assert_allclose(protocol["time"], single["time"], rtol=0, atol=1e-15)
    for name in TIME_VARIABLES:
        scale = float(np.max(np.abs(single[name].values)))
        np.testing.assert_allclose(protocol[name], single[name], rtol=0, atol=1e-9 * scale,
                                   err_msg=name)
    assert list(protocol["step_periods"].values) == [10, 10]
    first = protocol["step"].values == 0
    assert first.sum() == single.sizes["time"] // 2 + 1


def test_continuing_by_hand_matches_too():
    first = simulate(MOTOR, periods=5)
    second = simulate(MOTOR, periods=5, start=first.final_state)
    single = simulate(MOTOR, periods=10).dataset
    joined = np.concatenate([first.dataset["moving_displacement"].values,
                             second.dataset["moving_displacement"].values[1:]])
    scale = float(np.max(np.abs(joined)))
    np.testing.assert_allclose(joined, single["moving_displacement"], atol=1e-9 * scale)
    assert second.dataset.attrs["start_time"] == pytest.approx(5 * MOTOR.drive.period)


def test_step_travel_adds_up_and_the_motion_is_continuous():
    protocol = Protocol([Step.drive(6), Step.hold("1 ms"), Step.reverse(6),
                         Step.load(4, "constant", force="-0.05 N"),
                         Step.drive(4, "sawtooth", frequency="1 kHz", voltage="120 V")])
    dataset = run_protocol(MOTOR, protocol)
    x = dataset["moving_displacement"].values
    assert float(dataset["step_distance"].sum()) == pytest.approx(x[-1] - x[0], rel=1e-12)
    assert np.all(np.diff(dataset["time"].values) > 0)
    # Step starts and durations tile the time axis.
    ends = dataset["step_start"].values + dataset["step_duration"].values
    np.testing.assert_allclose(ends[:-1], dataset["step_start"].values[1:], rtol=1e-12)
    assert ends[-1] == pytest.approx(float(dataset["time"][-1]), rel=1e-12)
    # No jump at a boundary: the largest change of x across a boundary is no larger than
    # the largest change between neighbouring samples anywhere.
    boundaries = np.nonzero(np.diff(dataset["step"].values))[0]
    assert np.all(np.abs(np.diff(x)[boundaries]) <= np.max(np.abs(np.diff(x))))
    assert list(dataset["step_kind"].values) == ["drive", "hold", "reverse", "load", "drive"]
    assert dataset["step_direction"].values[2] == -1
    assert dataset["step_direction"].values[4] == -1  # a reversal is kept
    assert dataset["step_frequency"].values[4] == 1000.0
    assert dataset["step_mean_speed"].values[0] > 0 > dataset["step_mean_speed"].values[2]


def test_hold_at_zero_slews_at_the_current_limit():
    # From 150 V (x² reversed ends at ΔV) to 0 V the amplifier ramps at I_lim/C:
    # it takes C·ΔV/I_lim (footnote to Eq.1.11) and the current is the limit meanwhile.
    motor = MOTOR.with_drive(MOTOR.drive.reversed())
    dataset = run_protocol(motor, Protocol([Step.drive(2), Step.hold("0.5 ms", "0 V")]))
    hold = dataset.where(dataset["step"] == 1, drop=True)
    time = hold["time"].values - float(dataset["step_start"][1])
    voltage = hold["voltage"].values
    start = float(dataset["voltage"].where(dataset["step"] == 0, drop=True).values[-1])
    ramp = motor.actuator.capacitance * start / motor.amplifier.current_limit
    assert start == pytest.approx(motor.drive.amplitude)
    rate = motor.amplifier.slew_rate(motor.actuator.capacitance)
    inside = time < ramp * (1 - 1e-9)
    np.testing.assert_allclose(voltage[inside], start - rate * time[inside], atol=1e-9 * start)
    assert np.all(voltage[time >= ramp * (1 + 1e-9)] == 0.0)


def test_scan_step_is_the_scanning_sine():
    dataset = run_protocol(MOTOR, Protocol([Step.scan(1, "50 Hz", "100 V")]))
    time = dataset["time"].values
    np.testing.assert_allclose(dataset["command_voltage"], 50.0 * (1 - np.cos(2 * np.pi * 50 *
                                                                                time)),
                               atol=1e-9)


def test_tabulated_sawtooth_is_the_sawtooth():
    # A sawtooth with a dead time is piecewise linear: sampled at its corners it is the same
    # waveform, with the same breakpoints, and gives the same run to rounding.
    a, b, r = 1 / 2000, 0.5e-3, 0.9
    sawtooth = make_signal("sawtooth", frequency=2000, amplitude=150, dead_time=b,
                           slow_phase_fraction=r)
    table = TabulatedSignal(times=(0, r * a, a, a + b), voltages=(0, 150, 0, 0))
    t = np.linspace(0, 3 * (a + b), 2001)
    np.testing.assert_allclose(table.voltage(t), sawtooth.voltage(t), atol=1e-9)
    np.testing.assert_allclose(table.derivative(t), sawtooth.derivative(t), rtol=1e-9)
    np.testing.assert_allclose(table.breakpoints(), sawtooth.breakpoints(), atol=1e-18)
    assert table.peak_slope() == pytest.approx(sawtooth.peak_slope(), rel=1e-9)
    a0, an, bn = table.fourier(8)
    s0, sn, sb = sawtooth.fourier(8)
    np.testing.assert_allclose([a0, *an, *bn], [s0, *sn, *sb], atol=1e-9)
    step = 1e-6
    mine = simulate(MOTOR.with_drive(table), periods=4, step=step).metrics()["mean_speed"]
    reference = simulate(MOTOR.with_drive(sawtooth), periods=4, step=step).metrics()["mean_speed"]
    assert mine == pytest.approx(reference, rel=1e-9)


def test_tabulated_reverse_is_the_voltage_mirror():
    table = TabulatedSignal(times=(0, 1e-3, 2e-3), voltages=(10, 150, 10))
    back = table.reversed()
    t = np.linspace(0, 4e-3, 101)
    np.testing.assert_allclose(back.voltage(t), 160 - table.voltage(t))
    assert back.voltage_range() == table.voltage_range() == (10.0, 150.0)
    assert back.reversed() == table


def test_waveform_csv_with_units(tmp_path):
    path = tmp_path / "scope.csv"
    path.write_text("# scope capture\ntime[ms],voltage[kV]\n0,0\n0.25,0.1\n0.5,0\n")
    signal = load_signal(path)
    assert isinstance(signal, TabulatedSignal)
    assert signal.period == pytest.approx(0.5e-3)
    assert signal.voltage(0.125e-3) == pytest.approx(50.0)
    assert signal.to_dict()["voltages"] == [0.0, 100.0, 0.0]


@pytest.mark.parametrize("text, message", [
    ("t,v,w\n0,0,0\n", r":1: expected the header"),
    ("time[furlong],voltage[V]\n0,0\n1,1\n", r"cannot read|wrong dimension"),
    ("time[s],voltage[V]\n0,0\n1,x\n", r":3: voltage 'x' is not a number"),
    ("time[s],voltage[V]\n0,0\n0,1\n", r":3: time 0 does not increase"),
    ("time[s],voltage[V]\n0,0\n1,nan\n", r":3: voltage must be finite"),
    ("time[s],voltage[V]\n0,0\n1\n", r":3: expected 2 values"),
    ("time[s],voltage[V]\n0,0\n", r"at least 2 samples"),
    ("", r"empty"),
])
def test_waveform_csv_errors_name_the_line(tmp_path, text, message):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(FileFormatError, match=message):
        load_waveform(path)


def test_waveform_outside_the_voltage_range_is_refused():
    table = TabulatedSignal(times=(0, 1e-3), voltages=(-30, 100))
    with pytest.raises(ConfigError, match=r"voltages -30\.\.100 V exceeds the actuator's "
                                          r"voltage range -20\.\.150 V"):
        MOTOR.with_drive(table)


samples = st.lists(st.floats(allow_nan=True, allow_infinity=True, width=64), min_size=0,
                   max_size=8)


@settings(max_examples=200, deadline=None)
@given(times=samples, voltages=samples)
def test_tabulated_signal_is_valid_or_a_config_error(times, voltages):
    try:
        signal = TabulatedSignal(times=times, voltages=voltages)
    except ConfigError as error:
        assert "\n" not in str(error)
        return
    t = np.asarray(signal.times)
    assert np.all(np.diff(t) > 0) and t[0] == 0.0 and math.isfinite(signal.period)
    low, high = signal.voltage_range()
    values = signal.voltage(np.linspace(0, 2 * signal.period, 50))
    assert np.all((values >= low - 1e-9 * abs(low)) & (values <= high + 1e-9 * abs(high)))


def test_protocol_file_round_trip(tmp_path):
    (tmp_path / "wave.csv").write_text("time[us],voltage[V]\n0,0\n450,150\n500,0\n")
    path = tmp_path / "p.toml"
    path.write_text('name = "p"\npreset = "SPA35XS"\n'
                    '[[steps]]\nkind = "drive"\nperiods = 2\nsignal = "wave.csv"\n'
                    '[[steps]]\nkind = "hold"\nduration = "0.2 ms"\nvoltage = "10 V"\n'
                    '[[steps]]\nkind = "load"\nperiods = 1\nload = "spring"\n'
                    'stiffness = "500 N/m"\nposition = "1 mm"\n'
                    '[[steps]]\nkind = "scan"\nperiods = 1\nfrequency = "100 Hz"\n')
    protocol = load_protocol(path)
    assert [s.kind for s in protocol.steps] == ["drive", "hold", "load", "scan"]
    assert protocol.steps[0].signal == str(tmp_path / "wave.csv")
    assert protocol.steps[1].voltage == 10.0
    assert protocol.steps[2].new_load.stiffness == 500.0
    assert protocol.steps[2].new_load.position == pytest.approx(1e-3)
    assert protocol.steps[3].voltage is None
    assert protocol.motor().name == "SPA35XS"


@pytest.mark.parametrize("steps, message", [
    ('[[steps]]\nkind = "jump"\nperiods = 1\n', r"steps\[0\] \(jump\): unknown step kind 'jump'"),
    ('[[steps]]\nkind = "drive"\n', r"steps\[0\] \(drive\): missing 'periods'"),
    ('[[steps]]\nkind = "drive"\nperiods = 0\n', r"periods: must be >= 1"),
    ('[[steps]]\nkind = "drive"\nperiods = 1.5\n', r"periods: expected an integer"),
    ('[[steps]]\nkind = "drive"\nperiods = 1\nfrequency = "2 V"\n', r"wrong dimension"),
    ('[[steps]]\nkind = "hold"\nduration = "-1 ms"\n', r"duration: must be > 0"),
    ('[[steps]]\nkind = "hold"\nperiods = 3\nduration = "1 ms"\n',
     r"unknown key 'periods'; a hold step takes: duration, voltage"),
    ('[[steps]]\nkind = "load"\nperiods = 1\nload = "magnet"\n', r"unknown load kind"),
    ('[[steps]]\nkind = "scan"\nperiods = 1\n', r"missing 'frequency'"),
    ('[[steps]]\nkind = "reverse"\nperiods = 1\ndirection = 1\n', r"unknown key 'direction'"),
    ('colour = "red"\n[[steps]]\nkind = "reverse"\nperiods = 1\n', r"unknown key 'colour'"),
    ('name = "x"\n', r"no \[\[steps\]\]"),
    ('[[steps]\n', r"not valid TOML"),
])
def test_bad_protocol_files_are_one_line_errors(tmp_path, capsys, steps, message):
    path = tmp_path / "bad.toml"
    path.write_text(steps)
    with pytest.raises(ConfigError, match=message) as caught:
        load_protocol(path)
    assert str(caught.value).startswith(str(path)) and "\n" not in str(caught.value)
    assert main(["run", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("stickslip: error:")


def test_a_step_the_motor_refuses_names_the_step():
    with pytest.raises(ConfigError, match=r"steps\[1\] \(drive\): drive amplitude 200 V"):
        run_protocol(MOTOR, Protocol([Step.drive(1), Step.drive(1, voltage="200 V")]))
    with pytest.raises(ConfigError, match=r"steps\[0\] \(hold\).*-50\.\.-50 V"):
        run_protocol(MOTOR, Protocol([Step.hold("1 ms", "-50 V")]))


def test_cli_run_reports_every_step(tmp_path, capsys):
    path = tmp_path / "p.toml"
    path.write_text('[[steps]]\nkind = "drive"\nperiods = 3\n'
                    '[[steps]]\nkind = "reverse"\nperiods = 3\n')
    out = tmp_path / "p.nc"
    assert main(["run", str(path), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "reverse 3 periods" in printed and f"wrote {out}" in printed
    assert main(["run", str(path), "--out", str(out)]) == 2  # no overwrite
    assert "exists" in capsys.readouterr().err


values = st.one_of(st.none(), st.integers(-3, 40), st.floats(allow_nan=True, allow_infinity=True),
                   st.text(max_size=8), st.sampled_from(["2 kHz", "120 V", "1 ms", "-0.1 N",
                                                         "x2", "sawtooth", "0 V", "90 deg"]),
                   st.lists(st.integers(), max_size=2))
raw_steps = st.dictionaries(
    st.sampled_from(["kind", "periods", "signal", "frequency", "voltage", "delay", "direction",
                     "duration", "load", "force", "angle", "stiffness", "position", "colour"]),
    values, max_size=6)


@settings(max_examples=300, deadline=None)
@given(step=raw_steps, kind=st.sampled_from(["drive", "reverse", "hold", "load", "scan", "x"]))
def test_any_step_table_is_a_step_or_a_one_line_error(step, kind):
    from stickslip.protocols import protocol_from_dict

    content = {"steps": [{"kind": kind, **{k: v for k, v in step.items() if v is not None
                                           and k != "kind"}}]}
    try:
        protocol = protocol_from_dict(content)
    except ConfigError as error:
        assert "\n" not in str(error) and str(error).startswith("steps[0]")
        return
    (item,) = protocol.steps
    assert item.kind == kind
    if kind == "hold":
        assert item.duration > 0
    else:
        assert isinstance(item.periods, int) and item.periods >= 1


def test_run_protocol_takes_a_file(tmp_path):
    path = tmp_path / "p.toml"
    path.write_text('[[steps]]\nkind = "drive"\nperiods = 2\n')
    dataset = run_protocol(MOTOR, path)
    assert dataset.sizes["protocol_step"] == 1


EXAMPLES = __import__("pathlib").Path(__file__).resolve().parent.parent / "examples" / "protocols"


def test_the_shipped_example_protocols_run():
    forward = run_protocol(MOTOR, load_protocol(EXAMPLES / "forward_reverse.toml"))
    kinds = list(forward["step_kind"].values)
    assert kinds == ["drive", "hold", "reverse", "drive", "load", "scan"]
    speeds = forward["step_mean_speed"].values
    assert speeds[0] > 0 and speeds[2] < 0 and speeds[3] < 0  # the reversal is kept
    # The sampled x²-delay (50 µs samples, a 45 µs fall at the current limit) moves the motor
    # as the analytic x²-delay with the preset's amplifier does, within 1 %.
    measured = run_protocol(MOTOR, load_protocol(EXAMPLES / "measured.toml"))
    analytic = run_protocol(MOTOR, Protocol([Step.drive(10, voltage="150 V")]))
    assert float(measured["step_mean_speed"][0]) == pytest.approx(
        float(analytic["step_mean_speed"][0]), rel=0.01)
    assert float(measured["step_mean_speed"][1]) < 0


def test_cli_run_json_lists_the_steps(tmp_path, capsys):
    import json

    path = tmp_path / "p.toml"
    path.write_text('[[steps]]\nkind = "drive"\nperiods = 2\n'
                    '[[steps]]\nkind = "hold"\nduration = "1 ms"\nvoltage = "0 V"\n')
    assert main(["run", str(path), "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert [s["kind"] for s in payload["steps"]] == ["drive", "hold"]
    assert payload["steps"][1]["amplitude"] == 0.0 and payload["steps"][1]["signal"] == "tabulated"
    assert payload["steps"][1]["start"] == pytest.approx(2 * MOTOR.drive.period)


def test_impact_mode_continues_with_its_normal_force():
    # With the contact free to open, the normal degree of freedom and the normal contact force
    # are carried over too: 3 + 3 periods are the 6-period run.
    from stickslip.experiments.impact import with_separation

    motor = with_separation(load_preset("SPA-tribometer"), True)
    joined = run_protocol(motor, Protocol([Step.drive(3), Step.drive(3)]))
    single = simulate(motor, periods=6).dataset
    for name in ("moving_displacement", "normal_force", "friction_force"):
        scale = float(np.max(np.abs(single[name].values)))
        np.testing.assert_allclose(joined[name], single[name], rtol=0, atol=1e-9 * scale,
                                   err_msg=name)


def test_the_samples_of_all_steps_together_are_bounded(monkeypatch):
    # Each step alone fits the limit; together they do not: refused before they are joined.
    motor = load_preset("SPA35XS")
    one = simulate(motor, periods=4).dataset.sizes["time"]
    monkeypatch.setenv("STICKSLIP_MAX_STEPS", str(int(1.5 * one)))
    protocol = Protocol([Step.drive(4), Step.drive(4)])
    with pytest.raises(ResourceLimitError, match=r"^protocol steps 0\.\.1: needs .* "
                                                 r"STICKSLIP_MAX_STEPS"):
        run_protocol(motor, protocol)


def test_progress_is_reported_after_each_step():
    reports = []
    protocol = Protocol([Step.drive(2), Step.reverse(2), Step.hold("1 ms")])
    run_protocol(load_preset("SPA35XS"), protocol, progress=lambda d, t: reports.append((d, t)))
    assert reports == [(1, 3), (2, 3), (3, 3)]
