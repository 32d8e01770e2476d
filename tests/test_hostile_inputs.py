"""Hostile input, generated: every command with valid and invalid values, mutated motor files,
garbage and truncated input files, unwritable outputs.

Each call runs in process (``stickslip.cli.main``) and must end in one of two ways:

* exit 0 with finite output (no ``nan``/``inf`` in the text, no ``null`` number in the JSON);
* exit 2 with exactly one line on stderr, ``stickslip: error: ...``.

Anything else — a traceback, another exit code, NaN — fails the test with the falsifying call.
Runs are kept short (few periods, small grids) and the resource limits are lowered, so a call
that would need a large run is refused by the guards (:mod:`stickslip.limits`) instead of
running. ``HYPOTHESIS_PROFILE=hostile-long`` explores randomly (new cases on every run) at
the scale ``HOSTILE_EXAMPLES`` (default 1500; the CI profile ``hostile`` is derandomized, 400).
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from stickslip.cli import main
from stickslip.config import preset_names, preset_text

# HOSTILE_EXAMPLES sets the scale: the CLI test runs 1.5x, the API test 3x, about 2600 cases in
# all by default (2-3 minutes on one core).
settings.register_profile("hostile", max_examples=int(os.environ.get("HOSTILE_EXAMPLES", 400)),
                          deadline=None, derandomize=True, print_blob=True,
                          suppress_health_check=list(HealthCheck))
# Random (not derandomized) exploration, HOSTILE_EXAMPLES (default 1500) at the same scale.
settings.register_profile("hostile-long",
                          max_examples=int(os.environ.get("HOSTILE_EXAMPLES", 1500)),
                          deadline=None, print_blob=True,
                          suppress_health_check=list(HealthCheck))
PROFILE = settings.get_profile(os.environ.get("HYPOTHESIS_PROFILE", "hostile")
                               if os.environ.get("HYPOTHESIS_PROFILE", "").startswith("hostile")
                               else "hostile")

# Keys whose JSON value may be null by design (the other source of a motor, no calibration...).
NULLABLE = {"config", "preset", "calibration", "failure", "running_in_end", "threshold_voltage",
            "max_dba", "steady_from_period", "length", "stable_level", "stable_band", "drops", "modal", "against_qst3", "column"}
_NUMBER_WORDS = re.compile(r"(?<![A-Za-z_])(nan|inf|-inf)(?![A-Za-z_])", re.IGNORECASE)
CASES_RUN = {"exit 0": 0, "exit 2": 0}


def scaled(factor: float):
    """The profile with ``factor`` times its examples."""
    return settings(PROFILE, max_examples=max(10, int(PROFILE.max_examples * factor)))


@pytest.fixture(autouse=True)
def small_limits(monkeypatch):
    """Guards low enough that nothing generated here allocates much or runs long."""
    monkeypatch.setenv("STICKSLIP_MAX_STEPS", "300000")
    monkeypatch.setenv("STICKSLIP_MAX_GRID", "3000")
    monkeypatch.setenv("STICKSLIP_MAX_CASES", "16")
    monkeypatch.setenv("STICKSLIP_MAX_DOFS", "3000")
    monkeypatch.setenv("STICKSLIP_MAX_FILE_BYTES", "2000000")


def call(argv: list[str]) -> tuple[int, str, str]:
    """Run the CLI in process; (exit code, stdout, stderr). Exceptions propagate (= a bug)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main([str(a) for a in argv])
        except SystemExit as exit_:  # argparse: usage errors and --help
            code = exit_.code if isinstance(exit_.code, int) else 2
    return code, out.getvalue(), err.getvalue()


def _null_numbers(value, key="") -> list[str]:
    if key in NULLABLE:  # the key and everything under it may be null
        return []
    if value is None:
        return [key or "<top>"]
    if isinstance(value, dict):
        return [p for k, v in value.items() for p in _null_numbers(v, str(k))]
    if isinstance(value, list):
        return [p for v in value for p in _null_numbers(v, key)]
    return []


def assert_clean(argv, code: int, out: str, err: str) -> None:
    """Exit 0 with finite output, or exit 2 with one error line."""
    if code == 2:
        lines = err.strip("\n").splitlines()
        assert len(lines) == 1 and lines[0].startswith("stickslip: error: "), (argv, err)
        assert "Traceback" not in err, (argv, err)
        CASES_RUN["exit 2"] += 1
        return
    assert code == 0, (argv, code, err[-2000:])
    assert "Traceback" not in err, (argv, err)
    if "--json" in argv:
        payload = json.loads(out)
        assert not _null_numbers(payload), (argv, _null_numbers(payload))
    else:
        assert not _NUMBER_WORDS.search(out), (argv, out)
    CASES_RUN["exit 0"] += 1


# -- values -------------------------------------------------------------------------------------
HOSTILE_TEXT = ["", " ", "nan", "inf", "-inf", "1e400", "1e-300", "1e300", "-1", "0", "abc",
                "1/0 Hz", "((((((((((1", ")", "2**99999", "9**9**9 Hz", "10**(10**10)",
                "1 Hz Hz", "'", "\"", "\\", "\x00", "1e", "--", "1,5", "1_000", "0x10",
                "µ", "1 µm", "3 furlongs", "1 m/s**", "(" * 300 + "1" + ")" * 300, "1" * 5000,
                "1 dBA", "True", "None", "[1]", "{}", "1j", "1e308*10", "-0", "NaN Hz"]


