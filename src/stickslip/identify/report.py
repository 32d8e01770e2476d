"""The output folder of an identification (docs/identify.md).

* ``motor.toml``: the motor file with every fitted value replaced, its ``source`` naming the
  targets file and the fit, e.g. ``identified: targets.toml (least squares, ±0.8 um)``;
* ``residuals.csv``: target / model / error per target; ``parameters.csv``: start, fitted,
  standard error, bounds; ``correlation.csv``; ``sensitivity.csv`` (Morris μ*);
* ``report.md``: the same tables in Markdown, with the identifiability warnings;
* ``targets.png``: the relative error of each scalar target with its uncertainty band;
  ``curve-N.png``: a measured displacement curve with the model's overlaid (Fig.5.6);
  ``speed-map-N.png``: measured and model speeds against voltage per frequency;
* ``summary.json``: everything above as one object.
"""

from __future__ import annotations

import csv
import io
import json
import math
import tomllib
from pathlib import Path

import numpy as np

from ..errors import ConfigError, OutputExistsError
from . import paths

# display unit per SI unit of a target (value multiplied by the factor)
DISPLAY = {"m/s": ("mm/s", 1e3), "m": ("um", 1e6), "N": ("N", 1.0), "Hz": ("Hz", 1.0),
           "V": ("V", 1.0)}
FILES = ("motor.toml", "residuals.csv", "parameters.csv", "correlation.csv", "sensitivity.csv",
         "report.md", "summary.json", "targets.png")


def motor_file_text(motor, motor_file=None) -> str:
    """The motor file a fit starts from: ``motor_file`` (a path or a preset name), else the
    preset the motor is named after."""
    from ..config import preset_names, preset_text

    if motor_file is not None and Path(str(motor_file)).is_file():
        return Path(motor_file).read_text(encoding="utf-8")
    name = motor.name if motor_file is None else str(motor_file)
    if name.lower() in (n.lower() for n in preset_names()):
        return preset_text(name)
    raise ConfigError(f"motor file of {motor.name!r} unknown: give motor_file (a motor TOML "
                      f"file or a preset name) to write the fitted motor")


def _toml_scalar(value) -> str:
    from ..signals import _toml_value

    if isinstance(value, str):  # a JSON string is a TOML basic string; keep µ, §, ± readable
        return json.dumps(value, ensure_ascii=False)
    return _toml_value(value)


def _inline(value) -> str:
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{k} = {_inline(v)}" for k, v in value.items()) + " }"
    return _toml_scalar(value)


def dump_motor_file(data: dict) -> str:
    """TOML text of a parsed motor file (tables of values or ``{value, source}`` tables)."""
    lines: list[str] = []

    def table(content: dict, name: str) -> None:
        plain = {k: v for k, v in content.items() if not _is_section(v)}
        if name:
            lines.append("")
            lines.append(f"[{name}]")
        lines.extend(f"{k} = {_inline(v)}" for k, v in plain.items())
        for key, value in content.items():
            if _is_section(value):
                table(value, f"{name}.{key}" if name else key)

    table(data, "")
    return "\n".join(lines).lstrip("\n") + "\n"


def _is_section(value) -> bool:
    return isinstance(value, dict) and "value" not in value


def fitted_motor_text(fit, motor_text: str) -> str:
    """``motor_text`` with each fitted parameter's value and source replaced."""
    data = tomllib.loads(motor_text)
    name = fit.targets.name
    for f in fit.problem.free:
        section, key = paths.motor_file_key(f.path)
        unit = paths.unit(QUALITY_TARGET.get(f.path, f.path))
        value = paths.get_value(fit.motor, QUALITY_TARGET.get(f.path, f.path))
        sigma = fit.standard_errors[f.path]
        given = f"{_format(fit.values[f.path], paths.unit(f.path))}"
        band = f"±{_format(sigma, paths.unit(f.path))}" if math.isfinite(sigma) else \
            "not identifiable"
        detail = f"Q = {given} {band}" if f.path in paths.QUALITY_FACTORS else band
        node = data
        for part in section.split("."):
            node = node.setdefault(part, {})
        node[key] = {"value": _quantity_text(value, unit) if unit else float(value),
                     "source": f"identified: {name} ({fit.objective.replace('_', ' ')}, "
                               f"{detail})"}
    data["reference"] = (str(data.get("reference", "")) + f"; parameters identified against "
                         f"{name}").lstrip("; ")
    return dump_motor_file(data)


