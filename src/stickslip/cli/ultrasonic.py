"""``stickslip ultrasonic tune|size|heat``: the ultrasonic SPA of §6.2.4 (Eq.6.11, Fig.6.17-6.21)."""

from __future__ import annotations

import math

from ..errors import ConfigError
from ..units import positive, quantity
from .common import print_json, shown
from .options import (add_drive_options, add_motor_options, add_output_options,
                      add_periods_option, add_progress_option, motor_source, motor_with_drive,
                      output_targets, periods, progress_callback, read_quantity,
                      report_written)


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "ultrasonic", help="ultrasonic SPA: two-mode QST tuning, shell sizing, heating (§6.2.4)")
    commands = parser.add_subparsers(dest="ultrasonic_command", metavar="ACTION")
    commands.required = True

    tune = commands.add_parser(
        "tune", help="C, D and Φ of the ultrasonic QST (Eq.6.11) from the model or measured tones",
        description="Compute the weights C, D and the phase Φ of the ultrasonic QST (Eq.6.11) "
                    "that make the contact point's displacement a QST (harmonic ratio --ratio, "
                    "default 1/3, with the sawtooth phase of --direction), from the model's "
                    "single-tone responses at f and 2f (default), from a CSV of measured tones "
                    "(--tones: frequency[Hz],amplitude[um] and optionally phase[deg],voltage[V]) "
                    "or from two amplitudes (--amplitudes 2.78um,2.76um, optionally --phases). "
                    "D is the harmonic's full voltage weight (the reading of Eq.6.11 that gives "
                    "the thesis' D = 0.34); the JSON's D_literal_reading is the other one. With "
                    "--periods the tuned drive is simulated in both directions (the backward one "
                    "retuned to the time mirror of the displacement): speed, asymmetry, regime "
                    "(slip-slip or stick-slip, fraction of time stuck per cycle), start-up, the "
                    "displacement's harmonic ratio and phase. --out writes the tuned signal "
                    "(.toml/.json) for --signal FILE.")
    add_motor_options(tune)
    add_drive_options(tune, exclude=("signal", "delay"))
    group = tune.add_argument_group("tones (default: the model's at f and 2f)")
    group.add_argument("--tones", metavar="FILE", help="CSV of the two measured tones")
    group.add_argument("--amplitudes", metavar="A1,A2",
                       help="displacement amplitudes of the two tones at one voltage, e.g. "
                            "2.78um,2.76um")
    group.add_argument("--phases", metavar="P1,P2",
                       help="their phases against the voltage, e.g. -90deg,90deg (default: "
                            "both at resonance, -90°)")
    tune.add_argument("--ratio", help="displacement harmonic ratio (default 1/3, Eq.6.4)")
    tune.add_argument("--optimise", choices=("speed", "symmetry"),
                      help="search the displacement ratio and phase on the model for the "
                           "fastest forward run or the most symmetric fast one")
    add_periods_option(tune, "simulate the tuned drive for this many periods, both "
                             "directions (forward: the direction requested)")
    add_output_options(tune, out=(".toml", ".json"), out_help="write the tuned signal")
    add_progress_option(tune)
    tune.set_defaults(handler=run_tune)

    size = commands.add_parser(
        "size", help="shaft dimension giving f2/f1 = 2 by FEM (Fig.6.17, Table 6.3)",
        description="Find the value of one shaft dimension (--parameter) of a geometry "
                    "(default us-spa) for which its second actuation mode sits at --ratio times "
                    "the first (default 2, the QST's harmonic), by Brent's method on the "
                    "embedded FEM; report f1, f2, the ratio error against the ideal harmonic "
                    "(Table 6.3: 42.2 against 43.8 kHz, 3.7 %) and whether f1 clears --min-f1. "
                    "--study runs a mesh refinement study of the nominal geometry instead.")
    size.add_argument("--geometry", default="us-spa", metavar="NAME|FILE",
                      help="shipped geometry name or geometry TOML (default us-spa)")
    size.add_argument("--parameter", default="shaft_thickness",
                      choices=("shaft_thickness", "shaft_length"),
                      help="the dimension sized (default shaft_thickness)")
    size.add_argument("--ratio", type=float, default=2.0, help="f2/f1 sought (default 2)")
    size.add_argument("--min-f1", default="20kHz", help="lower bound on f1 (default 20kHz)")
    size.add_argument("--bounds", metavar="LOW,HIGH",
                      help="search bracket, e.g. 0.25mm,0.45mm (default 0.5x and 2x nominal)")
    size.add_argument("--pinned", action="store_true",
                      help="hold the contact pin along y (default: free, as §6.2.4 assumes)")
    size.add_argument("--refinement", type=int, default=1, help="mesh refinement (default 1)")
    size.add_argument("--study", metavar="R1,R2,...",
                      help="mesh refinement study over these refinements, e.g. 1,2,3")
    add_output_options(size, plot=None)
    size.set_defaults(handler=run_size)

    heat = commands.add_parser(
        "heat", help="loss power, steady temperature and safe duty of the drive (Fig.6.20)",
        description="Dielectric (π·f·C·V²·tan δ per harmonic) and mechanical (modal Q) loss "
                    "power of the motor's drive, the steady temperature of a lumped thermal "
                    "model against the Curie temperature (190 °C, Fig.6.20) and the safe "
                    "continuous duty; both losses scale with V², the duty limit as 1/V². "
                    "Defaults are the assumptions of stickslip.heating.")
    add_motor_options(heat)
    add_drive_options(heat)
    thermal = heat.add_argument_group("thermal model (default: stickslip.heating's assumptions)")
    thermal.add_argument("--tan-delta", type=float, help="dielectric loss tangent tan δ")
    thermal.add_argument("--heat-capacity", help="heat capacity, e.g. 4.2J/K")
    thermal.add_argument("--conductance", help="thermal conductance to ambient, e.g. 0.135W/K")
    thermal.add_argument("--ambient", type=float, help="ambient temperature [°C]")
    thermal.add_argument("--limit", type=float, help="temperature limit [°C] (default: Curie)")
    add_output_options(heat)
    heat.set_defaults(handler=run_heat)


