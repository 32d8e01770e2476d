"""The option language shared by every command (cli/options.py): same names, defaults, help,
errors and output reports everywhere, parametrised over the commands."""

import argparse
import functools
import json
import math
import re
from importlib import resources

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from stickslip.cli import build_parser, main
from stickslip.cli import options
from stickslip.errors import ConfigError, UnitError
from stickslip.limits import GRID_POINTS

PAIR = ["--geometry", "cylinder", "--radius", "30mm", "--length", "10mm", "--pair",
        "composite/ti6al4v"]

# Every command with the arguments it needs to start ("{tmp}" is a fresh folder).
SPEC = str(resources.files("stickslip") / "data" / "specs" / "tribometer.toml")
PLATFORM = str(resources.files("stickslip") / "data" / "platforms" / "MSPA-3dof.toml")
REQUIRED = {
    ("simulate",): ["--periods", "2"],
    ("presets",): [],
    ("compile",): [],
    ("map",): ["--frequencies", "2kHz:2kHz:1", "--voltages", "150V:150V:1", "--directions", "1",
               "--workers", "1", "--out", "{tmp}/map.nc"],
    ("loadcurve",): [],
    ("frf",): ["--frequencies", "1kHz:10kHz:40log"],
    ("admittance",): [],
    ("datasheet",): ["--out", "{tmp}/sheet"],
    ("noise",): ["--periods", "2"],
    ("signals", "compare"): ["--no-forces", "--periods", "2", "--signal", "x2"],
    ("signals", "optimise"): ["--budget", "2", "--population", "2", "--periods", "2",
                              "--workers", "1", "--out", "{tmp}/search"],
    ("contact", "hertz"): PAIR,
    ("tribology", "lifetime"): ["{tmp}/log.csv"],
    ("tribology", "circuit"): ["LT1"],
    ("modes", "import"): ["{tmp}/job.dat", "--out", "{tmp}/modes.json"],
    ("modes", "fem"): ["--geometry", "cantilever", "--out", "{tmp}/modes.json"],
    ("modes", "cempf"): ["{tmp}/modes.json"],
    ("identify",): ["{tmp}/targets.toml", "--out", "{tmp}/fit"],
    ("design",): [SPEC, "--check"],
    ("validate",): ["--quick", "--only", "cli-frf-default-grid-first-resonance", "--out",
                    "{tmp}/report"],
    ("run",): ["{tmp}/protocol.toml"],
    ("scan",): ["--frequency", "20Hz"],
    ("capacity",): ["--loads", "0:0.1N:2", "--periods", "2"],
    ("power",): [],
    ("wear",): ["--force", "5N", "--distance", "2km", "--wear-rate", "1e-15m^3/N/m"],
    ("serve",): ["--port", "0"],
    ("modes", "export"): ["--geometry", "cantilever", "--out", "{tmp}/modes.vtu"],
    ("fmu", "export"): ["--out", "{tmp}/motor.fmu"],
    ("control", "position"): ["--target", "5um"],
    ("control", "tribotronic"): ["--preset", "SPA-tribometer", "--cycles", "1e4"],
    ("control", "track"): ["--preset", "US-SPA", "--blocks", "1", "--cycles-per-block", "20"],
    ("platform",): [PLATFORM, "--target", "1um,0urad,0urad", "--calibration-periods", "2"],
    ("ultrasonic", "tune"): ["--preset", "US-SPA", "--amplitudes", "2.78um,2.76um"],
    ("ultrasonic", "size"): ["--bounds", "0.33mm,0.39mm"],
    ("ultrasonic", "heat"): ["--preset", "US-SPA"],
}
MOTOR = [c for c in REQUIRED if c[0] in ("simulate", "map", "loadcurve", "frf", "admittance",
                                         "datasheet", "noise", "signals", "contact", "identify",
                                         "run", "scan", "capacity", "power", "fmu",
                                         "control")]
