"""Tribological circuits: 3rd body flows and velocity accommodation over a test's life (§3.2).

Godet's 3rd body formalism as used in the thesis (Fig.3.15, §3.2.1.3, §3.2.2):

- flows of solid particles: Q_s^i internal source (detached from the 1st bodies), Q_s^e external
  source, Q_i internal (moving in the contact), Q_r recirculation (ejected then re-introduced),
  Q_w wear (ejected for good); the external flow Q_e is Q_r + Q_w. Intensities are "0"
  (inactive), "+", "++", "+++";
- accommodation sites S0 mechanism, S1 pin bulk, S2 pin screen, S3 3rd body, S4 pad screen,
  S5 pad bulk (S1/S5 the 1st bodies, S2/S4 screens), and modes M1 elastic deformation, M2 normal
  rupture, M3 shearing, M4 rolling; a mechanism is a pair SiMj. Impact (normal separation then
  re-contact, Fig.4.5) accommodates at some sites too.

A circuit file (TOML) holds one test and its stages::

    id = "ST1"
    pin = "b270"                       # material ids or aliases (stickslip.contact.materials)
    pad = "ti6al4v"
    title = "..."                      # optional: title, description, source, inferred
    [[stages]]
    label = "T0→T1"
    cycles = [0, 500]                  # start, end (operating cycles)
    friction_coefficient = [0.2, 0.3]  # optional: a value or [low, high]
    flows = { Qs_i = "++", Qi = "+" }  # missing flows are "0"
    accommodation = ["S1M3", "S4M3"]
    impact = ["S1", "S4"]              # sites accommodating by impact
    morphology = "..."                 # optional free text
    inferred = "..."                   # optional: what the thesis does not say outright

Errors name the file and line: ``circuits/bad.toml:14: unknown accommodation site 'S7' (known:
S0–S5)``; tomllib gives no line numbers for values, so the offending text is found in the raw
file.
"""

from __future__ import annotations

import html
import math
import re
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from ..contact.materials import material
from ..inputs import read_text
from ..outputs import save_figure
from ..errors import ConfigError, FileFormatError, unknown_name

FLOWS = {
    "Qs_i": "internal source",
    "Qs_e": "external source",
    "Qi": "internal",
    "Qr": "recirculation",
    "Qw": "wear",
}
INTENSITIES = ("0", "+", "++", "+++")
SITES = {
    0: "mechanism",
    1: "pin (1st body)",
    2: "pin screen",
    3: "3rd body",
    4: "pad screen",
    5: "pad (1st body)",
}
MODES = {1: "elastic deformation", 2: "normal rupture", 3: "shearing", 4: "rolling"}

_TEST_KEYS = {"id", "title", "pin", "pad", "description", "source", "inferred", "stages"}
_STAGE_KEYS = {
    "label",
    "cycles",
    "friction_coefficient",
    "flows",
    "accommodation",
    "impact",
    "morphology",
    "inferred",
}
_MECHANISM = re.compile(r"^S(\d+)M(\d+)$")
_SITE = re.compile(r"^S(\d+)$")
_STAGES_HEADER = re.compile(r"^\s*\[\[\s*stages\s*\]\]")
_ANY_HEADER = re.compile(r"^\s*\[")


@dataclass(frozen=True)
class Stage:
    """One stage of a test's life, between two numbers of operating cycles."""

    label: str
    start: float
    end: float
    friction_coefficient: tuple[float, float] | None  # (low, high); None where not measured
    flows: dict[str, int]  # flow -> intensity level 0..3
    accommodation: tuple[tuple[int, int], ...]  # (site, mode)
    impact: tuple[int, ...]  # sites
    morphology: str = ""
    inferred: str = ""


@dataclass(frozen=True)
class Circuit:
    """A test's tribological circuit."""

    id: str
    pin: str  # material id
    pad: str
    stages: tuple[Stage, ...]
    title: str = ""
    description: str = ""
    source: str = ""
    inferred: str = ""


