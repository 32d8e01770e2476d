"""Output of `stickslip design`: the Pareto front, the motor files of the best designs and an
HTML report per design (milestones, predicted performance against the spec, figures, and the
flow of Fig.7.1 telling which step each result comes from).

Files in the output folder: ``pareto.csv`` and ``pareto.json`` (the front, SI), ``design-01.toml``
(the best by the spec's priority), ``design-02.toml``, … (motor files every other command loads
with ``--config``), ``design-NN.html`` with ``design-NN-loadcurve.png`` and
``design-NN-displacements.png``, and, on request, a full datasheet folder ``design-NN-datasheet/``
(:func:`stickslip.experiments.datasheet.write_datasheet`). Nothing that exists is replaced
unless ``overwrite``.
"""

from __future__ import annotations

import csv
import html
import json
import math
from pathlib import Path

from ..outputs import to_jsonable, writable_path
from .. import pages
from ..errors import OutputExistsError, StickslipError
from ..signals import _toml_value
from . import milestones as ms
from .search import Candidate, DesignResult, contact_spec, design_motor, motor_table, screen

# Fig.7.1: mechanical design (milestones), then performance estimation (models).
FLOW = (("I", "mechanical design: milestones", "§7.2 Fig.7.1 (pre-sizing)"),
        ("II", "lumped model: search and steady speeds", "§7.2 Fig.7.1, chapter 5"),
        ("III", "lumped model: load curve, noise estimate", "§7.2 Fig.7.1, §2.2.4, §6.2"),
        ("IV", "hybrid FEM/lumped model: steady speeds on a modes file (with --modes)",
         "§7.2 Fig.7.1, §5.3"))

CSV_FIELDS = ("design", "actuator", "oscillating_mass", "moving_mass", "normal_force", "signal",
              "frequency", "dead_time", "forward_speed", "backward_speed", "speed_error",
              "blocked_force", "mass", "peak_current", "dba")


def motor_toml(table: dict) -> str:
    """A motor table (:func:`.search.motor_table`) as TOML: scalars, ``{ value, source }``
    inline tables, then sub-tables."""
    lines: list[str] = []

    def scalar(value) -> str:
        if isinstance(value, dict):
            return "{ " + ", ".join(f"{k} = {scalar(v)}" for k, v in value.items()) + " }"
        return _toml_value(value)

    def section(prefix: str, body: dict) -> None:
        plain = {k: v for k, v in body.items()
                 if not isinstance(v, dict) or "value" in v}
        nested = {k: v for k, v in body.items() if isinstance(v, dict) and "value" not in v}
        if prefix:
            lines.append(f"\n[{prefix}]")
        lines.extend(f"{key} = {scalar(value)}" for key, value in plain.items())
        for key, value in nested.items():
            section(f"{prefix}.{key}" if prefix else key, value)

    section("", table)
    return "\n".join(lines).lstrip() + "\n"


def csv_fields(spec) -> tuple[str, ...]:
    """The Pareto CSV's columns: CSV_FIELDS (contact side, SI) and, with a mechanism, the
    gear ratio when searched and the speeds and blocked force in the mechanism's coordinate
    (SI: rad/s and N·m of a rotary body, m/s and N after a gear)."""
    if spec.mechanism is None:
        return CSV_FIELDS
    c = spec.coordinate(spec.nominal_ratio)
    force = {"rad": "blocked_torque"}.get(c.unit, "output_blocked_force")
    return CSV_FIELDS + (("gear_ratio",) if spec.gear_ratio else ()) + (
        f"forward_{c.speed_name}", f"backward_{c.speed_name}", force)


def _coordinate(spec, candidate: Candidate):
    """The mechanism's coordinate of ``candidate`` (its gear ratio when searched)."""
    return spec.coordinate(candidate.case.get("gear_ratio"))