DRIVE = [("simulate",), ("loadcurve",), ("noise",), ("signals", "compare"), ("power",)]
SIGNAL = DRIVE + [("map",)]
PLOT = [c for c in REQUIRED if c not in (("presets",), ("compile",), ("datasheet",),
                                         ("signals", "optimise"),
                                         ("contact", "hertz"), ("validate",), ("identify",), ("design",),
                                         ("modes", "import"), ("modes", "fem"),
                                         ("modes", "export"), ("run",), ("scan",),
                                         ("capacity",), ("power",), ("wear",),
                                         ("fmu", "export"), ("serve",),
                                         ("ultrasonic", "size"))]
JSON = [c for c in REQUIRED
        if c not in (("datasheet",), ("tribology", "circuit"), ("validate",),
                     ("modes", "export"), ("serve",))]
# Cheap enough to run to the end in the suite (< ~1 s each once compiled).
CHEAP = [("simulate",), ("frf",), ("admittance",), ("noise",),
         ("signals", "compare"), ("map",), ("tribology", "circuit")]


def leaf_commands(parser, prefix=()):
    subparsers = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    if not subparsers:
        return [prefix]
    return [leaf for name, sub in subparsers[0].choices.items()
            for leaf in leaf_commands(sub, prefix + (name,))]


@functools.lru_cache(maxsize=None)
def command_parser(command):
    parser = build_parser()
    for name in command:
        action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
        parser = action.choices[name]
    return parser


def option(command, flag):
    actions = [a for a in command_parser(command)._actions if flag in a.option_strings]
    return actions[0] if actions else None


def argv(command, tmp_path, *extra):
    return [*command, *(a.replace("{tmp}", str(tmp_path)) for a in REQUIRED[command]), *extra]


def run(capsys, *arguments):
    try:
        code = main(list(arguments))
    except SystemExit as exit:  # argparse's own errors
        code = exit.code
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_the_table_covers_every_command():
    assert sorted(leaf_commands(build_parser())) == sorted(REQUIRED)


# -- the same options, with the same help, everywhere ------------------------------------------
@pytest.mark.parametrize("flag", ["--preset", "--config"])
def test_motor_options_are_the_same_in_every_motor_command(flag):
    helps = {option(c, flag).help for c in MOTOR}
    assert len(helps) == 1 and None not in helps
    assert "SPA35XS" in option(("simulate",), "--preset").help


@pytest.mark.parametrize("flag", ["--frequency", "--voltage", "--delay", "--direction"])
def test_drive_options_are_the_same_in_every_drive_command(flag):
    actions = [option(c, flag) for c in DRIVE]
    assert all(a is not None for a in actions)
    assert len({(a.help, a.metavar, a.default, a.choices) for a in actions}) == 1


def test_signal_option_is_one_form_everywhere():
    for command in SIGNAL:
        action = option(command, "--signal")
        assert action.metavar == "NAME|FILE" and action.nargs == "+"
    assert option(("signals", "compare"), "--signals") is None


@pytest.mark.parametrize("flag", ["--json", "--overwrite", "--quiet"])
def test_output_flags_are_the_same_everywhere(flag):
    actions = [a for a in (option(c, flag) for c in REQUIRED) if a is not None]
    assert len(actions) >= 5 and len({a.help for a in actions}) == 1
    if flag == "--json":
        assert all(option(c, flag) is not None for c in JSON)


def test_plot_lists_the_formats_it_writes():
    for command in PLOT:
        assert "(.png/.svg/.pdf)" in option(command, "--plot").help, command


# -- same defaults ---------------------------------------------------------------------------
@pytest.mark.parametrize("command", [c for c in CHEAP + [("contact", "hertz")] if c in MOTOR])
def test_no_motor_given_is_spa35xs(capsys, tmp_path, command):
    code, default, err = run(capsys, *argv(command, tmp_path, "--json"))
    assert code == 0, err
    again = ["--overwrite"] if option(command, "--overwrite") else []
    code, named, err = run(capsys, *argv(command, tmp_path, "--json", *again,
                                         "--preset", "SPA35XS"))
    assert code == 0, err
    assert json.loads(default) == json.loads(named)