def quantity(*valid: str):
    """A quantity option value: valid examples, hostile text, numbers of any size, random text."""
    numbers = st.floats(allow_nan=True, allow_infinity=True).map(repr)
    scaled = st.tuples(st.sampled_from(["", "-"]), st.floats(1e-320, 1e320),
                       st.sampled_from(["", " ", "e-3 "])).map(lambda t: f"{t[0]}{t[1]:g}{t[2]}")
    with_units = st.tuples(numbers, st.sampled_from(["Hz", "kHz", "V", "s", "ms", "us", "m", "N",
                                                     "N/m", "kg", "F", "ohm", "H", "dB"])
                           ).map(" ".join)
    good = st.sampled_from(list(valid))  # half of the values are valid: runs happen too
    return st.one_of(good, good, good, good, st.sampled_from(HOSTILE_TEXT), numbers, scaled,
                     with_units)


def grid(*valid: str):
    good = st.sampled_from(list(valid))
    parts = st.tuples(quantity("10Hz", "100 V"), quantity("2kHz", "150 V"),
                      st.one_of(st.integers(-2, 4).map(str), st.sampled_from(
                          ["x", "1.5", "100000000", "1e3", "", "3log"]))).map(":".join)
    return st.one_of(good, good, parts, st.sampled_from(HOSTILE_TEXT))


def option(name: str, values):
    """[name=value] or, two times in three, nothing (the default). ``=`` lets a value that
    starts with "-" reach the command instead of being taken for an option."""
    return st.one_of(st.just([]), st.just([]), values.map(lambda v: [f"{name}={v}"]))


def required(name: str, values):
    return values.map(lambda v: [f"{name}={v}"])


PRESETS = st.one_of(st.sampled_from(preset_names()),
                    st.sampled_from(["spa35xs", "nope", "", "../../etc/passwd"]))
SIGNALS = st.one_of(st.sampled_from(["x2", "x2-delay", "sawtooth", "qst3", "qst2"]),
                    st.sampled_from(["cycloid", "square", "x2,qst3", "", "nan"]))
PERIODS = st.one_of(st.integers(1, 3).map(str), st.sampled_from(["0", "-1", "1e7", "x", "2.5"]))


def flags(*names):
    return st.lists(st.sampled_from(list(names)), unique=True, max_size=len(names))


def command(draw_parts):
    return st.tuples(*draw_parts).map(lambda parts: [a for part in parts for a in part])


def motor_options():
    return st.one_of(st.just([]), PRESETS.map(lambda p: ["--preset", p]))


def drive_options(direction: bool = True):
    return command([option("--signal", SIGNALS), option("--frequency", quantity("2kHz", "800Hz")),
                    option("--voltage", quantity("150V", "80 V")),
                    option("--delay", quantity("0.5ms", "0 s")),
                    option("--direction", st.sampled_from(["1", "-1", "0", "x"]))
                    if direction else st.just([])])


def commands(tmp: Path):
    """Strategy of argv lists over every command."""
    out = st.sampled_from([tmp / "o.nc", tmp / "o.zarr", tmp / "o.txt", tmp / "folder",
                           tmp / "missing" / "o.nc", tmp / "o.png", tmp / "o.html",
                           tmp / "o.json", tmp / "o.xyz", tmp / "folder.nc"]).map(str)
    files = st.sampled_from(sorted(str(p) for p in tmp.glob("in*"))
                            + [str(tmp / "folder"), "/dev/zero", str(tmp / "absent.toml")])
    simulate = command([st.just(["simulate"]), motor_options(), drive_options(),
                        option("--periods", PERIODS), option("--step", quantity("1us", "0.2us")),
                        option("--out", out), option("--plot", out),
                        flags("--json", "--overwrite", "--contact-separation")])
    simulate_file = command([st.just(["simulate", "--periods", "2"]), files.map(
        lambda f: ["--config", f]), option("--frequency", quantity("2kHz"))])
    frf = command([st.just(["frf"]), motor_options(),
                   option("--frequencies", grid("10Hz:20kHz:50", "1kHz:3kHz:3")),
                   option("--modal", files), option("--plot", out), flags("--json", "--overwrite")])
    admittance = command([st.just(["admittance"]), st.one_of(
                              PRESETS.map(lambda p: [f"--preset={p}"]), st.just([])),
                          option("--c0", quantity("1.2uF")), option("--cm", quantity("0.13uF")),
                          option("--lm", quantity("0.36H")), option("--rm", quantity("5ohm")),
                          option("--frequencies", grid("1kHz:3kHz:20")), flags("--json")])
    noise = command([st.just(["noise", "--periods", "1"]), motor_options(), drive_options(False),
                     option("--distance", quantity("0.3m", "1 m")),
                     option("--housing", files),
                     option("--calibrate", st.sampled_from(["80dBA:x2@1kHz", "80:x2", "x",
                                                            "1e300dBA:x2@1kHz", "80dBA@0m:x2@1kHz"])),
                     flags("--json", "--friction-path")])
    loadcurve = command([st.just(["loadcurve"]), motor_options(),
                         option("--spring", quantity("200N/m")),
                         st.sampled_from([["--periods", "3"], ["--periods", "3"],
                                          ["--periods", "0"], ["--periods=-3"],
                                          ["--periods", "1000000000"]]),
                         option("--plot", out), flags("--json")])
    speed_map = command([st.just(["map", "--workers", "1", "--quiet"]), motor_options(),
                         st.tuples(st.just("--frequencies"), grid("1kHz:2kHz:2")).map(list),
                         st.tuples(st.just("--voltages"), grid("100V:150V:1")).map(list),
                         option("--delay", quantity("0.5ms")),
                         required("--out", st.one_of(st.just(str(tmp / "o.nc")), out)),
                         flags("--json", "--overwrite")])
    hertz = command([st.just(["contact", "hertz"]),
                     required("--geometry", st.sampled_from(["cylinder", "sphere", "cube"])),
                     required("--radius", quantity("30mm")), option("--length", quantity("10mm")),
                     required("--force", quantity("5N")),
                     required("--pair", st.one_of(st.just("composite/ti6al4v"),
                                                  st.sampled_from(["x/y", "", "/"]))),
                     option("--e1", quantity("14GPa")), option("--nu1", quantity("0.3")),
                     option("--e2", quantity("110GPa")), option("--nu2", quantity("0.3")),
                     flags("--json")])
    modes = st.one_of(
        command([st.just(["modes", "cempf"]), files.map(lambda f: [f]),
                 option("--threshold", quantity("0.9", "0.5")),
                 option("--direction", st.sampled_from(["x", "y", "rz", "q"])),
                 option("--plot", out), flags("--json")]),
        command([st.sampled_from([["modes", "import"], ["modes", "fem"]]),
                 files.map(lambda f: [f]),
                 required("--out", st.one_of(st.just(str(tmp / "o.json")), out)),
                 option("--modes", st.sampled_from(["1", "3", "0", "-1", "1e9", "x"])),
                 option("--contact-node", st.sampled_from(["1", "0", "x", "99999"])),
                 option("--quality-factor", quantity("10")), flags("--json")]))
    tribology = st.one_of(
        command([st.just(["tribology", "lifetime"]), files.map(lambda f: [f]),
                 option("--drop-fraction", quantity("0.2")), flags("--json")]),
        command([st.just(["tribology", "circuit"]),
                 st.one_of(st.sampled_from(["ST1", "LT2", "nope"]), files).map(lambda f: [f]),
                 option("--html", out), flags("--markdown")]))
    presets = command([st.just(["presets"]), option("--show", PRESETS), flags("--json")])
    return st.one_of(simulate, simulate_file, frf, admittance, noise, loadcurve, speed_map, hertz,
                     modes, tribology, presets)


