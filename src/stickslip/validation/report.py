"""The validation report: Markdown and a self-contained HTML page of evaluated checks.

``write_report(outcomes, folder)`` writes ``validation.md``, ``validation.html`` and, for each
check that returned ``Measured(plot=...)``, ``validation-plots/<id>.png`` (linked from the
Markdown, embedded in the HTML). Nothing that exists is replaced unless ``overwrite``.
"""

from __future__ import annotations

import base64
import functools
import html
import re
from dataclasses import dataclass
from pathlib import Path

from .. import __version__
from ..errors import OutputExistsError
from . import Outcome, one_line, summary_line

PLOT_FOLDER = "validation-plots"
STATUS_MARK = {"pass": "pass", "departure": "departure", "fail": "FAIL", "error": "ERROR"}


@functools.lru_cache(maxsize=None)
def display_scale(unit: str) -> float:
    """SI value of one ``unit`` (1 for levels in dB and for unknown or dimensionless labels)."""
    from ..units import _registry

    if not unit.strip() or unit.strip().lower().startswith("db"):
        return 1.0
    try:
        return float(_registry().Quantity(1.0, unit.replace("µ", "u")).to_base_units().magnitude)
    except Exception:  # noqa: BLE001 - a label pint does not know is printed as is
        return 1.0


def number(value: float | None, unit: str) -> str:
    return "—" if value is None else f"{value / display_scale(unit):.4g}"


def tolerance_text(outcome: Outcome) -> str:
    check = outcome.check
    parts = []
    if check.rel_tol is not None:
        parts.append(f"±{check.rel_tol * 100:.3g} %")
    if check.abs_tol is not None:
        parts.append(f"±{number(check.abs_tol, check.unit)} {check.unit}".rstrip())
    return " or ".join(parts)


def error_text(outcome: Outcome) -> str:
    if outcome.error is None:
        return "—"
    if outcome.relative_error is not None and outcome.check.rel_tol is not None:
        return f"{outcome.relative_error * 100:+.3g} %"
    return f"{outcome.error / display_scale(outcome.check.unit):+.3g} {outcome.check.unit}".rstrip()


def plot_name(check_id: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]", "_", check_id) + ".png"


@dataclass(frozen=True)
class Row:
    """One report line as text (shared by the Markdown and HTML writers)."""

    outcome: Outcome
    reference: str
    model: str
    error: str
    tolerance: str
    plot: str | None  # relative path of the PNG, when one was drawn

    @property
    def cells(self) -> list[str]:
        check = self.outcome.check
        return [check.id, check.quantity, check.source, self.reference, self.model, self.error,
                self.tolerance, STATUS_MARK[self.outcome.status], f"{self.outcome.seconds:.2f}"]


HEADER = ["check", "quantity", "source", "reference", "model", "error", "tolerance", "status",
          "time [s]"]


def rows(outcomes: list[Outcome], plots: dict[str, str]) -> list[Row]:
    result = []
    for outcome in outcomes:
        unit = outcome.check.unit
        suffix = f" {unit}" if unit else ""
        result.append(Row(outcome, number(outcome.check.reference, unit) + suffix,
                          number(outcome.value, unit) + (suffix if outcome.value is not None
                                                         else ""),
                          error_text(outcome), tolerance_text(outcome),
                          plots.get(outcome.check.id)))
    return result


def draw_plots(outcomes: list[Outcome], folder: Path) -> tuple[dict[str, str], dict[str, str]]:
    """PNG per outcome with a plot: ({id: relative path}, {id: why its plot failed})."""
    from ..plotting import _pyplot, finish

    drawn, failed = {}, {}
    for outcome in outcomes:
        if outcome.plot is None:
            continue
        relative = f"{PLOT_FOLDER}/{plot_name(outcome.check.id)}"
        plt = _pyplot()
        figure, ax = plt.subplots(figsize=(6.4, 4.0))
        try:
            outcome.plot(ax)
            ax.set_title(f"{outcome.check.id}: {outcome.check.source}", fontsize=9)
            finish(figure, folder / relative, dpi=90)
            drawn[outcome.check.id] = relative
        except Exception as error:  # noqa: BLE001 - a failed plot leaves the number standing
            plt.close(figure)
            failed[outcome.check.id] = one_line(error)
    return drawn, failed


def _intro(outcomes: list[Outcome], quick: bool, command: str) -> list[str]:
    total = sum(o.seconds for o in outcomes)
    subset = "the quick subset of the checks" if quick else "every registered check"
    return [
        f"stickslip {__version__}: {subset}, regenerated with `{command}` "
        f"({total:.0f} s of checks).",
        "",
        "Each check compares a model value with a reference that is a number printed in the "
        "thesis or a closed form / published benchmark, never the model's own earlier output. "
        "*departure*: the model misses the reference by more than the tolerance and the reason is "
        "stated below; *FAIL*: it misses with no stated reason; *ERROR*: the check could not run.",
    ]


def _notes(outcomes: list[Outcome], plot_failures: dict[str, str]):
    """(heading, [(id, text)]) sections: departures, failures, details."""
    departures = [(o.check.id, o.check.departure) for o in outcomes if o.status == "departure"]
    stale = [(o.check.id, "passes now; its declared departure can go: " + o.check.departure)
             for o in outcomes if o.status == "pass" and o.check.departure]
    failures = [(o.check.id, o.reason or "outside its tolerance, no departure declared")
                for o in outcomes if o.failed]
    details = [(o.check.id, o.reason) for o in outcomes if o.reason and not o.failed]
    details += [(key, f"plot failed: {why}") for key, why in plot_failures.items()]
    return [("Departures", departures + stale), ("Failures", failures), ("Details", details)]