@functools.lru_cache(maxsize=None)
def spa35xs():
    from stickslip.config import load_preset

    return load_preset("SPA35XS")


def _drive_of(command, *arguments):
    args = command_parser(command).parse_args([*arguments])
    return [s.to_dict() for s in options.drive_signals(spa35xs(), args)]


@pytest.mark.parametrize("arguments", [
    [],
    ["--frequency", "800Hz"],
    ["--signal", "x2", "--frequency", "2kHz"],
    ["--signal", "qst3", "--voltage", "100V", "--delay", "0.2ms", "--direction", "-1"],
    ["--signal", "x2-delay", "--frequency", "1kHz"],
])
def test_the_same_drive_options_give_the_same_drive_in_every_command(arguments):
    drives = [_drive_of(c, *arguments) for c in DRIVE]
    assert all(d == drives[0] for d in drives)


def test_the_default_drive_is_the_motors_own_with_its_dead_time():
    own = spa35xs().drive.to_dict()
    assert own["dead_time"] == pytest.approx(0.5e-3)  # the preset's (assumption, Fig.6.9 c)
    for command in DRIVE:
        assert _drive_of(command) == [own]
    # A name is the registered signal: its own dead time (one pattern for the -delay names).
    (x2,) = _drive_of(("simulate",), "--signal", "x2", "--frequency", "800Hz")
    (delayed,) = _drive_of(("noise",), "--signal", "x2-delay", "--frequency", "800Hz")
    assert x2["dead_time"] == 0 and delayed["dead_time"] == pytest.approx(1 / 800)
    assert x2["amplitude"] == own["amplitude"] and x2["direction"] == own["direction"]


def test_a_signal_file_written_by_optimise_is_a_drive_everywhere(tmp_path):
    from stickslip.signals import make_signal, save_signal

    signal = make_signal("harmonic", frequency=1500.0, amplitude=120.0, dead_time=1e-4,
                         coefficients=[1.0, -0.25], phases=[0.0, 0.5])
    path = save_signal(signal, tmp_path / "best_01.toml")
    for command in DRIVE:
        (drive,) = _drive_of(command, "--signal", str(path))
        assert drive == signal.to_dict()
    (drive,) = _drive_of(("simulate",), "--signal", str(path), "--voltage", "100V")
    assert drive["amplitude"] == 100.0 and drive["coefficients"] == signal.to_dict()["coefficients"]


def test_several_signals_by_spaces_or_commas_only_where_compared(capsys):
    names = [d["type"] for d in _drive_of(("noise",), "--signal", "x2", "qst2,qst3")]
    assert names == ["x2", "qst2", "qst3"]
    assert names == [d["type"] for d in _drive_of(("signals", "compare"), "--signal",
                                                  "x2,qst2", "qst3")]
    with pytest.raises(ConfigError, match="--signal: this command runs one signal, got 2"):
        _drive_of(("simulate",), "--signal", "x2,qst3")


# -- same errors ------------------------------------------------------------------------------
def _one_line_error(capsys, command, tmp_path, *extra):
    code, out, err = run(capsys, *argv(command, tmp_path, *extra))
    assert code == 2 and out == "" and err.count("\n") == 1, (command, err)
    assert err.startswith("stickslip: error: ")
    return err


def test_an_unknown_preset_is_the_same_line_in_every_command(capsys, tmp_path):
    errors = {_one_line_error(capsys, c, tmp_path, "--preset", "SPA99") for c in MOTOR}
    assert len(errors) == 1 and "unknown preset 'SPA99'; known: " in errors.pop()


@pytest.mark.parametrize("extra, message", [
    (["--frequency", "5kg"], "--frequency: '5kg' has the wrong dimension, expected Hz"),
    (["--voltage", "-50V"], "--voltage: must be > 0, got -50"),  # read with a space
    (["--delay", "5"], "--delay: a bare 5 would be 5 s, not a plausible time; give a unit, "
                       "e.g. 5ms"),
    (["--signal", "square"], "unknown signal 'square'"),
])
def test_drive_errors_are_the_same_line_in_every_drive_command(capsys, tmp_path, extra,
                                                               message):
    for command in DRIVE:
        assert message in _one_line_error(capsys, command, tmp_path, *extra), command