def _row(result: DesignResult, index: int | None, candidate: Candidate) -> dict:
    case, r = candidate.case, candidate.result
    row = _contact_row(result, index, candidate)
    if result.spec.mechanism is not None:
        c = _coordinate(result.spec, candidate)
        extra = dict(zip(csv_fields(result.spec)[len(CSV_FIELDS):],
                         ((case["gear_ratio"],) if "gear_ratio" in case else ()) + (
                             r["forward_speed"] * c.scale, r["backward_speed"] * c.scale,
                             r.get("blocked_force", math.nan) * c.force_factor)))
        row.update(extra)
    return row


def _contact_row(result: DesignResult, index: int | None, candidate: Candidate) -> dict:
    case, r = candidate.case, candidate.result
    return {"design": "" if index is None else f"design-{index:02d}",
            "actuator": case["actuator"], "oscillating_mass": case["oscillating_mass"],
            "moving_mass": case["moving_mass"], "normal_force": case["normal_force"],
            "signal": case["signal"], "frequency": case["frequency"],
            "dead_time": case["dead_fraction"] / case["frequency"],
            "forward_speed": r["forward_speed"], "backward_speed": r["backward_speed"],
            "speed_error": candidate.speed_error,
            "blocked_force": r.get("blocked_force", math.nan),
            "mass": candidate.mass(result.settings.actuators),
            "peak_current": r["peak_current"], "dba": r["dba"]}


def hybrid_speeds(motor, modes) -> tuple[float, float]:
    """Steady speeds [m/s] (forward, backward) of ``motor`` with its structure replaced by the
    modes file ``modes`` (the hybrid FEM/lumped model of §5.3, step IV of Fig.7.1)."""
    from ..experiments.batch import steady_speeds
    from ..structure.modal_structure import load_modal_structure

    hybrid = motor.replace(structure=load_modal_structure(modes))
    forward, backward = steady_speeds([hybrid, hybrid.with_drive(hybrid.drive.reversed())])
    return forward.mean_speed, backward.mean_speed


def slip_ratio(run) -> float:
    """Pin sliding per metre of moving-mass travel in a simulated run (1 for ideal stick-slip;
    :func:`stickslip.tribology.wear.sliding_per_operating_cycle` over a 1 m cycle), from the
    steady half of the run."""
    from ..tribology.wear import sliding_per_operating_cycle

    data = run.dataset
    half = data["time"].size // 2
    width = 1.0  # the pin's sliding does not depend on the contact width
    return sliding_per_operating_cycle(
        data["time"].values[half:], data["oscillating_displacement"].values[half:],
        data["moving_displacement"].values[half:], width, cycle_path=1.0).pin


def lifetime_wear(spec, candidate: Candidate, run):
    """The pin's wear over the spec's lifetime at the design's preload, with the sliding per
    cycle of the design's own simulated run (``None`` without a lifetime target)."""
    if spec.lifetime is None:
        return None
    ratio = slip_ratio(run)
    return ms.pin_wear(candidate.case["normal_force"], spec.lifetime, ms.cycle_path(spec),
                       ratio), ratio