def _markdown_cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def markdown(outcomes: list[Outcome], plots: dict[str, str], plot_failures: dict[str, str],
             quick: bool, command: str) -> str:
    lines = ["# Validation report", "", f"**{summary_line(outcomes)}**", ""]
    lines += _intro(outcomes, quick, command) + [""]
    for topic in dict.fromkeys(o.check.topic for o in outcomes):
        lines += [f"## {topic}", "", "| " + " | ".join(HEADER) + " |",
                  "|" + "---|" * len(HEADER)]
        for row in rows([o for o in outcomes if o.check.topic == topic], plots):
            cells = [_markdown_cell(c) for c in row.cells]
            if row.plot:
                cells[0] = f"[{cells[0]}]({row.plot})"
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
    for heading, notes in _notes(outcomes, plot_failures):
        if notes:
            lines += [f"## {heading}", ""] + [f"- **{key}**: {text}" for key, text in notes] + [""]
    if plots:
        lines += ["## Plots", ""]
        lines += [f"### {key}\n\n![{key}]({path})\n" for key, path in plots.items()]
    return "\n".join(lines).rstrip() + "\n"


STYLE = """body{font-family:sans-serif;margin:2em;max-width:90em}
table{border-collapse:collapse;margin-bottom:1.5em}td,th{border:1px solid #bbb;padding:.25em .5em}
th{background:#eee}tr.pass td:nth-child(8){color:#171}tr.departure td:nth-child(8){color:#a60}
tr.fail td:nth-child(8),tr.error td:nth-child(8){color:#c00;font-weight:bold}
img{max-width:40em;display:block;margin-bottom:1em}"""


def html_page(outcomes: list[Outcome], plots: dict[str, str], plot_failures: dict[str, str],
              folder: Path, quick: bool, command: str) -> str:
    escape = html.escape
    parts = ["<!DOCTYPE html>", "<html><head><meta charset='utf-8'><title>stickslip validation"
             "</title>", f"<style>{STYLE}</style></head><body>", "<h1>Validation report</h1>",
             f"<p><b>{escape(summary_line(outcomes))}</b></p>"]
    parts += [f"<p>{escape(line)}</p>" for line in _intro(outcomes, quick, command) if line]
    for topic in dict.fromkeys(o.check.topic for o in outcomes):
        parts.append(f"<h2>{escape(topic)}</h2><table><tr>"
                     + "".join(f"<th>{escape(h)}</th>" for h in HEADER) + "</tr>")
        for row in rows([o for o in outcomes if o.check.topic == topic], plots):
            cells = [escape(c) for c in row.cells]
            if row.plot:
                cells[0] = f"<a href='#plot-{escape(row.outcome.check.id)}'>{cells[0]}</a>"
            parts.append(f"<tr class='{row.outcome.status}'>"
                         + "".join(f"<td>{c}</td>" for c in cells) + "</tr>")
        parts.append("</table>")
    for heading, notes in _notes(outcomes, plot_failures):
        if notes:
            parts.append(f"<h2>{heading}</h2><ul>" + "".join(
                f"<li><b>{escape(key)}</b>: {escape(text)}</li>" for key, text in notes) + "</ul>")
    if plots:
        parts.append("<h2>Plots</h2>")
        for key, path in plots.items():
            data = base64.b64encode((folder / path).read_bytes()).decode("ascii")
            parts.append(f"<h3 id='plot-{escape(key)}'>{escape(key)}</h3>"
                         f"<img alt='{escape(key)}' src='data:image/png;base64,{data}'>")
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"


def refuse_existing(folder, overwrite: bool, check_ids=()) -> list[Path]:
    """The report's paths in ``folder``; raise if one exists (unless ``overwrite``) or if
    ``folder`` is not a folder. Called before the checks run, so no minutes are lost."""
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise OutputExistsError(f"--out {folder} is a file, expected a folder")
    targets = [folder / "validation.md", folder / "validation.html"]
    targets += [folder / PLOT_FOLDER / plot_name(check_id) for check_id in check_ids]
    if not overwrite:
        for target in targets:
            if target.exists():
                raise OutputExistsError(f"{target} exists; pass --overwrite to replace it")
    return targets


def write_report(outcomes: list[Outcome], folder, *, overwrite: bool = False, quick: bool = False,
                 command: str = "stickslip validate") -> list[Path]:
    """Write the report into ``folder`` (created if missing); returns the written paths."""
    folder = Path(folder)
    targets = refuse_existing(folder, overwrite, [o.check.id for o in outcomes if o.plot])
    folder.mkdir(parents=True, exist_ok=True)
    if any(o.plot for o in outcomes):
        (folder / PLOT_FOLDER).mkdir(exist_ok=True)
    plots, plot_failures = draw_plots(outcomes, folder)
    targets[0].write_text(markdown(outcomes, plots, plot_failures, quick, command),
                          encoding="utf-8")
    targets[1].write_text(html_page(outcomes, plots, plot_failures, folder, quick, command),
                          encoding="utf-8")
    return targets[:2] + [folder / path for path in plots.values()]
