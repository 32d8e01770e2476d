"""The option language every command speaks: motor, drive, grids, outputs, progress.

A command adds the groups it needs (``add_motor_options``, ``add_drive_options``,
``add_output_options``, ``add_progress_option``) and maps the parsed values to library calls
with the readers below; no command defines these options itself, so names, defaults, help texts
and error messages are the same everywhere.

* **motor**: ``--preset NAME`` or ``--config FILE.toml``; neither gives :data:`DEFAULT_PRESET`.
* **drive**: ``--signal NAME|FILE`` (several, spaces or commas, where a command compares them),
  ``--frequency``, ``--voltage``, ``--delay``, ``--direction``. Without ``--signal`` the drive is
  the motor's own, with every setting (signal, frequency, voltage, dead time, direction, the
  signal's own parameters). A signal name means the same in every command and in the library
  (:func:`stickslip.experiments.compare.named_signals`, a ``--calibrate`` signal): the registered
  signal with its own dead time (0 s, one pattern for the "-delay" names), at the motor's
  frequency, voltage and direction. A signal file (what ``signals optimise`` writes) keeps its
  own settings. The other options override, in every case.
* **grids**: ``START:STOP:N`` (linear) or ``START:STOP:Nlog`` (logarithmic), units on the ends.
* **outputs**: ``--out``, ``--plot`` (the formats the command writes, checked before anything
  runs), ``--json``, ``--overwrite``; each written file is reported as ``wrote PATH`` (on stderr
  with ``--json``, so that stdout stays one JSON object).
* **accuracy**: ``--tolerance`` (the error-controlled time step's tolerance, one meaning
  everywhere; not given: the fixed automatic step).
* **quantities**: a bare number where a unit is expected is taken in SI only when plausible for
  the quantity (:data:`QUANTITIES`), else a one-line error suggesting the unit.
"""

from __future__ import annotations

import contextlib
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ConfigError, FileFormatError, UnitError
from ..units import linspace_spec, quantity
from .common import print_warning, writable_path

DEFAULT_PRESET = "SPA35XS"  # Table 5.1, the thesis' lumped/LuGre reference motor
SIGNAL_FILE_SUFFIXES = (".toml", ".json")
FIGURE_FORMATS = (".png", ".svg", ".pdf")  # what matplotlib's savefig writes from the suffix
DATASET_FORMATS = (".nc", ".zarr")
PROGRESS_AFTER = 2.0  # [s] runs expected to take longer show a progress bar


# -- quantities --------------------------------------------------------------------------------
@dataclass(frozen=True)
class Quantity:
    """What an option holds: its SI unit, and where a bare number (read in SI) is plausible."""

    label: str
    unit: str  # SI unit the value is converted to
    plausible: tuple[float, float]  # range of |value| in SI for a bare number (0 always passes)
    suggestions: tuple[str, ...]  # units to suggest, most usual first


QUANTITIES = {
    # Ranges span the motors of the thesis with margin: 0.1 Hz (the current-limit test) to the
    # ultrasonic QST (Table 6.3, tens of kHz); ±1 kV (ΔV = 150 V, Fig.2.12); 1 ns steps to 1 s
    # dead times; C0 of stacks ~ 0.1-10 µF (Table 3.1: 1.2 µF); Lm ~ 0.36 H.
    "frequency": Quantity("frequency", "Hz", (1e-3, 1e7), ("Hz", "kHz")),
    "voltage": Quantity("voltage", "V", (1e-3, 1e4), ("V",)),
    "time": Quantity("time", "s", (1e-10, 1.0), ("ms", "us", "s")),
    "capacitance": Quantity("capacitance", "F", (1e-13, 1e-3), ("uF", "nF", "pF")),
    "inductance": Quantity("inductance", "H", (1e-9, 1e4), ("H", "mH")),
    "resistance": Quantity("resistance", "ohm", (1e-4, 1e10), ("ohm", "kohm")),
    "stiffness": Quantity("stiffness", "N/m", (1e-3, 1e11), ("N/m", "N/um")),
    "force": Quantity("force", "N", (1e-6, 1e5), ("N", "mN")),
    "length": Quantity("length", "m", (1e-9, 10.0), ("mm", "um", "m")),
    "distance": Quantity("distance", "m", (1e-3, 1e3), ("m", "cm")),
    "modulus": Quantity("elastic modulus", "Pa", (1e5, 1e13), ("GPa", "MPa")),
    "angle": Quantity("angle", "rad", (1e-9, 1.0), ("urad", "mrad", "rad")),
}