def write_outputs(result: DesignResult, folder, *, count: int = 3, overwrite: bool = False,
                  load_curves: bool = True, datasheets: bool = False, modes=None,
                  progress: bool = False) -> list[Path]:
    """Write the front, the best ``count`` designs and their reports to ``folder``;
    ``modes``: a modes file on which the best designs are checked by the hybrid model."""
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise OutputExistsError(f"{folder} exists and is not a folder")
    folder.mkdir(parents=True, exist_ok=True)
    best = result.best(count)
    names = [f"design-{i:02d}" for i in range(1, len(best) + 1)]
    files = ["pareto.csv", "pareto.json"] + [
        f"{n}{suffix}" for n in names
        for suffix in (".toml", ".html", "-loadcurve.png", "-displacements.png")]
    targets = {name: writable_path(folder / name, overwrite) for name in files}
    if datasheets:
        for n in names:
            sheet = folder / f"{n}-datasheet"
            if sheet.exists() and not overwrite:
                raise OutputExistsError(f"{sheet} exists; pass --overwrite to replace it")
    written = []
    rows = []
    front = result.front
    index_of = {id(c): i for i, c in enumerate(best, start=1)}
    for candidate in front:
        rows.append(_row(result, index_of.get(id(candidate)), candidate))
    with targets["pareto.csv"].open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=csv_fields(result.spec))
        writer.writeheader()
        writer.writerows(rows)
    written.append(targets["pareto.csv"])
    summary = {"specification": result.spec.name, "objectives": list(result.objectives),
               "seed": result.seed, "budget": result.budget,
               "evaluated": len(result.candidates),
               "simulated": sum(c.simulated for c in result.candidates),
               "front": rows}
    targets["pareto.json"].write_text(json.dumps(to_jsonable(summary), indent=2) + "\n")
    written.append(targets["pareto.json"])
    for name, candidate in zip(names, best):
        written += _design_files(result, candidate, name, targets, folder, load_curves,
                                 datasheets, modes, progress)
    return written


def _design_files(result, candidate, name, targets, folder, load_curves, datasheets, modes,
                  progress):
    from ..experiments.loadcurve import load_curves as curves_of, plot_load_curves
    from ..simulate import simulate

    spec = result.spec
    actuator = result.settings.actuators[candidate.case["actuator"]]
    table = motor_table(spec, actuator, candidate.case)
    table["name"] = f"{spec.name}-{name}"
    targets[f"{name}.toml"].write_text(
        f"# {name} of the specification {spec.name} (`stickslip design`).\n" + motor_toml(table))
    written = [targets[f"{name}.toml"]]
    motor = design_motor(spec, actuator, candidate.case)
    run = simulate(motor, periods=12)
    run.plot(targets[f"{name}-displacements.png"], periods=4)
    written.append(targets[f"{name}-displacements.png"])
    curves = None
    if load_curves:
        try:
            curves = curves_of(motor)
            plot_load_curves(curves, targets[f"{name}-loadcurve.png"])
            written.append(targets[f"{name}-loadcurve.png"])
        except StickslipError as error:
            curves = str(error)
    if datasheets:
        from ..experiments.datasheet import write_datasheet

        written.append(write_datasheet(motor, folder / f"{name}-datasheet", progress=progress))
    hybrid = None if modes is None else hybrid_speeds(motor, modes)
    page = targets[f"{name}.html"]
    page.write_text(_html(result, candidate, name, curves, datasheets, hybrid,
                          lifetime_wear(spec, candidate, run)))
    written.append(page)
    return written