QUALITY_TARGET = paths.QUALITY_FACTORS  # a quality factor is written as its damping


def _quantity_text(value: float, unit: str) -> str:
    return f"{value:.8g} {unit}"


def _format(value: float, unit: str) -> str:
    return f"{value:.3g} {unit}".strip()


def residual_rows(fit) -> list[dict]:
    """Rows of the residual table, one per target."""
    rows, position = [], 0
    models = fit.model_values or [None] * len(fit.problem.targets)
    for target, model, scale in zip(fit.problem.targets, models, fit.problem.scales()):
        size = target.measured.size
        residual = fit.residual[position:position + size]
        position += size
        unit, factor = DISPLAY[target.unit]
        measured = target.measured
        model = np.full(size, np.nan) if model is None else np.asarray(model, dtype=float)
        if size == 1:
            target_value, model_value = float(measured[0]), float(model[0])
            error = model_value - target_value
            relative = error / abs(target_value) if target_value else math.nan
            norm = float(residual[0])
        else:  # a curve or a map: peaks, and the RMS of the differences
            target_value = float(np.max(np.abs(measured)))
            model_value = float(np.max(np.abs(model)))
            error = float(np.sqrt(np.mean((model - measured) ** 2)))
            relative = error / target_value if target_value else math.nan
            norm = float(np.sqrt(np.mean(residual**2)))
        rows.append({
            "target": target.label, "kind": target.kind, "source": target.source,
            "points": size, "unit": unit, "target_value": target_value * factor,
            "model_value": model_value * factor, "error": error * factor,
            "relative_error": relative,
            "uncertainty": None if target.uncertainty is None else target.uncertainty * factor,
            "weight": None if target.uncertainty is not None else target.weight,
            "residual": norm,
        })
    return rows


def parameter_rows(fit) -> list[dict]:
    """Rows of the parameter table: start, fitted, standard error, bounds."""
    rows = []
    for f, u in zip(fit.problem.free, fit.u):
        fitted, sigma = fit.values[f.path], fit.standard_errors[f.path]
        rows.append({"path": f.path, "unit": paths.unit(f.path) or "-",
                     "start": fit.start_values[f.path], "fitted": fitted,
                     "standard_error": sigma, "relative_standard_error": sigma / abs(fitted),
                     "lower": f.lower, "upper": f.upper, "log": bool(f.log),
                     "at_bound": bool(min(u, 1.0 - u) < 1e-6)})
    return rows


def _csv(rows: list[dict]) -> str:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(rows[0]), lineterminator="\n")
    writer.writeheader()
    writer.writerows({k: ("" if v is None else v) for k, v in row.items()} for row in rows)
    return buffer.getvalue()


def _cell(value) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return "-" if math.isnan(value) else f"{value:.4g}"
    return str(value).replace("|", "\\|")


def _markdown(rows: list[dict], columns: list[str] | None = None) -> str:
    columns = columns or list(rows[0])
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    lines += ["| " + " | ".join(_cell(row[c]) for c in columns) + " |" for row in rows]
    return "\n".join(lines)


def correlation_rows(fit) -> list[dict]:
    """Rows of the parameter correlation table."""
    names = [f.path for f in fit.problem.free]
    return [{"parameter": a, **{b: float(fit.correlation[i, j]) for j, b in enumerate(names)}}
            for i, a in enumerate(names)]


def sensitivity_rows(fit) -> list[dict]:
    """Rows of the Morris sensitivity table, most influential first."""
    s = fit.sensitivity
    rows = []
    for name in s["ranking"]:
        j = s["parameters"].index(name)
        rows.append({"parameter": name, "mean_mu_star": float(s["score"][j]),
                     **{f"mu_star[{t}]": float(s["mu_star"][k, j])
                        for k, t in enumerate(s["targets"])}})
    return rows


def output_names(targets) -> list[str]:
    """Every file an identification with ``targets`` writes into its folder."""
    return list(FILES) + [f"curve-{i + 1}.png" for i, t in enumerate(targets)
                          if t.kind == "curve"] + [
        f"speed-map-{i + 1}.png" for i, t in enumerate(targets) if t.kind == "speed_map"]


def check_folder(folder, targets, overwrite: bool) -> Path:
    """``folder`` as a Path if the outputs may be written there: its parent exists, and no
    output file exists unless ``overwrite`` (nothing a user wrote is replaced unasked)."""
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise OutputExistsError(f"{folder} exists and is not a folder")
    if not folder.parent.exists():
        raise OutputExistsError(f"folder {folder.parent} does not exist")
    existing = [n for n in output_names(targets) if (folder / n).exists()]
    if existing and not overwrite:
        raise OutputExistsError(f"{folder / existing[0]} exists; pass --overwrite to replace it")
    return folder