# ---------------------------------------------------------------------- tune
def _pair(text, unit: str, option: str) -> tuple[float, float]:
    parts = [part.strip() for part in str(text).split(",")]
    if len(parts) != 2 or not all(parts):
        raise ConfigError(f"{option}: expected two values separated by a comma, got {text!r}")
    return tuple(quantity(part, unit, option) for part in parts)


def _ratio(text) -> float:
    if text is None:
        from ..ultrasonic import QST_HARMONIC_RATIO

        return QST_HARMONIC_RATIO
    if "/" in str(text):
        top, _, bottom = str(text).partition("/")
        try:
            value = float(top) / float(bottom)
        except (ValueError, ZeroDivisionError):
            raise ConfigError(f"--ratio: expected a number or a fraction, got {text!r}") from None
    else:
        value = quantity(text, "dimensionless", "--ratio")
    return positive(value, "--ratio")


def _tones(args, motor):
    from .. import ultrasonic

    if args.tones is not None and args.amplitudes is not None:
        raise ConfigError("give --tones or --amplitudes, not both")
    if args.phases is not None and args.amplitudes is None:
        raise ConfigError("--phases goes with --amplitudes (a --tones file has its own column)")
    frequency = motor.drive.frequency
    if args.tones is not None:
        return ultrasonic.read_tones(args.tones), "measured (file)"
    if args.amplitudes is not None:
        amplitudes = _pair(args.amplitudes, "m", "--amplitudes")
        phases = None if args.phases is None else _pair(args.phases, "rad", "--phases")
        return ultrasonic.read_tones_or_numbers(
            amplitudes=amplitudes, phases=phases,
            frequencies=(frequency, 2 * frequency)), "measured (numbers)"
    return (ultrasonic.model_tone(motor, frequency),
            ultrasonic.model_tone(motor, 2 * frequency)), "model"