def performance_rows(result: DesignResult, candidate: Candidate, curves, hybrid=None,
                     wear=None) -> list[tuple]:
    """(quantity, predicted, target, unit, passed, Fig.7.1 step) of a design; ``hybrid``: its
    (forward, backward) speeds on the hybrid model; ``wear``: :func:`lifetime_wear`."""
    spec, r = result.spec, candidate.result
    c = _coordinate(spec, candidate)  # speeds and forces in the mechanism's coordinate
    speed = c.speed_label().rsplit(" [", 1)[0]
    force_name = c.force_label().rsplit(" [", 1)[0]

    def speed_row(label, value, target, step):
        return (f"no-load {speed}, {label}", abs(value) * c.speed_factor,
                f"{target.value * c.display_factor:.4g} ± {target.tolerance:.0%}",
                c.speed_unit, target.within(abs(value) * c.scale), step)

    rows = [speed_row("forward", r["forward_speed"], spec.speed, "II"),
            speed_row("backward", r["backward_speed"], spec.backward_speed, "II"),
            ("peak drive current (smooth parts)", r["peak_current"],
             f"≤ {spec.current_limit:.3g}", "A", r["peak_current"] <= spec.current_limit, "II")]
    if spec.force is not None:
        required = ms.required_force(contact_spec(spec, candidate.case)) * c.force_factor
        rows.append((f"{spec.force_mode} force target: simulated blocked {force_name}, worse "
                     f"direction (search)", r.get("blocked_force", math.nan) * c.force_factor,
                     f"≥ {required:.3g} (target − tolerance + payload weight)", c.force_unit,
                     candidate.force_ok, "III"))
    if isinstance(curves, dict):
        for direction, label in ((1, "forward"), (-1, "backward")):
            force = curves[direction].blocked_force * c.force_factor
            target = "—" if spec.force is None else f"≥ {spec.force.low:.3g}"
            passed = None if spec.force is None else force >= spec.force.low
            rows.append((f"blocked {force_name}, {label}", force, target, c.force_unit,
                         passed, "III"))
    elif isinstance(curves, str):
        rows.append((f"blocked {force_name}", math.nan, curves, c.force_unit, None, "III"))
    if hybrid is not None:
        for value, label, target in ((hybrid[0], "forward", spec.speed),
                                     (hybrid[1], "backward", spec.backward_speed)):
            rows.append(speed_row(f"{label}, hybrid model", value, target, "IV"))
    if wear is not None:
        worn, ratio = wear
        rows.append((f"pin wear depth over {worn.cycles:.3g} cycles (simulated sliding "
                     f"{ratio:.3g} × the travel)", worn.depth * 1e6,
                     f"≤ {ms.ALLOWABLE_WEAR_DEPTH * 1e6:.3g} (§3.1.1.2)", "µm",
                     worn.depth <= ms.ALLOWABLE_WEAR_DEPTH, "III"))
    if math.isfinite(r["dba"]):
        target = "—" if spec.dba is None else f"≤ {spec.dba:.3g}"
        unit = "dBA" if spec.calibration else "dBA re arbitrary"
        rows.append((f"sound level at {spec.distance * 100:.3g} cm", r["dba"], target, unit,
                     None if spec.dba is None else r["dba"] <= spec.dba, "III"))
    return rows


def _spec_text(spec) -> str:
    """The spec's targets in one sentence, with those the search does not use said so."""
    c = spec.coordinate(spec.nominal_ratio)
    parts = [f"speed {spec.speed.value * c.display_factor:.4g} {c.speed_unit} ± "
             f"{spec.speed.tolerance:.0%}"]
    if spec.mechanism is not None:
        parts.append(f"a {spec.mechanism.get('kind', 'slider')} mechanism (targets in its "
                     f"{c.name})" + (f", gear ratio searched in {spec.gear_ratio[0]:g}.."
                                     f"{spec.gear_ratio[1]:g}" if spec.gear_ratio else ""))
    if spec.force is not None:
        parts.append(f"{spec.force_mode} force {spec.force.value:.3g} {c.force_unit} ± "
                     f"{spec.force.tolerance:.0%} (milestone μ·F_N, then the simulated blocked "
                     f"force of every candidate that meets the speed)")
    if spec.frequency is not None:
        parts.append(f"frequency {spec.frequency.value:.4g} Hz")
    if spec.normal_force is not None:
        parts.append(f"normal force {spec.normal_force.value:.3g} N")
    if spec.payload_mass:
        parts.append(f"payload {spec.payload_mass * 1e3:.3g} g at "
                     f"{math.degrees(spec.payload_angle):.3g}°")
    parts.append(f"supply {spec.voltage[0]:g}..{spec.voltage[1]:g} V, "
                 f"{spec.current_limit:.3g} A")
    if spec.noise_priority:
        parts.append("noise first")
    if spec.stroke is not None:
        parts.append(f"stroke {spec.stroke * 1e3:.4g} mm (milestone 'stroke')")
    if spec.lifetime is not None:
        parts.append(f"lifetime {spec.lifetime:.3g} cycles (milestone 'lifetime')")
    text = "; ".join(parts) + "."
    if spec.notes:
        text += f" Environment: {spec.notes}"
    return text