class _Lines:
    """Finds the line of a key or value in the raw TOML text, for error messages."""

    def __init__(self, text: str, where: str):
        self.lines = text.splitlines()
        self.where = where
        headers = [i for i, line in enumerate(self.lines) if _STAGES_HEADER.match(line)]
        first_header = next(
            (i for i, line in enumerate(self.lines) if _ANY_HEADER.match(line)), len(self.lines)
        )
        self.blocks = [(0, first_header)] + [
            (start, stop) for start, stop in zip(headers, headers[1:] + [len(self.lines)])
        ]

    def line(self, stage: int | None, key: str | None = None, value: str | None = None) -> int:
        """1-based line of ``key`` (and of ``value`` after it) in the test block or a stage."""
        start, stop = self.blocks[0 if stage is None else stage + 1]
        found = start
        if key is not None:
            pattern = re.compile(rf"(^|[{{,\s]){re.escape(key)}\s*=")
            found = next((i for i in range(start, stop) if pattern.search(self.lines[i])), start)
        if value is not None:
            quoted = (f'"{value}"', f"'{value}'")
            found = next(
                (i for i in range(found, stop) if any(q in self.lines[i] for q in quoted)), found
            )
        return found + 1

    def error(self, message: str, stage: int | None, key=None, value=None) -> FileFormatError:
        return FileFormatError(f"{self.where}:{self.line(stage, key, value)}: {message}")


def _number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _text(entry: dict, key: str, lines: _Lines, stage: int | None, required: bool = False) -> str:
    if key not in entry:
        if required:
            raise lines.error(f"{_stage_name(entry, stage)}missing '{key}'", stage)
        return ""
    if not isinstance(entry[key], str):
        raise lines.error(f"{_stage_name(entry, stage)}'{key}' must be a string", stage, key)
    return entry[key]


def _stage_name(entry: dict, stage: int | None) -> str:
    if stage is None:
        return ""
    label = entry.get("label")
    return f"stage {stage + 1}" + (f" ({label})" if isinstance(label, str) else "") + ": "


def _parse_stage(entry, index: int, lines: _Lines) -> Stage:
    if not isinstance(entry, dict):
        raise lines.error(f"stage {index + 1}: expected a [[stages]] table", index)
    name = _stage_name(entry, index)
    for key in entry:
        if key not in _STAGE_KEYS:
            raise lines.error(
                f"{name}unknown key '{key}' (known: {', '.join(sorted(_STAGE_KEYS))})", index, key
            )
    label = _text(entry, "label", lines, index, required=True)
    if "cycles" not in entry:
        raise lines.error(f"{name}missing 'cycles' (expected [start, end])", index)
    cycles = entry["cycles"]
    if not (isinstance(cycles, list) and len(cycles) == 2 and all(_number(c) for c in cycles)):
        raise lines.error(
            f"{name}'cycles' must be [start, end] numbers, got {cycles!r}", index, "cycles"
        )
    start, end = float(cycles[0]), float(cycles[1])
    if not 0 <= start <= end:
        raise lines.error(
            f"{name}'cycles' must satisfy 0 <= start <= end, got {cycles!r}", index, "cycles"
        )
    friction = None
    if "friction_coefficient" in entry:
        value = entry["friction_coefficient"]
        pair = value if isinstance(value, list) else [value]
        if not (len(pair) in (1, 2) and all(_number(v) for v in pair)):
            raise lines.error(
                f"{name}'friction_coefficient' must be a number or [low, high], got {value!r}",
                index,
                "friction_coefficient",
            )
        low, high = float(pair[0]), float(pair[-1])
        if not 0 <= low <= high:
            raise lines.error(
                f"{name}'friction_coefficient' must satisfy 0 <= low <= high, got {value!r}",
                index,
                "friction_coefficient",
            )
        friction = (low, high)
    raw_flows = entry.get("flows", {})
    if not isinstance(raw_flows, dict):
        raise lines.error(f"{name}'flows' must be a table of intensities", index, "flows")
    flows = dict.fromkeys(FLOWS, 0)
    for flow, intensity in raw_flows.items():
        if flow not in FLOWS:
            raise lines.error(
                f"{name}unknown flow '{flow}' (known: {', '.join(FLOWS)})", index, flow
            )
        if intensity not in INTENSITIES:
            raise lines.error(
                f"{name}invalid intensity {intensity!r} for {flow} "
                f"(known: {', '.join(INTENSITIES)})",
                index,
                flow,
                str(intensity),
            )
        flows[flow] = INTENSITIES.index(intensity)
    accommodation = tuple(
        _mechanism(text, name, index, lines)
        for text in _strings(entry, "accommodation", name, index, lines)
    )
    impact = tuple(
        _site(text, name, index, lines) for text in _strings(entry, "impact", name, index, lines)
    )
    return Stage(
        label=label,
        start=start,
        end=end,
        friction_coefficient=friction,
        flows=flows,
        accommodation=accommodation,
        impact=impact,
        morphology=_text(entry, "morphology", lines, index),
        inferred=_text(entry, "inferred", lines, index),
    )