def test_a_figure_format_not_written_is_refused_before_anything_runs(capsys, tmp_path):
    for command in PLOT:
        if command in (("tribology", "lifetime"), ("modes", "cempf")):
            continue  # they need an input file first; the check is the same function
        target = tmp_path / "figure.html"
        err = _one_line_error(capsys, command, tmp_path, "--plot", str(target))
        assert "--plot: writes .png/.svg/.pdf, got 'figure.html'" in err, command
        assert not target.exists() and not (tmp_path / "map.nc").exists()


@pytest.mark.parametrize("command", CHEAP)
def test_an_existing_output_is_refused_the_same_way(capsys, tmp_path, command):
    target = tmp_path / "figure.png"
    target.write_bytes(b"mine")
    err = _one_line_error(capsys, command, tmp_path, "--plot", str(target))
    assert f"{target} exists; pass --overwrite to replace it" in err
    assert target.read_bytes() == b"mine"


# -- same reports ----------------------------------------------------------------------------
@pytest.mark.parametrize("command", CHEAP)
def test_every_written_file_is_reported_as_wrote_path(capsys, tmp_path, command):
    figure = tmp_path / "figure.svg"
    code, out, err = run(capsys, *argv(command, tmp_path, "--plot", str(figure)))
    assert code == 0, err
    assert f"wrote {figure}\n" in out and figure.read_bytes().lstrip()[:5] in (b"<?xml", b"<svg ")
    written = [line for line in out.splitlines() if line.strip().startswith("wrote ")]
    assert all(line.startswith("wrote ") for line in written)  # never indented, never "plot:"
    figure.unlink()
    for path in tmp_path.iterdir():
        if path.suffix == ".nc":
            path.unlink()
    if option(command, "--json") is None:
        return
    code, out, err = run(capsys, *argv(command, tmp_path, "--plot", str(figure), "--json"))
    assert code == 0 and json.loads(out) is not None  # stdout stays one JSON document
    assert f"wrote {figure}\n" in err


def test_units_print_one_way():
    from stickslip.cli.common import shown

    assert shown(7.23e-5, "µm", ".3g") == "72.3 µm"
    assert shown(math.pi / 2, "°", ".3g") == "90 °"
    assert shown(1.0, "mA", ".0f") == "1000 mA"
    with pytest.raises(KeyError):
        shown(1.0, "um")


def test_contact_hertz_takes_the_motors_preload(capsys):
    code, out, _ = run(capsys, "contact", "hertz", *PAIR, "--preset", "SPA-tribometer", "--json")
    assert code == 0 and json.loads(out)["normal_force"] == pytest.approx(5.0)  # Table 3.2
    code, out, _ = run(capsys, "contact", "hertz", *PAIR, "--preset", "SPA-tribometer")
    assert "72.3 µm" in out and "σ0" in out and "um" not in out.replace("µm", "")


# -- quantities --------------------------------------------------------------------------------
@pytest.mark.parametrize("kind", sorted(options.QUANTITIES))
@given(fraction=st.floats(0.0, 1.0), negative=st.booleans())
@settings(max_examples=30, deadline=None)
def test_a_plausible_bare_number_is_si(kind, fraction, negative):
    low, high = options.QUANTITIES[kind].plausible
    number = math.exp(math.log(low) + fraction * (math.log(high) - math.log(low)))
    number = min(max(number, low), high)
    number = -number if negative else number
    assert options.read_quantity(repr(number), kind, "--x") == pytest.approx(number, rel=1e-12)