def run_tune(args) -> int:
    from .. import ultrasonic
    from ..metrics import asymmetry
    from ..signals import save_signal
    from ..simulate import simulate

    targets = output_targets(args)
    periods(args, minimum=8)
    if targets["plot"] is not None and args.periods is None:
        raise ConfigError("--plot draws the simulated displacements: give --periods")
    motor = motor_with_drive(args)
    direction = motor.drive.direction
    tones, source = _tones(args, motor)
    tuning = ultrasonic.tune_qst(*tones, ratio=_ratio(args.ratio), direction=direction)
    optimised = None
    if args.optimise is not None:
        if source != "model" or args.ratio is not None:
            raise ConfigError("--optimise searches the model's tuning: leave out --tones, "
                              "--amplitudes and --ratio")
        optimised = ultrasonic.optimise_qst(motor, args.optimise)
        tuning = optimised["forward" if direction == 1 else "backward"]
    tuned = ultrasonic.tuned_motor(motor, tuning)
    report = {"motor": motor.name, **motor_source(args, motor), "tones_from": source,
              "tones": [{"frequency": t.frequency, "amplitude": t.amplitude, "phase": t.phase,
                         "voltage": t.voltage} for t in tones],
              **tuning.to_dict(), "signal": tuned.drive.to_dict(),
              "amplifier": ultrasonic.amplifier_demand(tuned)}
    if optimised is not None:
        report["optimised"] = {key: optimised[key] for key in (
            "objective", "ratio", "phase_offset", "forward_speed", "backward_speed", "asymmetry")}
    runs = {}
    if args.periods is not None:
        for sign, key in ((1, "forward"), (-1, "backward")):
            phase = tuning.displacement_phase if sign == 1 else ultrasonic.reversed_phase(
                tuning.displacement_phase)
            directed = ultrasonic.tuned_motor(motor, ultrasonic.tune_qst(
                *tones, ratio=tuning.ratio, displacement_phase=phase))
            with progress_callback(args, f"ultrasonic {key}") as report_steps:
                runs[key] = simulate(directed, periods=args.periods, progress=report_steps)
            report[key] = ultrasonic.summary(runs[key])
        report["asymmetry"] = asymmetry(report["forward"]["mean_speed"],
                                        report["backward"]["mean_speed"])
    if targets["out"] is not None:
        save_signal(tuned.drive, targets["out"], overwrite=args.overwrite)
    if targets["plot"] is not None:
        runs["forward"].plot(targets["plot"])
    if args.json:
        print_json(report)
        report_written(args, targets["out"], targets["plot"])
        return 0
    print(f"{motor.name}: ultrasonic QST at {shown(motor.drive.frequency, 'kHz', '.4g')} and "
          f"{shown(motor.drive.amplitude, 'V', '.4g')}, tones from the {source}")
    for tone in tones:
        phase = "" if tone.phase is None else f", phase {shown(tone.phase, '°', '.1f')}"
        print(f"  tone {shown(tone.frequency, 'kHz', '.4g')}: "
              f"{shown(tone.amplitude, 'µm', '.3g')} at {shown(tone.voltage, 'V', '.3g')}{phase}")
    print(f"  C = {tuning.first_mode_weight:.3g}, D = {tuning.second_mode_weight:.3g}, "
          f"Φ = {shown(tuning.harmonic_phase, '°', '.1f')}  (Eq.6.11 read literally, D·1/3: "
          f"D = {tuning.literal_second_weight:.3g})")
    if optimised is not None:
        print(f"  optimised for {optimised['objective']}: displacement ratio "
              f"{optimised['ratio']:.3g}, phase offset {shown(optimised['phase_offset'], '°', '.0f')}"
              f", {shown(optimised['forward_speed'], 'mm/s', '.3g')} / "
              f"{shown(optimised['backward_speed'], 'mm/s', '.3g')}")
    demand = report["amplifier"]
    limit = "ideal amplifier" if demand["current_limit"] is None else (
        f"limit {shown(demand['current_limit'], 'A', '.3g')}"
        + ("" if demand["follows"] else ": NOT followed"))
    print(f"  amplifier: peak current {shown(demand['peak_current'], 'A', '.3g')} ({limit})")
    for key in runs:
        s = report[key]
        print(f"  {key}: {shown(s['mean_speed'], 'mm/s', '.3g')}, {s['regime']} (stuck "
              f"{s['stuck_fraction']:.1%} of a cycle), harmonic ratio {s['ratio']:.3f}, "
              f"phase {shown(s['displacement_phase'], '°', '.1f')}, pattern settled after "
              f"{s['pattern_settled_cycle']} cycles")
    if runs:
        print(f"  asymmetry (|v+| − |v−|)/mean: {report['asymmetry']:+.3f}")
    report_written(args, targets["out"], targets["plot"])
    return 0