def _strings(entry, key, name, index, lines) -> list[str]:
    values = entry.get(key, [])
    if not (isinstance(values, list) and all(isinstance(v, str) for v in values)):
        raise lines.error(f"{name}'{key}' must be a list of strings", index, key)
    return values


def _known_sites() -> str:
    return f"S{min(SITES)}–S{max(SITES)}"


def _site_number(text: str, site: str, name, index, lines) -> int:
    number = int(site)
    if number not in SITES:
        raise lines.error(
            f"{name}unknown accommodation site 'S{site}' (known: {_known_sites()})",
            index,
            None,
            text,
        )
    return number


def _mechanism(text: str, name, index, lines) -> tuple[int, int]:
    match = _MECHANISM.match(text)
    if not match:
        raise lines.error(
            f"{name}invalid accommodation {text!r}: expected S<site>M<mode>, e.g. S3M3",
            index,
            "accommodation",
            text,
        )
    site = _site_number(text, match.group(1), name, index, lines)
    mode = int(match.group(2))
    if mode not in MODES:
        raise lines.error(
            f"{name}unknown accommodation mode 'M{match.group(2)}' in {text!r} "
            f"(known: M{min(MODES)}–M{max(MODES)})",
            index,
            None,
            text,
        )
    return site, mode


def _site(text: str, name, index, lines) -> int:
    match = _SITE.match(text)
    if not match:
        raise lines.error(
            f"{name}invalid impact site {text!r}: expected S<site>, e.g. S1", index, "impact", text
        )
    return _site_number(text, match.group(1), name, index, lines)


def parse_circuit(text: str, where: str = "<circuit>") -> Circuit:
    """Parse and validate a circuit from TOML text; ``where`` names it in error messages."""
    try:
        table = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        found = re.search(r"\(at line (\d+), column \d+\)", str(error))
        message = re.sub(r"\s*\(at line \d+, column \d+\)", "", str(error))
        raise FileFormatError(
            f"{where}:{found.group(1) if found else 1}: invalid TOML: {message}"
        ) from None
    lines = _Lines(text, where)
    for key in table:
        if key not in _TEST_KEYS:
            raise lines.error(
                f"unknown key '{key}' (known: {', '.join(sorted(_TEST_KEYS))})", None, key
            )
    identifier = _text(table, "id", lines, None, required=True)
    bodies = {}
    for body in ("pin", "pad"):
        name = _text(table, body, lines, None, required=True)
        try:
            bodies[body] = material(name).id
        except ConfigError as error:
            raise lines.error(f"{body}: {error}", None, body) from None
    stages = table.get("stages")
    if not isinstance(stages, list) or not stages:
        raise lines.error("missing [[stages]]: a circuit needs at least one stage", None)
    parsed = [_parse_stage(entry, index, lines) for index, entry in enumerate(stages)]
    for index in range(1, len(parsed)):
        if parsed[index].start < parsed[index - 1].end:
            raise lines.error(
                f"stage {index + 1} ({parsed[index].label}): starts at "
                f"{parsed[index].start:g} cycles, before the previous stage ends "
                f"({parsed[index - 1].end:g})",
                index,
                "cycles",
            )
    return Circuit(
        id=identifier,
        pin=bodies["pin"],
        pad=bodies["pad"],
        stages=tuple(parsed),
        title=_text(table, "title", lines, None),
        description=_text(table, "description", lines, None),
        source=_text(table, "source", lines, None),
        inferred=_text(table, "inferred", lines, None),
    )