@pytest.mark.parametrize("kind", sorted(options.QUANTITIES))
@given(exponent=st.floats(1.0, 6.0), below=st.booleans())
@settings(max_examples=30, deadline=None)
def test_an_implausible_bare_number_names_a_unit_that_reads(kind, exponent, below):
    low, high = options.QUANTITIES[kind].plausible
    number = low / 10**exponent if below else high * 10**exponent
    with pytest.raises(UnitError, match=r"^--x: a bare .* give a unit, e\.g\. ") as error:
        options.read_quantity(f"{number!r}", kind, "--x")
    suggestion = str(error.value).rsplit("e.g. ", 1)[1]
    value = options.read_quantity(suggestion, kind, "--x")  # the suggestion reads (a unit)
    assert math.isfinite(value)


def test_the_c0_of_the_issue_suggests_microfarads():
    with pytest.raises(UnitError, match=r"--c0: a bare 1.2 would be 1.2 F, not a plausible "
                                        r"capacitance; give a unit, e.g. 1.2uF"):
        options.read_quantity("1.2", "capacitance", "--c0")
    assert options.read_quantity("1.2uF", "capacitance", "--c0") == pytest.approx(1.2e-6)
    assert options.read_quantity("0", "capacitance", "--c0") == 0.0


@pytest.mark.parametrize("command, arguments, attribute, text", [
    (("simulate",), ["--voltage", "-50V"], "voltage", "-50V"),
    (("loadcurve",), ["--spring", "-5N/m"], "spring", "-5N/m"),
    (("modes", "fem"), ["--geometry", "x", "--out", "m.json", "--contact-point", "-1mm,0,0"],
     "contact_point", "-1mm,0,0"),
    (("contact", "hertz"), [*PAIR, "--force", "-.5N"], "force", "-.5N"),
])
def test_negative_values_are_read_with_a_space(command, arguments, attribute, text):
    args = build_parser().parse_args([*command, *arguments])
    assert getattr(args, attribute) == text


# -- grids -------------------------------------------------------------------------------------
@given(start=st.floats(1.0, 1e4), ratio=st.floats(1.01, 1e3), count=st.integers(2, 300))
@settings(max_examples=50, deadline=None)
def test_grids_linear_and_logarithmic(start, ratio, count):
    stop = start * ratio
    text = f"{start!r}Hz:{stop!r}Hz:{count}"
    linear = options.read_grid(text, "frequency", "--f")
    logarithmic = options.read_grid(text + "log", "frequency", "--f")
    np.testing.assert_allclose(linear, np.linspace(start, stop, count), rtol=1e-12)
    assert logarithmic.size == count
    assert logarithmic[0] == pytest.approx(start, rel=1e-12)
    assert logarithmic[-1] == pytest.approx(stop, rel=1e-12)
    steps = np.diff(np.log(logarithmic))  # equal ratios between neighbours
    np.testing.assert_allclose(steps, steps[0], rtol=1e-6, atol=1e-12)


@pytest.mark.parametrize("text, message", [
    ("0Hz:1kHz:10log", "a logarithmic grid needs START > 0"),
    ("1kHz:10Hz:10", "STOP (10Hz) is below START (1kHz)"),
    ("1kHz:2kHz", "expected START:STOP:N or START:STOP:Nlog"),
    ("1kHz:2kHz:tenlog", "N must be an integer"),
    ("1e12:2e12:3", "a bare 1e+12 would be 1e+12 Hz"),
])
def test_bad_grids_are_one_line(text, message):
    with pytest.raises(ConfigError, match=re.escape(message)):
        options.read_grid(text, "frequency", "--frequencies")


def test_frf_default_grid_is_logarithmic(capsys):
    code, out, _ = run(capsys, "frf", "--json")
    frequency = np.array(json.loads(out)["frequency"])
    assert code == 0 and frequency[0] == pytest.approx(10) and frequency[-1] == pytest.approx(2e4)
    ratios = frequency[1:] / frequency[:-1]
    np.testing.assert_allclose(ratios, ratios[0], rtol=1e-9)