def write_report(fit, folder, overwrite: bool = False, motor_text: str | None = None,
                 motor_file=None) -> dict:
    """Write every output of ``fit`` into ``folder`` (created if missing); an existing output
    file is refused unless ``overwrite``."""
    from ..outputs import to_jsonable

    folder = check_folder(folder, fit.problem.targets, overwrite)
    curves = [i for i, t in enumerate(fit.problem.targets) if t.kind == "curve"]
    maps = [i for i, t in enumerate(fit.problem.targets) if t.kind == "speed_map"]
    text = motor_text if motor_text is not None else motor_file_text(fit.problem.motor,
                                                                       motor_file)
    folder.mkdir(exist_ok=True)
    written = {}

    def put(name: str, content: str) -> None:
        (folder / name).write_text(content, encoding="utf-8")
        written[name] = str(folder / name)

    residuals, parameters = residual_rows(fit), parameter_rows(fit)
    put("motor.toml", fitted_motor_text(fit, text))
    put("residuals.csv", _csv(residuals))
    put("parameters.csv", _csv(parameters))
    put("correlation.csv", _csv(correlation_rows(fit)))
    if fit.sensitivity:
        put("sensitivity.csv", _csv(sensitivity_rows(fit)))
    put("report.md", markdown_report(fit, residuals, parameters))
    plot_targets(fit, residuals, folder / "targets.png")
    written["targets.png"] = str(folder / "targets.png")
    for i in curves:
        plot_curve(fit, i, folder / f"curve-{i + 1}.png")
        written[f"curve-{i + 1}.png"] = str(folder / f"curve-{i + 1}.png")
    for i in maps:
        plot_speed_map(fit, i, folder / f"speed-map-{i + 1}.png")
        written[f"speed-map-{i + 1}.png"] = str(folder / f"speed-map-{i + 1}.png")
    written["summary.json"] = str(folder / "summary.json")
    put("summary.json", json.dumps(to_jsonable(summary(fit, residuals, parameters, written)),
                                   indent=2) + "\n")
    return written


def summary(fit, residuals, parameters, files) -> dict:
    """The JSON summary of an identification."""
    s = fit.sensitivity
    return {
        "motor": fit.problem.motor.name, "targets": fit.targets.name,
        "parameters": parameters, "residuals": residuals,
        "objective": fit.objective, "cost": fit.cost, "worst_residual": fit.worst,
        "residual_variance": fit.stats.residual_variance,
        "correlation": {"parameters": [f.path for f in fit.problem.free],
                        "matrix": fit.correlation},
        "singular_values": fit.stats.singular_values,
        "rank_deficient": fit.stats.rank_deficient, "warnings": fit.warnings,
        "stages": [{"stage": st.name, "cost": st.cost, "worst_residual": st.worst,
                    "evaluations": st.evaluations}
                   for st in fit.stages],
        "evaluations": fit.evaluations, "seconds": fit.seconds,
        "evaluations_per_second": fit.evaluations / fit.evaluation_seconds
        if fit.evaluation_seconds > 0 else None,
        "sensitivity": None if not s else {"method": s["method"], "ranking": s["ranking"],
                                           "score": dict(zip(s["parameters"], s["score"])),
                                           "mu_star": s["mu_star"], "targets": s["targets"]},
        "files": sorted(files),
    }


def markdown_report(fit, residuals, parameters) -> str:
    """The identification report in Markdown."""
    parts = [f"# Identification of {fit.problem.motor.name} against {fit.targets.name}", "",
             f"Objective {fit.objective.replace('_', ' ')}: cost ½Σr² = {fit.cost:.4g}, worst "
             f"residual max |r| = {fit.worst:.4g}, residual variance s² = "
             f"{fit.stats.residual_variance:.4g}, {fit.evaluations} model evaluations in "
             f"{fit.seconds:.1f} s.", "", "## Parameters", "",
             _markdown(parameters, ["path", "unit", "start", "fitted", "standard_error",
                                    "relative_standard_error", "lower", "upper", "log",
                                    "at_bound"]),
             "", "## Residuals", "",
             _markdown(residuals, ["target", "source", "unit", "target_value", "model_value",
                                   "error", "relative_error", "uncertainty", "weight",
                                   "residual"]),
             "", "## Correlation", "", _markdown(correlation_rows(fit)), "", "## Warnings", ""]
    parts += [f"- {w}" for w in fit.warnings] or ["none: every parameter is separated by the "
                                                  "targets"]
    if fit.sensitivity:
        parts += ["", f"## Global sensitivity ({fit.sensitivity['method']})", "",
                  _markdown(sensitivity_rows(fit))]
    return "\n".join(parts) + "\n"