def _shipped():
    return resources.files("stickslip").joinpath("data", "circuits")


def shipped_circuits() -> list[str]:
    """Names of the circuits shipped with stickslip (the thesis' ST1-ST4, LT1, LT2)."""
    return sorted(
        entry.name[: -len(".toml")]
        for entry in _shipped().iterdir()
        if entry.name.endswith(".toml")
    )


def load_circuit(name_or_path) -> Circuit:
    """A shipped circuit by name (``"ST1"``, case-insensitive) or a circuit file by path."""
    text_name = str(name_or_path)
    shipped = {name.lower(): name for name in shipped_circuits()}
    if text_name.lower() in shipped:
        name = shipped[text_name.lower()]
        text = _shipped().joinpath(f"{name}.toml").read_text("utf-8")
        return parse_circuit(text, f"circuits/{name}.toml")
    path = Path(text_name)
    if path.suffix.lower() != ".toml" and not path.exists():
        raise unknown_name("circuit", text_name, shipped_circuits())
    text = read_text(path, "a tribological circuit TOML file")
    return parse_circuit(text, str(path))


def _cycles(value: float) -> str:
    if value < 1e4:
        return f"{value:g}"
    exponent = math.floor(math.log10(value))
    return f"{value / 10**exponent:g}e{exponent}"


def _friction(stage: Stage) -> str:
    if stage.friction_coefficient is None:
        return ""
    low, high = stage.friction_coefficient
    return f"{low:g}" if low == high else f"{low:g}–{high:g}"


def _accommodation(stage: Stage) -> str:
    """Per site as in the thesis' tables: ``S1: impact, M3; S4: impact, M3``."""
    sites = sorted({site for site, _ in stage.accommodation} | set(stage.impact))
    parts = []
    for site in sites:
        modes = ["impact"] if site in stage.impact else []
        modes += [f"M{mode}" for s, mode in stage.accommodation if s == site]
        parts.append(f"S{site}: {', '.join(modes)}")
    return "; ".join(parts)


def _rows(circuit: Circuit):
    for stage in circuit.stages:
        flows = [INTENSITIES[stage.flows[flow]] if stage.flows[flow] else "" for flow in FLOWS]
        yield [
            stage.label,
            f"{_cycles(stage.start)}–{_cycles(stage.end)}",
            _friction(stage),
            *flows,
            _accommodation(stage),
            stage.morphology,
        ]


_HEADINGS = ["stage", "cycles", "μ", *FLOWS, "accommodation (site: modes)", "morphology"]


def _notes(circuit: Circuit) -> list[str]:
    notes = [f"{circuit.id}: {circuit.inferred}"] if circuit.inferred else []
    return notes + [
        f"{stage.label}: {stage.inferred}" for stage in circuit.stages if stage.inferred
    ]


def _heading(circuit: Circuit) -> str:
    pin, pad = material(circuit.pin).name, material(circuit.pad).name
    return f"{circuit.id}: {pin} pin on {pad} pad"


def to_markdown(circuit: Circuit) -> str:
    """The circuit as the thesis' table, in Markdown (empty flow cells: inactive)."""

    def row(cells):
        return "| " + " | ".join(str(cell).replace("|", "\\|") for cell in cells) + " |"

    out = [f"### {_heading(circuit)}", ""]
    if circuit.description:
        out += [circuit.description, ""]
    out += [row(_HEADINGS), row(["---"] * len(_HEADINGS))]
    out += [row(cells) for cells in _rows(circuit)]
    legend = "Flows: " + ", ".join(f"{flow} {meaning}" for flow, meaning in FLOWS.items())
    out += ["", f"{legend}; intensity +, ++, +++, empty when inactive."]
    if circuit.source:
        out.append(f"Source: {circuit.source}.")
    notes = _notes(circuit)
    if notes:
        out += ["", "Inferred:"] + [f"- {note}" for note in notes]
    return "\n".join(out) + "\n"