def _bare_number(value) -> float | None:
    """The number ``value`` is when it carries no unit, else None."""
    if isinstance(value, bool):
        return None
    if isinstance(value, (int, float, np.integer, np.floating)):
        return float(value)
    if isinstance(value, str):
        try:
            return float(value.strip())
        except ValueError:
            return None
    return None


def read_quantity(value, kind: str, option: str) -> float:
    """``value`` (text or number) as a float in the SI unit of ``kind`` (a key of QUANTITIES).

    A bare number is read in SI only when plausible for the quantity; ``--c0 1.2`` (1.2 F) is
    refused with a suggestion (``1.2uF``).
    """
    spec = QUANTITIES[kind]
    number = _bare_number(value)
    if number is not None and math.isfinite(number) and number != 0:
        low, high = spec.plausible
        if not low <= abs(number) <= high:
            raise UnitError(f"{option}: a bare {number:g} would be {number:g} {spec.unit}, not a "
                            f"plausible {spec.label}; give a unit, e.g. "
                            f"{_suggestion(number, spec)}")
    return quantity(value, spec.unit, option)


def _suggestion(number: float, spec: Quantity) -> str:
    """``number`` with the first suggested unit that makes it plausible."""
    low, high = spec.plausible
    for unit in spec.suggestions:
        if low <= abs(quantity(f"{number!r} {unit}", spec.unit)) <= high:
            return f"{number:g}{unit}"
    return f"{number:g}{spec.suggestions[0]}"


def read_grid(text: str, kind: str, option: str) -> np.ndarray:
    """``START:STOP:N`` (linear) or ``START:STOP:Nlog`` (logarithmic) in the unit of ``kind``."""
    parts = str(text).split(":")
    if len(parts) != 3:
        raise ConfigError(f"{option}: expected START:STOP:N or START:STOP:Nlog, got {text!r}")
    start, stop, count = (part.strip() for part in parts)
    logarithmic = count.lower().endswith("log")
    if logarithmic:
        count = count[:-3].strip()
    for part, end in ((start, "START"), (stop, "STOP")):
        read_quantity(part, kind, f"{option} {end}")  # plausibility of bare ends
    values = linspace_spec(f"{start}:{stop}:{count}", QUANTITIES[kind].unit, option)
    if not logarithmic:
        return values
    if values[0] <= 0:
        raise ConfigError(f"{option}: a logarithmic grid needs START > 0, got {start!r}")
    return np.geomspace(values[0], values[-1], values.size)


# -- motor -------------------------------------------------------------------------------------
def add_motor_options(parser) -> None:
    """``--preset NAME`` or ``--config FILE`` (mutually exclusive; default SPA35XS)."""
    group = parser.add_argument_group(f"motor (default {DEFAULT_PRESET})")
    group = group.add_mutually_exclusive_group()
    group.add_argument("--preset", metavar="NAME",
                       help=f"built-in motor (see `stickslip presets`; default {DEFAULT_PRESET})")
    group.add_argument("--config", metavar="FILE", help="motor description in TOML")
    parser.add_argument("--environment", metavar="NAME",
                        help="operating environment (§8.1): ambient, cold, hot, vacuum "
                             "(default ambient: the motor as given)")


def load_motor_from(args):
    """The motor of ``--preset``/``--config`` (the default preset when neither is given), in
    the ``--environment`` given."""
    from ..config import load_motor

    # A motor file may leave out the drive frequency or voltage the command line gives.
    given = {key: value for key, value in drive_overrides(args).items()
             if key in ("frequency", "amplitude")}
    motor = load_motor(preset=args.preset, config=args.config, default_preset=DEFAULT_PRESET,
                       **({"drive": given} if given else {}))
    environment = getattr(args, "environment", None)
    if environment is None:
        return motor
    from ..control.environments import in_environment

    return in_environment(motor, environment)


def motor_source(args, motor) -> dict:
    """``preset`` and ``config`` keys of a JSON report."""
    return {"preset": None if args.config else motor.name, "config": args.config}


# -- drive -------------------------------------------------------------------------------------
DRIVE_OPTIONS = ("signal", "frequency", "voltage", "delay", "direction")