def plot_targets(fit, residuals, path) -> None:
    """Relative error of each scalar target (and RMS error of each curve/map), ±1σ bands."""
    from ..plotting import _pyplot, finish

    plt = _pyplot()
    figure, axis = plt.subplots(figsize=(8, 0.5 * len(residuals) + 1.8))
    labels = [r["target"] for r in residuals]
    relative = [100 * r["relative_error"] for r in residuals]
    band = [100 * r["uncertainty"] / abs(r["target_value"]) if r["uncertainty"] is not None
            and r["target_value"] else 0.0 for r in residuals]
    position = np.arange(len(residuals))
    axis.barh(position, relative, color="tab:blue", alpha=0.7, label="model − target")
    axis.errorbar(np.zeros(len(band)), position, xerr=band, fmt="none", ecolor="black",
                  capsize=4, label="±1σ of the target")
    axis.axvline(0.0, color="0.4", linewidth=0.8)
    axis.set_yticks(position, labels, fontsize=8)
    axis.invert_yaxis()
    axis.set_xlabel("relative error [%] (curves, maps: RMS error / peak)")
    axis.set_title(f"{fit.problem.motor.name}: model against {fit.targets.name}")
    axis.legend(fontsize=8)
    axis.grid(alpha=0.3, axis="x")
    finish(figure, path)


def plot_curve(fit, index: int, path) -> None:
    """A measured displacement record with the model overlaid (Fig.5.6 look)."""
    from ..plotting import _pyplot
    from .model import curve_simulation

    plt = _pyplot()
    target = fit.problem.targets[index]
    dataset = curve_simulation(fit.motor, target)
    figure, axis = plt.subplots(figsize=(8, 4.5))
    colours = {"oscillating_displacement": "tab:blue", "moving_displacement": "tab:red"}
    for column in target.curve_columns:
        name = column.replace("_displacement", " mass")
        axis.plot(dataset["time"].values * 1e3, dataset[column].values * 1e6,
                  color=colours[column], label=f"{name}, model")
        axis.plot(target.table["time"] * 1e3, target.table[column] * 1e6, "o",
                  color=colours[column], markersize=3, alpha=0.6,
                  label=f"{name}, measured ({target.source or 'target'})")
    _close(figure, axis, path, "time [ms]", "displacement [µm]",
           f"{fit.problem.motor.name}: {target.label}")


def plot_speed_map(fit, index: int, path) -> None:
    """Measured (markers) and model (lines) speed against voltage, one colour per frequency."""
    from ..plotting import _pyplot

    plt = _pyplot()
    target = fit.problem.targets[index]
    model = np.asarray(fit.model_values[index]) if fit.model_values else None
    table = target.table
    figure, axis = plt.subplots(figsize=(7, 4.5))
    directions = table.get("direction", np.ones(table["speed"].size))
    for k, (f, d) in enumerate(sorted(set(zip(table["frequency"], directions)))):
        rows = np.nonzero((table["frequency"] == f) & (directions == d))[0]
        rows = rows[np.argsort(table["voltage"][rows])]
        colour = f"C{k % 10}"
        axis.plot(table["voltage"][rows], table["speed"][rows] * 1e3, "o", color=colour,
                  label=f"{f:.4g} Hz{'' if d > 0 else ', backward'}")
        if model is not None:
            axis.plot(table["voltage"][rows], model[rows] * 1e3, "-", color=colour)
    _close(figure, axis, path, "voltage [V]", "speed [mm/s]",
           f"{target.label}: measured (markers), model (lines)")


def _close(figure, axis, path, xlabel: str, ylabel: str, title: str) -> None:
    """Labels, legend and grid of a target-against-model plot, then write it."""
    from ..plotting import finish

    axis.set_xlabel(xlabel)
    axis.set_ylabel(ylabel)
    axis.set_title(title)
    axis.legend(fontsize=8)
    axis.grid(alpha=0.3)
    finish(figure, path)