def plausible_commands(tmp: Path):
    """Valid but unusual calls: random magnitudes in their units over the physical ranges."""
    def magnitude(low, high, unit):
        return st.floats(low, high).map(lambda x: f"{x:.4g} {unit}")

    drive = command([option("--signal", st.sampled_from(["x2", "sawtooth", "qst3", "x2-delay"])),
                     option("--frequency", magnitude(50, 2e4, "Hz")),
                     option("--voltage", magnitude(1, 150, "V")),
                     option("--delay", magnitude(0, 2, "ms"))])
    preset = st.one_of(st.just([]), st.sampled_from(preset_names()).map(
        lambda p: [f"--preset={p}"]))
    simulate = command([st.just(["simulate", "--json"]), preset, drive,
                        st.sampled_from([["--periods=1"], ["--periods=2"], ["--periods=3"]]),
                        option("--direction", st.sampled_from(["1", "-1"]))])
    noise = command([st.just(["noise", "--json", "--periods=1"]), preset, drive,
                     option("--distance", magnitude(0.01, 10, "m"))])
    frf = command([st.just(["frf", "--json"]), preset, st.tuples(
        magnitude(1, 1e3, "Hz"), magnitude(2e3, 5e4, "Hz"), st.integers(1, 300)).map(
        lambda t: [f"--frequencies={t[0]}:{t[1]}:{t[2]}"])])
    admittance = command([st.just(["admittance", "--json"]), st.sampled_from(preset_names()).map(
        lambda p: [f"--preset={p}"])])
    hertz = command([st.just(["contact", "hertz", "--json", "--pair=composite/ti6al4v"]),
                     st.sampled_from([["--geometry=sphere"], ["--geometry=cylinder",
                                                              "--length=10mm"]]),
                     required("--radius", magnitude(0.1, 100, "mm")),
                     required("--force", magnitude(0.01, 100, "N"))])
    return st.one_of(simulate, noise, frf, admittance, hertz)


# -- files --------------------------------------------------------------------------------------
def motor_file_text(data) -> str:
    """A mutated SPA35XS motor file: a value replaced, a line dropped or the text truncated."""
    lines = preset_text("SPA35XS").splitlines()
    kind = data.draw(st.sampled_from(["value", "drop", "truncate", "bytes", "duplicate"]))
    index = data.draw(st.integers(0, len(lines) - 1))
    if kind == "value" and "=" in lines[index]:
        key = lines[index].split("=", 1)[0]
        value = data.draw(st.one_of(
            st.sampled_from(['"nan"', "nan", "inf", "-1", "0", "1e300", "1e-300", '"1/0 m"',
                             "true", "[1, 2]", "{}", '"abc"', '{ value = "1 kg" }', '"-5 V"',
                             '"2**99999"', '""']),
            st.floats().map(repr), st.text(max_size=8).map(json.dumps)))
        lines[index] = f"{key}= {value}"
    elif kind == "drop":
        del lines[index]
    elif kind == "duplicate":
        lines.insert(index, lines[index])
    text = "\n".join(lines) + "\n"
    if kind == "truncate":
        text = text[:data.draw(st.integers(0, len(text)))]
    if kind == "bytes":
        text = text[:index * 10] + "\udcff\x00" + text[index * 10:]
    return text