# ---------------------------------------------------------------------- size
def run_size(args) -> int:
    from ..fem.sizing import refinement_study, size_shell

    output_targets(args)
    if args.refinement < 1:
        raise ConfigError(f"--refinement must be >= 1, got {args.refinement}")
    overrides = {"refinement": args.refinement}
    if args.pinned:
        overrides["pinned_pin"] = True
    if args.study is not None:
        try:
            levels = [int(part) for part in args.study.split(",")]
        except ValueError:
            raise ConfigError(f"--study: expected refinements like 1,2,3, got "
                              f"{args.study!r}") from None
        if len(levels) < 2 or min(levels) < 1:
            raise ConfigError(f"--study: expected two or more refinements >= 1, got "
                              f"{args.study!r}")
        overrides.pop("refinement")
        study = refinement_study(args.geometry, levels, overrides)
        changes = study.relative_changes()
        payload = {"geometry": args.geometry, "pinned_pin": args.pinned,
                   "refinements": list(study.refinements), "nodes": list(study.nodes),
                   "f1": list(study.first), "f2": list(study.second),
                   "relative_changes": [list(c) for c in changes],
                   "converged_1_percent": study.converged()}
        if args.json:
            print_json(payload)
            return 0
        print(f"{args.geometry}: mesh refinement study of the first two actuation modes")
        for index, (level, nodes, f1, f2) in enumerate(zip(*[payload[k] for k in (
                "refinements", "nodes", "f1", "f2")])):
            change = "" if index == 0 else (f"  (change {changes[index - 1][0]:.2%}, "
                                            f"{changes[index - 1][1]:.2%})")
            print(f"  refinement {level}: {nodes} nodes, f1 {shown(f1, 'kHz', '.5g')}, "
                  f"f2 {shown(f2, 'kHz', '.5g')}{change}")
        return 0
    bounds = None if args.bounds is None else _pair(args.bounds, "m", "--bounds")
    min_first = positive(read_quantity(args.min_f1, "frequency", "--min-f1"), "--min-f1")
    sizing = size_shell(args.geometry, args.parameter, args.ratio, min_first, bounds, overrides)
    if args.json:
        print_json({**sizing.to_dict(), "pinned_pin": args.pinned})
        return 0
    print(f"{sizing.geometry}: {args.parameter} = {shown(sizing.value, 'mm', '.4g')} gives "
          f"f2/f1 = {sizing.achieved_ratio:.4f} (sought {sizing.ratio:g}, "
          f"{len(sizing.evaluations)} FEM runs)")
    print(f"  f1 {shown(sizing.first, 'kHz', '.4g')}, f2 {shown(sizing.second, 'kHz', '.4g')}; "
          f"ratio error {sizing.ratio_error:.2%}; f1 "
          f"{'above' if sizing.first_above_target else 'BELOW'} "
          f"{shown(sizing.min_first, 'kHz', '.3g')}")
    return 0


# ---------------------------------------------------------------------- heat
def run_heat(args) -> int:
    from ..heating import Thermal, heating, temperature_history

    targets = output_targets(args)
    settings = {}
    if args.tan_delta is not None:
        settings["loss_tangent"] = args.tan_delta
    if args.heat_capacity is not None:
        settings["heat_capacity"] = quantity(args.heat_capacity, "J/K", "--heat-capacity")
    if args.conductance is not None:
        settings["conductance"] = quantity(args.conductance, "W/K", "--conductance")
    if args.ambient is not None:
        settings["ambient"] = args.ambient
    if args.limit is not None:
        settings["limit"] = args.limit
    for key, value in settings.items():
        if isinstance(value, float) and not math.isfinite(value):
            raise ConfigError(f"--{key.replace('_', '-')}: must be finite, got {value!r}")
    motor = motor_with_drive(args)
    result = heating(motor, Thermal(**settings))
    if targets["plot"] is not None:
        _plot_heating(result, temperature_history, targets["plot"])
    payload = {"motor": motor.name, **motor_source(args, motor),
               "signal": motor.drive.to_dict(), **result.to_dict()}
    if args.json:
        print_json(payload)
        report_written(args, targets["plot"])
        return 0
    print(f"{motor.name}: {motor.drive.name} at {shown(motor.drive.frequency, 'kHz', '.4g')}, "
          f"{shown(motor.drive.amplitude, 'V', '.4g')}")
    print(f"  loss power {shown(result.power, 'W', '.3g')} (dielectric "
          f"{shown(result.dielectric, 'W', '.3g')}, mechanical "
          f"{shown(result.mechanical, 'W', '.3g')})")
    print(f"  steady temperature {result.steady_temperature:.1f} °C "
          f"({'below' if result.steady_temperature < result.thermal.limit else 'ABOVE'} "
          f"{result.thermal.limit:g} °C), time constant {shown(result.thermal.time_constant, 's', '.3g')}")
    print(f"  safe duty {result.safe_duty:.0%}; continuous up to "
          f"{shown(result.continuous_voltage, 'V', '.4g')}")
    report_written(args, targets["plot"])
    return 0


def _plot_heating(result, history, path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    tau = result.thermal.time_constant
    times = np.linspace(0, 5 * tau, 200)
    figure, axis = plt.subplots(figsize=(6, 4))
    axis.plot(times, history(result, times), label="continuous")
    if result.safe_duty < 1:
        axis.plot(times, history(result, times, result.safe_duty),
                  label=f"duty {result.safe_duty:.0%}")
    axis.axhline(result.thermal.limit, color="r", linestyle="--", label="limit")
    axis.set_xlabel("time [s]")
    axis.set_ylabel("temperature [°C]")
    axis.legend()
    figure.tight_layout()
    figure.savefig(path)
    plt.close(figure)