def _cell(value) -> str:
    if isinstance(value, str):
        return html.escape(value)
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "—"
    return f"{value:.4g}"


def _verdict(passed) -> str:
    return "—" if passed is None else ("passed" if passed else "violated")


def _driven_text(spec, case) -> str:
    """What the contact drives: the moving mass, or the spec's mechanism (and gear ratio)."""
    if spec.mechanism is None:
        return f"MM {case['moving_mass'] * 1e3:.4g} g"
    ratio = f" of ratio {case['gear_ratio']:.4g}" if "gear_ratio" in case else ""
    return f"driving the specification's {spec.mechanism.get('kind', 'slider')} mechanism{ratio}"


def _html(result: DesignResult, candidate: Candidate, name: str, curves, datasheet,
          hybrid=None, wear=None) -> str:
    spec = result.spec
    actuator = result.settings.actuators[candidate.case["actuator"]]
    at_contact = contact_spec(spec, candidate.case)  # the milestones size the contact
    spec_level = ms.actuator_milestones(at_contact, actuator)
    candidate_level = screen(at_contact, actuator, candidate.case)
    milestone_rows = "\n".join(
        f"<tr><td>I</td><td>{level}</td><td>{html.escape(m.key)}</td><td>{html.escape(m.title)}"
        f"</td><td>{_verdict(m.passed)}</td><td class='num'>{m.margin:+.2f}</td>"
        f"<td>{html.escape(m.detail)}</td><td>{html.escape(m.section)}</td></tr>"
        for level, rows in (("spec", spec_level), ("design", candidate_level)) for m in rows)
    performance = "\n".join(
        f"<tr><td>{step}</td><td>{html.escape(q)}</td><td class='num'>{_cell(v)}</td>"
        f"<td>{_cell(t)}</td><td>{html.escape(u)}</td><td>{_verdict(p)}</td></tr>"
        for q, v, t, u, p, step in performance_rows(result, candidate, curves, hybrid, wear))
    case = candidate.case
    flow = "\n".join(f"<li><b>{step}</b> {html.escape(text)} <i>({html.escape(src)})</i></li>"
                     for step, text, src in FLOW)
    figures = [(f"{name}-displacements.png", "displacements of the OM and MM (step II)")]
    if isinstance(curves, dict):
        figures.append((f"{name}-loadcurve.png", "load and power curves (step III)"))
    sheet = (f"<p>Full datasheet: <a href='{name}-datasheet/index.html'>{name}-datasheet</a>"
             f"</p>" if datasheet else "")
    return pages.page(f"{spec.name} {name}", f"""<h1>{html.escape(spec.name)}: {name}</h1>
<p>{html.escape(actuator.name)} ({html.escape(actuator.ceramic_text)} ceramic), OM
{case['oscillating_mass'] * 1e3:.4g} g, {html.escape(_driven_text(spec, case))}, F_N
{case['normal_force']:.4g} N, {html.escape(case['signal'])} at {case['frequency']:.4g} Hz with
{case['dead_fraction']:.3g} patterns of dead time. Motor file: <code>{name}.toml</code>
(<code>stickslip simulate --config {name}.toml</code>).</p>
<h2>Specification</h2><p>{html.escape(_spec_text(spec))}</p>
<h2>Flow of Fig.7.1</h2><ol>{flow}</ol>
<h2>Milestones</h2>
<table><tr><th>step</th><th>level</th><th>milestone</th><th>rule</th><th>result</th>
<th>margin</th><th>detail</th><th>thesis</th></tr>
{milestone_rows}</table>
<h2>Predicted performance against the specification</h2>
<table><tr><th>step</th><th>quantity</th><th>predicted</th><th>target</th><th>unit</th>
<th>result</th></tr>
{performance}</table>
<h2>Figures</h2>
{pages.figures(figures)}
{sheet}""")