def to_html(circuit: Circuit, standalone: bool = True) -> str:
    """The circuit as an HTML table (a whole page when ``standalone``)."""
    escape = html.escape
    head = "".join(f"<th>{escape(h)}</th>" for h in _HEADINGS)
    body = "\n".join(
        "<tr>" + "".join(f"<td>{escape(str(cell))}</td>" for cell in cells) + "</tr>"
        for cells in _rows(circuit)
    )
    parts = [f"<h3>{escape(_heading(circuit))}</h3>"]
    if circuit.description:
        parts.append(f"<p>{escape(circuit.description)}</p>")
    parts.append(
        f'<table class="circuit">\n<thead><tr>{head}</tr></thead>\n'
        f"<tbody>\n{body}\n</tbody>\n</table>"
    )
    legend = ", ".join(f"{flow} {meaning}" for flow, meaning in FLOWS.items())
    parts.append(f"<p>Flows: {escape(legend)}; intensity +, ++, +++, empty when inactive.</p>")
    if circuit.source:
        parts.append(f"<p>Source: {escape(circuit.source)}.</p>")
    notes = _notes(circuit)
    if notes:
        parts.append(
            "<p>Inferred:</p><ul>" + "".join(f"<li>{escape(n)}</li>" for n in notes) + "</ul>"
        )
    fragment = "\n".join(parts)
    if not standalone:
        return fragment
    style = (
        "body{font-family:sans-serif;max-width:80em;margin:1em auto}"
        "table.circuit{border-collapse:collapse}"
        "table.circuit th,table.circuit td"
        "{border:1px solid #999;padding:.3em .5em;vertical-align:top}"
    )
    return (
        f'<!DOCTYPE html>\n<html lang="en">\n<head><meta charset="utf-8">'
        f"<title>{escape(circuit.id)} tribological circuit</title><style>{style}</style></head>\n"
        f"<body>\n{fragment}\n</body>\n</html>\n"
    )


def plot_circuit(circuit: Circuit, path, log_x: bool = False) -> Path:
    """Timeline of the friction coefficient and the flow intensities against cycles.

    ``log_x`` uses a symmetric-log axis (linear below the first stage boundary) so that the
    first cycles and a 1e6-cycle test fit on one figure.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=(8, 5.5), layout="constrained")
    FigureCanvasAgg(figure)
    friction_axis, flow_axis = figure.subplots(2, 1, sharex=True, height_ratios=[1, 1.4])
    for stage in circuit.stages:
        if stage.friction_coefficient is not None:
            low, high = stage.friction_coefficient
            friction_axis.fill_between(
                [stage.start, stage.end], low, high, color="C0", alpha=0.3, lw=0
            )
            friction_axis.plot([stage.start, stage.end], [(low + high) / 2] * 2, color="C0")
        for axis in (friction_axis, flow_axis):
            axis.axvline(stage.end, color="0.6", ls=":", lw=1)
        friction_axis.annotate(
            stage.label,
            ((stage.start + stage.end) / 2, 1.0),
            xycoords=("data", "axes fraction"),
            ha="center",
            va="bottom",
            fontsize="small",
        )
    for offset, flow in enumerate(FLOWS):
        xs = [x for stage in circuit.stages for x in (stage.start, stage.end)]
        ys = [stage.flows[flow] + 0.06 * (offset - 2) for stage in circuit.stages for _ in range(2)]
        flow_axis.plot(xs, ys, lw=2, label=f"{flow} ({FLOWS[flow]})", color=f"C{offset + 1}")
    friction_axis.set_ylabel("friction coefficient")
    friction_axis.set_ylim(bottom=0)
    flow_axis.set_yticks(range(len(INTENSITIES)), INTENSITIES)
    flow_axis.set_ylim(-0.3, 4.0)  # room for the legend above +++
    flow_axis.set_ylabel("3rd body flow intensity")
    flow_axis.set_xlabel("operating cycles")
    flow_axis.set_xlim(circuit.stages[0].start, circuit.stages[-1].end)
    flow_axis.legend(loc="upper center", fontsize="small", ncols=3)
    if log_x:
        positive_ends = [s.end for s in circuit.stages if s.end > 0]
        flow_axis.set_xscale("symlog", linthresh=min(positive_ends) if positive_ends else 1.0)
    figure.suptitle(_heading(circuit))
    return save_figure(figure, path)