def write_inputs(tmp: Path) -> None:
    """Input files of every kind, sane and broken, named ``in*``."""
    (tmp / "folder").mkdir(exist_ok=True)
    (tmp / "folder.nc").mkdir(exist_ok=True)
    (tmp / "in_binary.toml").write_bytes(bytes(range(256)))
    (tmp / "in_latin1.csv").write_bytes("frequency,magnitude\n10,\xe9\n".encode("latin-1"))
    (tmp / "in_empty.json").write_text("")
    (tmp / "in_dup.json").write_text('{"modes": [], "modes": []}')
    (tmp / "in_deep.json").write_text("[" * 100000 + "]" * 100000)
    (tmp / "in_nan.json").write_text('{"modes": [{"frequency": NaN, "effective_mass": {"x": 1}}]}')
    (tmp / "in_huge.csv").write_text("frequency,magnitude\n10,1e300\n100,1e300\n1000,1e300\n")
    (tmp / "in_nanfrf.csv").write_text("frequency,magnitude\n10,nan\n100,1\n1000,1\n")
    (tmp / "in_frf.csv").write_text("frequency,magnitude\n10,1\n100,2\n10000,1\n")
    (tmp / "in_log.csv").write_text("cycles,speed_forward[mm/s]\n1,10\n2,nan\n3,1e308\n")
    (tmp / "in_trunc.toml").write_text(preset_text("SPA35XS")[:700])
    (tmp / "in_nofreq.toml").write_text(re.sub(r"\nfrequency = [^\n]*", "",
                                               preset_text("SPA35XS")))
    (tmp / "in_big_sigma.toml").write_text(re.sub(r"\nsigma2 = [^\n]*", "\nsigma2 = 1e300",
                                                  preset_text("SPA35XS")))
    (tmp / "in_bad.inp").write_text("*NODE\n1, 0, 0\n2\n*ELEMENT, TYPE=C3D8, ELSET=E\n1, 1, 2\n")
    (tmp / "in_nodes.inp").write_text("*NODE\n1, 0, 0, 0\n*ELEMENT, TYPE=C3D8, ELSET=E\n"
                                      "1, 1, 1, 1, 1, 1, 1, 1, 1\n*MATERIAL, NAME=M\n*ELASTIC\n"
                                      "1e9, 0.3\n*DENSITY\n1000\n*SOLID SECTION, ELSET=E, "
                                      "MATERIAL=M\n*BOUNDARY\n1, 1, 3\n")
    (tmp / "in_dup.inp").write_text("*NODE\n1, 0, 0, 0\n1, 1, 0, 0\n")
    cantilever = (Path(__import__("stickslip.fem", fromlist=["x"]).__file__).parent
                  / "geometries" / "cantilever.toml").read_text()
    (tmp / "in_big_geometry.toml").write_text(re.sub(r"divisions = \[[^\]]*\]",
                                                     "divisions = [100000, 1000, 1000]", cantilever))
    (tmp / "in_bad.dat").write_text(" E I G E N V A L U E   O U T P U T\n\n 1 x y z\n")
    (tmp / "in_bad.frd").write_text("    1C\n -4  DISP        4    1\n -1 1\n")
    (tmp / "in_circuit.toml").write_text('name = "x"\n[[stage]]\nname = 1\n')