# -- direction -------------------------------------------------------------------------------
def test_a_run_against_its_direction_says_which_mode_its_harmonics_excite(capsys):
    # SPA35XS, stuck modes 2304 / 5987 Hz: QST-3f at 800 Hz puts its 3rd harmonic (2400 Hz)
    # just above the first stuck mode, which inverts it, and the motor runs backwards. At
    # Fig.6.9's operating point, 150 V (the preset's own drive is Fig.5.6's 43.3 V).
    code, out, err = run(capsys, "simulate", "--signal", "qst3", "--frequency", "800Hz",
                         "--voltage", "150V", "--periods", "6", "--json")
    assert code == 0 and json.loads(out)["mean_speed"] < 0
    assert err.startswith("stickslip: warning: SPA35XS moves against the commanded direction +1")
    assert err.count("\n") == 1
    assert "harmonic 3 of the drive (2400 Hz" in err and "stuck mode at 2304 Hz" in err
    code, out, err = run(capsys, "simulate", "--periods", "6")  # the preset's x² runs forward
    assert code == 0 and err == ""


# -- any text in a drive option: a drive with finite settings, or one line ---------------------
VALUE_TEXT = st.builds(
    lambda sign, number, unit: f"{sign}{number}{unit}",
    st.sampled_from(["", "-", "+"]),
    st.one_of(st.floats(allow_nan=True, allow_infinity=True).map(repr),
              st.integers(-10**30, 10**30).map(str), st.sampled_from(["", "1e999", "0x10", "."])),
    st.sampled_from(["", "Hz", " kHz", "V", "kV", "ms", "us", "s", "kg", "N/m", "µs", "/0",
                     " ** 99", "(", "garbage"]),
)


@given(flag=st.sampled_from(["--frequency", "--voltage", "--delay"]), text=VALUE_TEXT,
       command=st.sampled_from(DRIVE))
@settings(max_examples=300, deadline=None)
def test_any_drive_option_text_gives_a_finite_drive_or_one_line(flag, text, command):
    from stickslip.errors import StickslipError

    parser = command_parser(command)
    try:
        args = parser.parse_args([flag, text])
    except SystemExit as exit:  # argparse: "-inf" and the like look like options
        assert exit.code == 2
        return
    try:
        (signal,) = options.drive_signals(spa35xs(), args)
    except StickslipError as error:
        assert "\n" not in str(error) and str(error)
        return
    settings = signal.to_dict()
    assert all(math.isfinite(settings[key]) for key in ("frequency", "amplitude", "dead_time"))
    assert settings["frequency"] > 0 and settings["amplitude"] > 0 and settings["dead_time"] >= 0


@pytest.mark.parametrize("text", [".", "0.0(", "1/0", "0.0/0", "2kHz**"])
def test_unreadable_quantity_text_is_one_line(text):
    # pint's parser raised AssertionError, TokenError and ZeroDivisionError on these
    with pytest.raises(UnitError, match=r"^--frequency: cannot read .* as a quantity in Hz$"):
        options.read_quantity(text, "frequency", "--frequency")


# -- progress ----------------------------------------------------------------------------------
PROGRESS = [c for c in REQUIRED if option(c, "--quiet") is not None]


def test_the_long_runs_have_a_progress_bar_to_silence():
    assert set(PROGRESS) >= {("simulate",), ("map",), ("loadcurve",), ("datasheet",),
                             ("noise",), ("signals", "compare"), ("signals", "optimise")}


@pytest.mark.parametrize("command", PROGRESS)
def test_progress_bars_only_on_a_terminal_without_quiet(command, monkeypatch, tmp_path):
    parser = command_parser(command)
    arguments = [a.replace("{tmp}", str(tmp_path)) for a in REQUIRED[command]]
    monkeypatch.setattr("sys.stderr.isatty", lambda: True)
    assert options.show_progress(parser.parse_args(arguments))
    assert not options.show_progress(parser.parse_args([*arguments, "--quiet"]))
    monkeypatch.setattr("sys.stderr.isatty", lambda: False)
    assert not options.show_progress(parser.parse_args(arguments))