def add_drive_options(parser, *, several: bool = False, exclude=()) -> None:
    """The drive group (module docstring); ``several``: ``--signal`` takes a list to compare;
    ``exclude``: options the command sets otherwise (a grid over frequency, ...)."""
    group = parser.add_argument_group("drive (default: the motor's own drive)")
    if "signal" not in exclude:
        group.add_argument("--signal", nargs="+", action="extend", metavar="NAME|FILE",
                           help="signal name (x2, x2-delay, sawtooth, qst3, ...) or signal file "
                                "(.toml/.json, as `signals optimise` writes)"
                                + ("; several, by spaces or commas" if several else ""))
    if "frequency" not in exclude:
        group.add_argument("--frequency", metavar="F", help="pattern frequency, e.g. 2kHz")
    if "voltage" not in exclude:
        group.add_argument("--voltage", metavar="V", help="peak-to-peak voltage ΔV, e.g. 150V")
    if "delay" not in exclude:
        group.add_argument("--delay", metavar="T", help="dead time after each pattern, e.g. 0.5ms")
    if "direction" not in exclude:
        group.add_argument("--direction", type=int, choices=(1, -1), help="direction, 1 or -1")
    parser.set_defaults(_several_signals=several)


def signal_names(args) -> list[str]:
    """The ``--signal`` values, split at commas."""
    values = getattr(args, "signal", None) or ()
    return [name.strip() for value in values for name in value.split(",") if name.strip()]


def drive_overrides(args) -> dict:
    """``--frequency``/``--voltage``/``--delay``/``--direction`` as signal settings (SI)."""
    from ..units import non_negative, positive

    overrides = {}
    if getattr(args, "frequency", None) is not None:
        overrides["frequency"] = positive(read_quantity(args.frequency, "frequency",
                                                        "--frequency"), "--frequency")
    if getattr(args, "voltage", None) is not None:
        overrides["amplitude"] = positive(read_quantity(args.voltage, "voltage", "--voltage"),
                                          "--voltage")
    if getattr(args, "delay", None) is not None:
        overrides["dead_time"] = non_negative(read_quantity(args.delay, "time", "--delay"),
                                              "--delay")
    if getattr(args, "direction", None) is not None:
        overrides["direction"] = args.direction
    return overrides


def drive_signals(motor, args) -> list:
    """The drive signals of the command line on ``motor`` (module docstring for the defaults)."""
    from ..signals import load_signal, make_signal, signal_from_dict

    overrides = drive_overrides(args)
    names = signal_names(args)
    own = motor.drive
    if len(names) > 1 and not getattr(args, "_several_signals", False):
        raise ConfigError(f"--signal: this command runs one signal, got {len(names)}")
    if not names:
        return [signal_from_dict({**own.to_dict(), **overrides})]
    signals = []
    for name in names:
        if Path(name).suffix.lower() in SIGNAL_FILE_SUFFIXES:
            signals.append(signal_from_dict({**load_signal(name).to_dict(), **overrides}))
        else:
            settings = {"frequency": own.frequency, "amplitude": own.amplitude,
                        "direction": own.direction, **overrides}
            signals.append(make_signal(name, **settings))
    return signals


def motor_with_drive(args, motor=None):
    """The motor of the command line (``motor``: already loaded) with its one drive signal."""
    motor = load_motor_from(args) if motor is None else motor
    (signal,) = drive_signals(motor, args)
    return motor if signal == motor.drive else motor.with_drive(signal)


# -- outputs -----------------------------------------------------------------------------------
def add_output_options(parser, *, out: tuple | str | None = None, out_required: bool = False,
                       plot: tuple | None = FIGURE_FORMATS, json: bool = True,
                       out_help: str = "") -> None:
    """``--out`` (``out``: its formats, or "DIR" for a folder), ``--plot`` (its formats),
    ``--json``, ``--overwrite``."""
    group = parser.add_argument_group("outputs")
    if out is not None:
        formats = "a folder" if out == "DIR" else "/".join(out)
        group.add_argument("--out", metavar="DIR" if out == "DIR" else "FILE",
                           required=out_required,
                           help=(out_help or "write the results") + f" ({formats})")
    if plot is not None:
        group.add_argument("--plot", metavar="FILE", help=f"write a figure ({'/'.join(plot)})")
    if json:
        group.add_argument("--json", action="store_true", help="print one JSON object")
    group.add_argument("--overwrite", action="store_true", help="replace existing output files")
    parser.set_defaults(_out_formats=out, _plot_formats=plot)