@pytest.fixture(scope="module")
def workspace(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("hostile")
    write_inputs(tmp)
    return tmp


def test_generated_cli_calls_end_in_exit_0_or_one_error_line(workspace):
    """A few hundred generated calls over every command (HOSTILE_EXAMPLES for more)."""

    @scaled(1.5)
    @given(argv=commands(workspace))
    def case(argv):
        for leftover in workspace.glob("o.*"):  # each call starts without outputs
            if leftover.is_dir():
                import shutil

                shutil.rmtree(leftover)
            else:
                leftover.unlink()
        assert_clean(argv, *call(argv))

    case()
    print(f"\nhostile CLI calls: {CASES_RUN}")


def test_plausible_calls_end_in_exit_0_with_finite_output_or_one_error_line(workspace):
    """Valid values anywhere in their ranges: finite results (or a one-line refusal, e.g. a
    drive the amplifier cannot follow)."""

    @scaled(1 / 3)
    @given(argv=plausible_commands(workspace))
    def case(argv):
        assert_clean(argv, *call(argv))

    before = dict(CASES_RUN)
    case()
    print(f"\nplausible CLI calls: exit 0 {CASES_RUN['exit 0'] - before['exit 0']}, "
          f"exit 2 {CASES_RUN['exit 2'] - before['exit 2']}")


def test_generated_motor_files_end_in_exit_0_or_one_error_line(workspace):
    """Mutated motor files through `simulate` and `frf`."""

    @scaled(0.75)
    @given(data=st.data(), which=st.sampled_from(["simulate", "frf"]))
    def case(data, which):
        path = workspace / "mutated.toml"
        path.write_text(motor_file_text(data), encoding="utf-8", errors="surrogateescape")
        argv = ([which, "--config", path, "--periods", "2", "--json"] if which == "simulate"
                else [which, "--config", path, "--frequencies", "100Hz:10kHz:20", "--json"])
        assert_clean(argv, *call(argv))

    before = dict(CASES_RUN)
    case()
    print(f"\nmutated motor files: exit 0 {CASES_RUN['exit 0'] - before['exit 0']}, "
          f"exit 2 {CASES_RUN['exit 2'] - before['exit 2']}")


# -- regressions: each exception site of the report --------------------------------------------
def one_line(argv, fragment):
    code, out, err = call(argv)
    assert code == 2 and err.count("\n") == 1 and err.startswith("stickslip: error: "), (code, err)
    assert fragment in err, err
    return err


@pytest.mark.parametrize("text", ["1/0 Hz", "(" * 2000 + "1", "2**99999 Hz", "9**9**9 Hz",
                                  "((1", "1" * 5000, "1 Hz**", "\x00"])
def test_unit_parsing_failures_are_unit_errors(text):
    """AssertionError/ZeroDivisionError/OverflowError/TokenError/RecursionError inside pint."""
    one_line(["simulate", "--frequency", text], "--frequency")


@pytest.mark.parametrize("argv, fragment", [
    (["simulate", "--step", "1e-300 s"], "STICKSLIP_MAX_STEPS"),  # overflowed into the coarsest grid
    (["simulate", "--step", "1s"], "longer than 1/10 of the"),
    (["simulate", "--periods", "10000000"], "STICKSLIP_MAX_STEPS"),
    (["map", "--frequencies", "1kHz:2kHz:100000", "--voltages", "1V:2V:2", "--out", "{tmp}/m.nc"],
     "STICKSLIP_MAX_GRID"),
    (["noise", "--distance", "1e-300 m", "--periods", "1"], "--distance"),
    (["noise", "--housing", "{tmp}/in_huge.csv", "--periods", "1"], "in_huge.csv"),
    (["simulate", "--config", "{tmp}/in_big_sigma.toml"], "sigma2"),
    (["modes", "cempf", "/dev/zero"], "not a regular file"),
    (["modes", "cempf", "{tmp}/folder"], "is a folder"),
    (["simulate", "--config", "{tmp}/in_binary.toml"], "binary content"),
    (["tribology", "lifetime", "{tmp}/in_latin1.csv"], "not UTF-8"),
    (["modes", "cempf", "{tmp}/in_dup.json"], "appears twice"),
    (["modes", "cempf", "{tmp}/in_deep.json"], "in_deep.json"),
    (["modes", "fem", "{tmp}/in_bad.inp", "--out", "{tmp}/x.json"], "in_bad.inp:2"),
    (["modes", "fem", "{tmp}/in_nodes.inp", "--out", "{tmp}/x.json"], "in_nodes.inp"),
    (["modes", "import", "{tmp}/in_bad.dat", "--out", "{tmp}/x.json"], "in_bad.dat"),
    (["modes", "fem", "{tmp}/in_dup.inp", "--out", "{tmp}/x.json"], "in_dup.inp:3: node 1 is "
                                                                    "defined twice"),
    (["modes", "fem", "--geometry", "{tmp}/in_big_geometry.toml", "--out", "{tmp}/x.json"],
     "STICKSLIP_MAX_DOFS"),
    (["modes", "import", "{tmp}/in_bad.frd", "--out", "{tmp}/x.json"], "in_bad"),
    (["simulate", "--out", "{tmp}/folder.nc", "--overwrite"], "is a folder"),
    (["simulate", "--periods", "1", "--out", "/proc/stickslip-run.nc"], "cannot write"),
    (["frf", "--plot", "/sys/stickslip-frf.png"], "cannot write"),
    (["admittance", "--c0=1.2uF", "--cm=0.13uF", "--lm=1e-320 H"], "motional_inductance (Lm)"),
    (["simulate", "--voltage=1e-320 V"], "amplitude"),
    (["map", "--frequencies", "1kHz:2kHz:2", "--voltages", "100V:150V:1", "--delay", "1e-300 s",
      "--workers", "1", "--quiet", "--out", "{tmp}/nan.nc"], "every point of the map"),
])
def test_reported_exception_sites_are_one_line_errors(workspace, argv, fragment):
    one_line([a.format(tmp=workspace) for a in argv], fragment.format(tmp=workspace))


def test_a_motor_file_without_a_drive_frequency_takes_the_command_line_one(workspace, tmp_path):
    """It was a TypeError even with --frequency."""
    one_line(["simulate", "--config", workspace / "in_nofreq.toml", "--periods", "1"],
             "[drive] frequency is required")
    code, out, err = call(["simulate", "--config", workspace / "in_nofreq.toml", "--frequency",
                           "2kHz", "--periods", "2", "--json"])
    assert code == 0, err
    assert json.loads(out)["signal"]["frequency"] == 2000.0


def test_plot_html_is_refused_before_any_output_and_written_by_the_library(tmp_path):
    """`--plot FILE.html` crashed after --out was written: the command refuses it before
    anything runs (the option language's figure formats); the plotting module writes a page."""
    from stickslip.config import load_preset
    from stickslip.simulate import simulate

    one_line(["simulate", "--periods", "2", "--out", tmp_path / "run.nc", "--plot",
              tmp_path / "run.html"], "--plot")
    assert list(tmp_path.iterdir()) == []
    simulate(load_preset("SPA35XS"), 2).plot(tmp_path / "run.html")
    page = (tmp_path / "run.html").read_text()
    assert page.startswith("<!DOCTYPE html>") and page.count("data:image/png;base64,") == 1


def test_a_full_disk_is_one_line_and_leaves_no_file(tmp_path, monkeypatch):
    """ENOSPC while writing: a one-line error naming the output, and no 0-byte file."""
    import errno

    import xarray as xr

    def full(self, path, *args, **kwargs):
        Path(path).write_bytes(b"\x89HDF")  # a part written, then the disk is full
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(xr.Dataset, "to_netcdf", full)
    target = tmp_path / "run.nc"
    err = one_line(["simulate", "--periods", "1", "--out", target], "No space left on device")
    assert str(target) in err
    left = [p.name for p in tmp_path.iterdir() if not p.name.endswith(".lock")]
    assert left == [], left  # no temporary either


def test_an_interrupted_write_does_not_block_the_rerun(tmp_path, monkeypatch):
    """A run killed mid-write left an unreadable .nc that the rerun refused as 'exists'."""
    import xarray as xr

    original = xr.Dataset.to_netcdf

    def killed(self, path, *args, **kwargs):
        Path(path).write_bytes(b"\x89HDF")
        raise KeyboardInterrupt

    monkeypatch.setattr(xr.Dataset, "to_netcdf", killed)
    target = tmp_path / "run.nc"
    assert call(["simulate", "--periods", "1", "--out", target])[0] == 130
    assert not target.exists()
    monkeypatch.setattr(xr.Dataset, "to_netcdf", original)
    assert call(["simulate", "--periods", "1", "--out", target])[0] == 0
    assert xr.open_dataset(target, engine="h5netcdf")["voltage"].size > 10


HOLD_LOCK = textwrap.dedent("""
    import sys
    from stickslip.outputs import output_lock
    with output_lock(sys.argv[1]):
        print("held", flush=True)
        sys.stdin.read()
""")


def test_two_processes_on_one_map_output_are_serialised(tmp_path):
    """A second process on an output that another one is writing is refused with one line, and
    runs once the first has let go."""
    out = tmp_path / "map.nc"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    holder = subprocess.Popen([sys.executable, "-c", HOLD_LOCK, str(out)], env=env, text=True,
                              stdin=subprocess.PIPE, stdout=subprocess.PIPE)
    try:
        assert holder.stdout.readline().strip() == "held"
        argv = ["map", "--frequencies", "1kHz:2kHz:2", "--voltages", "150V:150V:1", "--workers",
                "1", "--quiet", "--out", out]
        err = one_line(argv, "another stickslip process is writing it")
        assert str(out) in err and not out.exists()
        assert not out.with_name(out.name + ".partial.jsonl").exists()  # refused before running
    finally:
        holder.communicate("", timeout=60)
    code, _, err = call(argv)
    assert code == 0, err
    import xarray as xr

    with xr.open_dataset(out, engine="h5netcdf") as dataset:
        assert float(abs(dataset["mean_speed"]).max()) > 0


def test_two_real_map_runs_on_one_output_never_give_a_broken_file(tmp_path):
    """Two `stickslip map` processes started together on one --out: one writes it, the other
    is refused (lock) or finds it exists; the file is complete either way."""
    out = tmp_path / "map.nc"
    argv = [sys.executable, "-m", "stickslip", "map", "--frequencies", "1kHz:2kHz:3",
            "--voltages", "120V:150V:2", "--workers", "1", "--quiet", "--out", str(out)]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    runs = [subprocess.Popen(argv, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True) for _ in range(2)]
    results = [(run.wait(timeout=300), run.stderr.read()) for run in runs]
    for run in runs:
        run.stdout.close()
        run.stderr.close()
    codes = sorted(code for code, _ in results)
    assert codes == [0, 2], results
    refused = next(err for code, err in results if code == 2)
    assert refused.count("\n") == 1 and ("another stickslip process" in refused
                                          or "exists" in refused), refused
    import xarray as xr

    with xr.open_dataset(out, engine="h5netcdf") as dataset:
        speeds = dataset["mean_speed"].values
    assert np.isfinite(speeds).all() and np.abs(speeds).max() > 0


def test_overwrite_of_the_map_keeps_its_partial_store(tmp_path, monkeypatch):
    """`map --overwrite` replaces the final file only: the finished points of an interrupted
    map with the same arguments are resumed, not deleted."""
    import numpy as np
    import xarray as xr

    from stickslip.config import load_preset
    from stickslip.experiments import speedmap

    out = tmp_path / "map.nc"
    out.write_text("an old result")
    store = out.with_name(out.name + ".partial.jsonl")
    frequencies, voltages = np.linspace(1e3, 2e3, 2), np.array([150.0])
    kept = speedmap.speed_map(load_preset("SPA35XS"), frequencies, voltages, store=store,
                              workers=1, progress=False)  # as left by an interrupted `map`
    assert store.exists()
    evaluated = []
    monkeypatch.setattr(speedmap, "_evaluate", lambda *args: evaluated.append(args) or [])
    code, _, err = call(["map", "--frequencies", "1kHz:2kHz:2", "--voltages", "150V:150V:1",
                         "--workers", "1", "--quiet", "--out", out, "--overwrite"])
    assert code == 0, err
    assert evaluated == []  # every point came from the partial store
    assert not store.exists()
    with xr.open_dataset(out, engine="h5netcdf") as dataset:
        assert np.array_equal(dataset["mean_speed"].values, kept["mean_speed"].values)


MEMORY_SCRIPT = textwrap.dedent("""
    import resource, sys
    resource.setrlimit(resource.RLIMIT_AS, (3 * 1024**3, 3 * 1024**3))
    from stickslip.cli import main
    sys.exit(main(sys.argv[1:]))
""")


@pytest.mark.parametrize("argv", [
    ["simulate", "--periods", "10000000"],
    ["simulate", "--step", "1e-12 s"],
    ["modes", "cempf", "/dev/zero"],
    ["frf", "--frequencies", "1Hz:1MHz:100000000"],
    ["admittance", "--frequencies", "1Hz:1MHz:1000000000"],
])
def test_large_requests_are_refused_under_a_memory_cap(argv):
    """In a subprocess capped at 3 GB of address space: exit 2 with the limit named, never a
    MemoryError (default limits)."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("STICKSLIP_MAX")}
    env["PYTHONPATH"] = os.pathsep.join(sys.path)
    result = subprocess.run([sys.executable, "-c", MEMORY_SCRIPT, *argv], env=env,
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 2, result.stderr[-2000:]
    assert result.stderr.count("\n") == 1 and "MemoryError" not in result.stderr, result.stderr


# -- FEM result files: real CalculiX output, mutated --------------------------------------------
@pytest.fixture(scope="module")
def calculix_job(tmp_path_factory):
    """A cantilever's .inp, .dat and .frd from ccx (skipped where ccx is not installed)."""
    import shutil

    if shutil.which("ccx") is None:
        pytest.skip("CalculiX (ccx) is not on PATH: apt-get install calculix-ccx")
    from stickslip.fem.deck import write_inp
    from stickslip.fem.geometries import load_geometry

    folder = tmp_path_factory.mktemp("ccx")
    geometry = load_geometry("cantilever", {"length": "12 mm", "height": "3 mm", "width": "2 mm",
                                            "divisions": [4, 1, 1]})
    write_inp(geometry.deck, folder / "job.inp", n_modes=4)
    subprocess.run(["ccx", "-i", "job"], cwd=folder, check=True, capture_output=True, timeout=120)
    return {suffix: (folder / f"job.{suffix}").read_text() for suffix in ("inp", "dat", "frd")}


def mutated(data, text: str) -> str:
    """``text`` truncated, a line dropped/repeated/cut, a field replaced or a character added."""
    lines = text.splitlines(keepends=True)
    kind = data.draw(st.sampled_from(["truncate", "drop", "repeat", "field", "cut", "insert"]))
    if kind == "truncate":
        return text[:data.draw(st.integers(0, len(text)))]
    index = data.draw(st.integers(0, len(lines) - 1))
    line = lines[index]
    if kind == "drop":
        del lines[index]
    elif kind == "repeat":
        lines.insert(data.draw(st.integers(0, len(lines))), line)
    elif kind == "field" and line.split():
        parts = line.split()
        parts[data.draw(st.integers(0, len(parts) - 1))] = data.draw(st.sampled_from(
            ["nan", "x", "-1", "0", "1e999", "", "99999", "1.0E+00-2.0E-01"]))
        lines[index] = " ".join(parts) + "\n"
    elif kind == "cut":
        lines[index] = line[:data.draw(st.integers(0, len(line)))] + "\n"
    else:
        at = data.draw(st.integers(0, len(line)))
        lines[index] = line[:at] + data.draw(st.sampled_from(list("0123456789-. ,E*"))) + line[at:]
    return "".join(lines)


def test_mutated_calculix_files_are_read_or_refused_in_one_line(calculix_job, tmp_path_factory):
    """Truncated or corrupted .inp/.dat/.frd (IndexError/KeyError in the readers before):
    either a model or a FileFormatError/ConfigError, never another exception."""
    from stickslip.errors import StickslipError
    from stickslip.fem.calculix import read_frd
    from stickslip.fem.deck import parse_inp
    from stickslip.fem.importers import read_modes
    from stickslip.fem.solver import frequency_analysis

    folder = tmp_path_factory.mktemp("mutated")

    @PROFILE
    @given(data=st.data(), which=st.sampled_from(["inp", "dat", "frd"]))
    def case(data, which):
        for suffix, text in calculix_job.items():
            (folder / f"job.{suffix}").write_text(text)
        (folder / f"job.{which}").write_text(mutated(data, calculix_job[which]))
        with contextlib.suppress(StickslipError):
            if which == "inp":
                frequency_analysis(parse_inp(folder / "job.inp"), 3)
            elif which == "frd":
                read_frd(folder / "job.frd")
            else:
                read_modes(folder / "job.dat")
            outcomes["read"] += 1
            return
        outcomes["refused"] += 1

    outcomes = {"read": 0, "refused": 0}
    case()
    print(f"\nmutated CalculiX files: {outcomes}")


# -- the Python API: wrong types and values raise the CLI's exceptions -------------------------
def api_calls():
    """(name, function of one bad value) over the public constructors and functions."""
    from stickslip import electrical, noise
    from stickslip.config import load_motor, load_preset, motor_from_dict
    from stickslip.experiments.frf import frf
    from stickslip.friction import FrictionLaw
    from stickslip.motor import Contact, ContactSeparation, Load, Slider
    from stickslip.piezo import Actuator, Amplifier
    from stickslip.signals import make_signal
    from stickslip.simulate import simulate
    from stickslip.structure.lumped import LumpedStructure
    from stickslip.units import linspace_spec, quantity

    motor = load_preset("SPA35XS")
    lugre = dict(sigma1=1.0, static_coefficient=0.3, dynamic_coefficient=0.2,
                 stribeck_velocity=0.01)
    return {
        "simulate(periods)": lambda v: simulate(motor, periods=v),
        "simulate(step)": lambda v: simulate(motor, periods=1, step=v),
        "simulate(motor)": lambda v: simulate(v, periods=1),
        "frf(frequencies)": lambda v: frf(motor, v),
        "frf(motor)": lambda v: frf(v, [100.0, 200.0, 300.0]),
        "make_signal(frequency)": lambda v: make_signal("x2", frequency=v, amplitude=100),
        "make_signal(amplitude)": lambda v: make_signal("x2", frequency=100, amplitude=v),
        "make_signal(direction)": lambda v: make_signal("x2", frequency=100, amplitude=100,
                                                        direction=v),
        "make_signal(name)": lambda v: make_signal(v, frequency=100, amplitude=100),
        "make_signal(dead_time)": lambda v: make_signal("x2", frequency=100, amplitude=100,
                                                        dead_time=v),
        "FrictionLaw.create(sigma0)": lambda v: FrictionLaw.create("lugre", sigma0=v, **lugre),
        "FrictionLaw.create(name)": lambda v: FrictionLaw.create(v),
        "Actuator(free_stroke)": lambda v: Actuator("a", v, 1e5, 1e-6, 150),
        "Actuator(name)": lambda v: Actuator(v, 1e-5, 1e5, 1e-6, 150),
        "Actuator(min_voltage)": lambda v: Actuator("a", 1e-5, 1e5, 1e-6, 150, min_voltage=v),
        "Amplifier": lambda v: Amplifier(v),
        "Slider(mass)": lambda v: Slider(v),
        "Slider(load)": lambda v: Slider(1e-3, load=v),
        "Load(force)": lambda v: Load("constant", force=v),
        "Load(kind)": lambda v: Load(v),
        "Contact(normal_force)": lambda v: Contact(v, motor.contact.friction),
        "Contact(friction)": lambda v: Contact(5.0, v),
        "LumpedStructure": lambda v: LumpedStructure(v),
        "LumpedStructure(ground)": lambda v: LumpedStructure(1e-3, ground_stiffness=v),
        "ContactSeparation": lambda v: ContactSeparation(v, 1e5, 0.1),
        "ContactSeparation(coupling)": lambda v: ContactSeparation(1e6, 1e5, v),
        "Motor.with_drive": lambda v: motor.with_drive(v),
        "Motor.replace(actuator)": lambda v: motor.replace(actuator=v),
        "Motor.replace(structure)": lambda v: motor.replace(structure=v),
        "load_motor(preset)": lambda v: load_motor(preset=v),
        "load_motor(config)": lambda v: load_motor(config=v),
        "motor_from_dict": lambda v: motor_from_dict(v),
        "quantity": lambda v: quantity(v, "kg"),
        "linspace_spec": lambda v: linspace_spec(v, "Hz", "grid"),
        "max_frequency_at_full_voltage(capacitance)":
            lambda v: electrical.max_frequency_at_full_voltage(motor.drive, v, 1.0),
        "max_frequency_at_full_voltage(signal)":
            lambda v: electrical.max_frequency_at_full_voltage(v, 1e-6, 1.0),
        "noise_estimates(distance)": lambda v: noise.noise_estimates([motor], distance=v,
                                                                     periods=1),
        "noise_estimates(motors)": lambda v: noise.noise_estimates(v, periods=1),
        "noise_estimates(periods)": lambda v: noise.noise_estimates([motor], periods=v),
    }


BAD_VALUES = st.one_of(
    st.sampled_from([None, "abc", "1 kg", "", [1, 2], {}, (), -1, 0, True, 1e300, 1e-300,
                     float("nan"), float("inf"), -float("inf"), 3j, b"x"]),
    st.builds(object), st.floats(), st.integers(), st.text(max_size=5),
    st.lists(st.floats(), max_size=3))


def test_bad_api_calls_raise_stickslip_errors(small_limits):
    """Wrong types and values through the Python API (330 of 1500 raised raw TypeError/
    AttributeError/LinAlgError/ZeroDivisionError): a StickslipError, or a valid result."""
    import warnings

    from stickslip.errors import StickslipError

    calls = api_calls()
    outcomes = {"refused": 0, "accepted": 0}

    @scaled(3)
    @given(name=st.sampled_from(sorted(calls)), value=BAD_VALUES)
    def case(name, value):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                calls[name](value)
                outcomes["accepted"] += 1
            except StickslipError as error:
                assert "\n" not in str(error), (name, value, str(error))
                outcomes["refused"] += 1

    case()
    print(f"\nbad API calls: {outcomes}")


def test_the_step_guard_sizes_runs_exactly():
    """validation/hardening.py: the guard's planned step count is the allocated one."""
    from stickslip.validation import all_checks

    checks = [c for c in all_checks(quick=True) if c.topic == "hardening"]
    assert len(checks) == 2
    for registered in checks:
        value = registered.compute()
        assert registered.within(value), (registered.id, value)


def test_two_identifications_on_one_folder_are_serialised(tmp_path):
    """identify's store is locked like every output: a second run on the same --out is refused
    with one line while the first holds it, and nothing of the folder is touched."""
    targets = tmp_path / "targets.toml"
    targets.write_text('[[target]]\nkind = "free_oscillation"\nvalue = "2.3 kHz"\n'
                       '[[free]]\npath = "structure.ground_stiffness"\nlower = "1e5 N/m"\n'
                       'upper = "1e7 N/m"\n')
    folder = tmp_path / "fit"
    folder.mkdir()
    store = folder / "evaluations.partial.jsonl"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    holder = subprocess.Popen([sys.executable, "-c", HOLD_LOCK, str(store)], env=env, text=True,
                              stdin=subprocess.PIPE, stdout=subprocess.PIPE)
    try:
        assert holder.stdout.readline().strip() == "held"
        err = one_line(["identify", targets, "--out", folder, "--quiet", "--no-sensitivity",
                        "--workers", "1"], "another stickslip process is writing it")
        assert str(store) in err
        assert sorted(p.name for p in folder.iterdir() if not p.name.startswith(".")) == []
    finally:
        holder.communicate("", timeout=60)