def test_a_simulation_reports_its_steps_and_the_report_changes_nothing():
    from stickslip.simulate import simulate

    plain = simulate(spa35xs(), periods=200).dataset
    reports = []
    watched = simulate(spa35xs(), periods=200,
                       progress=lambda done, total: reports.append((done, total))).dataset
    for name in plain.data_vars:
        np.testing.assert_array_equal(watched[name].values, plain[name].values)
    steps = plain.sizes["time"] - 1
    assert reports[-1] == (steps, steps)
    done = [d for d, _ in reports]
    assert done == sorted(done) and all(t == steps for _, t in reports)


def test_workers_is_one_option_with_one_error(capsys, tmp_path):
    commands = [("map",), ("datasheet",), ("signals", "optimise")]
    assert len({option(c, "--workers").help for c in commands}) == 1
    for command in commands:
        err = _one_line_error(capsys, command, tmp_path, "--workers", "0")
        assert "--workers must be >= 1, got 0" in err, command
        assert not any(tmp_path.iterdir()), command  # refused before anything is written


@given(text=st.one_of(st.text(max_size=30), st.builds(
    lambda a, b, n: f"{a}:{b}:{n}", st.sampled_from(["0", "1", "-1", "1kHz", "1e12", "nan", "x"]),
    st.sampled_from(["2", "10kHz", "-5", "inf", "1e3V", ""]),
    st.sampled_from(["3", "0", "-2", "10log", "1e3", "99999999999999", "log", "2.5", "+4"]))))
@settings(max_examples=300, deadline=None)
def test_any_grid_text_is_a_finite_ordered_grid_or_one_line(text):
    try:
        grid = options.read_grid(text, "frequency", "--frequencies")
    except ConfigError as error:
        assert "\n" not in str(error) and str(error).startswith("--frequencies")
        return
    assert 1 <= grid.size <= GRID_POINTS.value
    assert np.all(np.isfinite(grid)) and np.all(np.diff(grid) > 0)


def test_grid_size_follows_the_grid_limit_of_the_environment(monkeypatch):
    """A command-line grid is sized against STICKSLIP_MAX_GRID, lowered or raised."""
    monkeypatch.setenv(GRID_POINTS.variable, "10")
    with pytest.raises(ConfigError, match=r"^--frequencies: needs 11 grid points, over the "
                                          r"limit of 10; .*STICKSLIP_MAX_GRID"):
        options.read_grid("1kHz:2kHz:11", "frequency", "--frequencies")
    assert options.read_grid("1kHz:2kHz:10", "frequency", "--frequencies").size == 10
    monkeypatch.setenv(GRID_POINTS.variable, "2e6")
    assert options.read_grid("1Hz:2Hz:1500000", "frequency", "--frequencies").size == 1_500_000


def test_periods_is_one_option_with_one_error(capsys, tmp_path):
    """--periods counts what each command runs (its help), with one parser and one message;
    each command refuses fewer periods than it needs before anything runs."""
    minimums = {("simulate",): 1, ("capacity",): 1, ("loadcurve",): 2, ("noise",): 1,
                ("signals", "compare"): 1, ("signals", "optimise"): 1}
    for command, minimum in minimums.items():
        periods = option(command, "--periods")
        assert periods.type is int and periods.metavar == "N"
        err = _one_line_error(capsys, command, tmp_path, "--periods", str(minimum - 1))
        assert f"--periods must be >= {minimum}, got {minimum - 1}" in err, command
        assert not any(tmp_path.iterdir()), command


def test_signals_compare_analyses_the_periods_asked(monkeypatch, capsys, tmp_path):
    from stickslip import noise

    asked = []
    estimate = noise.relative_estimate
    monkeypatch.setattr(noise, "relative_estimate",
                        lambda motor, **kw: asked.append(kw["periods"]) or estimate(motor, **kw))
    code, out, _ = run(capsys, *argv(("signals", "compare"), tmp_path))
    assert code == 0 and asked == [2]
    assert "      -      - " in out  # --no-forces: no force is shown, not NaN