def output_path(path, formats, option: str, overwrite: bool) -> Path | None:
    """``path`` checked before anything runs: one of ``formats``, writable, not replacing a file
    unless ``overwrite``; None stays None."""
    if path is None:
        return None
    target = Path(path)
    if formats is not None and formats != "DIR" and target.suffix.lower() not in formats:
        raise FileFormatError(f"{option}: writes {'/'.join(formats)}, got {target.name!r}")
    return writable_path(target, overwrite)


def output_targets(args) -> dict:
    """``{"out": Path|None, "plot": Path|None}`` of the output group, checked (output_path)."""
    return {"out": output_path(getattr(args, "out", None), getattr(args, "_out_formats", None),
                               "--out", args.overwrite),
            "plot": output_path(getattr(args, "plot", None), getattr(args, "_plot_formats", None),
                                "--plot", args.overwrite)}


def report_written(args, *paths) -> None:
    """``wrote PATH`` for every written file (stderr under ``--json``)."""
    stream = sys.stderr if getattr(args, "json", False) else sys.stdout
    for path in paths:
        if path is not None:
            print(f"wrote {path}", file=stream)


# -- accuracy ----------------------------------------------------------------------------------
class _DefaultTolerance:
    """:data:`stickslip.compile.DEFAULT_TOLERANCE` in a help text, read when help is printed
    (building the parser does not import the compiler, numba and scipy with it)."""

    def __str__(self) -> str:
        from ..compile import DEFAULT_TOLERANCE

        return f"{DEFAULT_TOLERANCE:g}"


def add_tolerance_option(parser) -> None:
    """``--tolerance TOL``: the error-controlled kernel's tolerance (stickslip.compile)."""
    action = parser.add_argument(
        "--tolerance", metavar="TOL",
        help="error-controlled time step with this local error tolerance, relative to the "
             "actuator's stroke (e.g. %(example)s; smaller is more accurate and slower; "
             "default: the fixed automatic step)")
    action.example = _DefaultTolerance()  # argparse fills %(example)s from the action


def tolerance(args) -> float | None:
    """``--tolerance`` as a number in (0, 0.1] (None: not given, the fixed automatic step)."""
    from ..compile import checked_tolerance

    if getattr(args, "tolerance", None) is None:
        return None
    try:
        value = float(args.tolerance)
    except ValueError:
        raise ConfigError(f"--tolerance: expected a number, got {args.tolerance!r:.60}") from None
    try:
        return checked_tolerance(value)
    except ConfigError as error:
        raise ConfigError(f"--{error}") from None


# -- periods -----------------------------------------------------------------------------------
def add_periods_option(parser, help: str, default: int | None = None) -> None:
    """``--periods N``: how many drive periods a command runs (what they count: ``help``)."""
    parser.add_argument("--periods", type=int, metavar="N", default=default, help=help)


def periods(args, minimum: int = 1) -> int | None:
    """``--periods`` checked against the ``minimum`` the command needs (None: not given)."""
    if args.periods is not None and args.periods < minimum:
        raise ConfigError(f"--periods must be >= {minimum}, got {args.periods}")
    return args.periods


# -- progress ----------------------------------------------------------------------------------
def add_progress_option(parser) -> None:
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


SCHEDULER_ENV = "STICKSLIP_SCHEDULER"  # a Dask scheduler every sweep command runs on


def add_workers_option(parser, default: int | None = None, why: str = "") -> None:
    """``--workers N`` (``default`` None is one process per core) and ``--scheduler ADDRESS``
    (a Dask cluster; default $STICKSLIP_SCHEDULER): every sweep of the command runs there."""
    shown = "one per core" if default is None else f"{default}{why}"
    parser.add_argument("--workers", type=int, metavar="N", default=default,
                        help=f"processes (default: {shown})")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help=f"run the sweep on a Dask cluster: tcp://HOST:8786 (tls://...), or "
                             f"'local' for a local cluster of --workers processes (default "
                             f"${SCHEDULER_ENV}; needs the dask extra; docs/distributed.md)")


def workers(args) -> int | None:
    """``--workers`` checked (>= 1; None: one per core)."""
    if args.workers is not None and args.workers < 1:
        raise ConfigError(f"--workers must be >= 1, got {args.workers}")
    return args.workers


def scheduler(args) -> str | None:
    """``--scheduler`` (else $STICKSLIP_SCHEDULER) checked, for commands that take it; None:
    the local processes of ``--workers``."""
    import os

    if not hasattr(args, "scheduler"):
        return None
    address = args.scheduler
    option = "--scheduler"
    if address is None and os.environ.get(SCHEDULER_ENV, "").strip():
        address, option = os.environ[SCHEDULER_ENV], f"${SCHEDULER_ENV}"
    if address is None:
        return None
    from ..experiments.distributed import check_address, require_dask

    address = check_address(address, option)
    require_dask(option)
    return address


@contextlib.contextmanager
def sweep_backend(args):
    """Every sweep of the command inside runs on the Dask cluster of :func:`scheduler` (the
    sweep engine's ``use_backend``; connected on the first sweep, closed at the end); nothing
    changes without one."""
    address = scheduler(args)
    if address is None:
        yield None
        return
    from ..experiments.distributed import Dask
    from ..experiments.sweep import use_backend

    with Dask(address, workers=workers(args)) as backend, use_backend(backend):
        if address != "local":
            backend.client  # a scheduler that does not answer is refused before anything runs
        yield backend


def show_progress(args) -> bool:
    """Progress bars go to stderr, when it is a terminal and ``--quiet`` is not given."""
    return not getattr(args, "quiet", False) and sys.stderr.isatty()


def progress(items, args, description: str, total: int | None = None):
    """``items`` wrapped in a tqdm bar on stderr (disabled by :func:`show_progress`), drawn
    once the run has lasted PROGRESS_AFTER seconds."""
    from tqdm import tqdm

    return tqdm(items, total=total, desc=description, file=sys.stderr, leave=False,
                disable=not show_progress(args), delay=PROGRESS_AFTER)


@contextlib.contextmanager
def progress_callback(args, description: str, unit: str = "step"):
    """A ``report(done, total)`` callback drawing a tqdm bar, as :func:`progress`; None when
    bars are off (the library then runs without reporting)."""
    if not show_progress(args):
        yield None
        return
    from tqdm import tqdm

    with tqdm(total=0, desc=description, unit=unit, file=sys.stderr, leave=False,
              delay=PROGRESS_AFTER) as bar:
        def report(done: int, total: int) -> None:
            bar.total = total
            bar.update(done - bar.n)

        yield report


# -- warnings ----------------------------------------------------------------------------------
HARMONICS_SEEN = 20  # harmonics of the drive looked at for the mode they excite (Fig.6.11)


def against_direction_reason(motor) -> str:
    """Why ``motor``'s drive can move it backwards. Through the stuck motor (contact as a spring,
    Fig.5.7) each harmonic of the drive above a stuck mode is phase-inverted, which reverses the
    shape the oscillating mass follows; the reason names the one of those harmonics with the
    largest response of the oscillating mass, the stuck mode below it, and its share."""
    from ..compile import linear_part, stuck_modes
    from ..experiments.frf import frequency_response

    signal = motor.drive
    _, a_n, b_n = signal.fourier(HARMONICS_SEEN)
    harmonics = np.arange(1, HARMONICS_SEEN + 1) / signal.period
    response = np.hypot(a_n, b_n) * np.abs(frequency_response(motor, harmonics))
    share = response / max(float(response.sum()), 1e-300)
    modes, _ = stuck_modes(motor, linear_part(motor))
    above = modes.size > 0 and harmonics > modes[0]
    if not np.any(above):
        k = int(np.argmax(response))
        return (f"harmonic {k + 1} of the drive ({harmonics[k]:.4g} Hz) carries "
                f"{share[k]:.0%} of the oscillating mass's response, below every stuck mode")
    k = int(np.argmax(np.where(above, response, -1.0)))
    mode = modes[modes < harmonics[k]][-1]
    return (f"harmonic {k + 1} of the drive ({harmonics[k]:.4g} Hz, {share[k]:.0%} of the "
            f"oscillating mass's response) lies above the stuck mode at {mode:.4g} Hz, which "
            f"inverts its phase")


def warn_if_against_direction(motor, speed: float) -> None:
    """One line on stderr when a steady ``speed`` [m/s] opposes the commanded direction."""
    direction = motor.drive.direction
    if not speed * direction < 0:  # along it, zero or NaN: no warning
        return
    from ..experiments.compare import stalled

    if not stalled(motor, speed):
        print_warning(f"{motor.name} moves against the commanded direction {direction:+d} "
                      f"({speed * 1e3:+.3g} mm/s): {against_direction_reason(motor)}")
