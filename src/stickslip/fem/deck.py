"""The subset of the CalculiX/Abaqus input deck (``.inp``) that a modal analysis of a solid needs.

Supported keywords (anything else is a one-line error naming the keyword and line):

* ``*NODE`` (optional ``NSET=``), ``*ELEMENT, TYPE=C3D4|C3D10|C3D8|C3D20`` (optional ``ELSET=``;
  one element family per deck, quadratic elements with straight edges);
* ``*NSET`` / ``*ELSET`` (ids, set names, or ``GENERATE`` ranges);
* ``*MATERIAL, NAME=`` with ``*ELASTIC`` (isotropic E, ν) and ``*DENSITY``;
  ``*SOLID SECTION, ELSET=, MATERIAL=``;
* ``*BOUNDARY``: fixed degrees of freedom ``node|set, first[, last[, 0]]``, ``ENCASTRE``, ``PINNED``
  (degrees 4-6, rotations, do not exist on solid nodes and are skipped);
* one ``*STEP`` with ``*FREQUENCY`` (first data field: number of modes) and ``*END STEP``;
* ``*HEADING`` and output requests (``*NODE FILE``, ``*EL FILE``, ``*NODE PRINT``, ``*EL PRINT``,
  ``*NODE OUTPUT``, ``*ELEMENT OUTPUT``, ``*OUTPUT``) are read and ignored.

Numbers are taken in SI (m, kg, Pa, kg/m³). Abaqus node ordering is kept as written; the solver maps
it to scikit-fem's (:mod:`stickslip.fem.solver`). :func:`write_inp` writes a :class:`Deck` back for
CalculiX, with ``*NODE FILE`` output of the mode shapes.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..inputs import read_text
from ..outputs import write_text
from ..errors import ConfigError, FileFormatError

# Nodes per element; C3D20R/C3D8R (reduced integration) and C3D8I are different elements.
ELEMENT_NODES = {"C3D4": 4, "C3D10": 10, "C3D8": 8, "C3D20": 20}
_IGNORED = {"HEADING", "NODE FILE", "EL FILE", "NODE PRINT", "EL PRINT", "NODE OUTPUT",
            "ELEMENT OUTPUT", "OUTPUT", "END STEP"}
_SUPPORTED = {"NODE", "ELEMENT", "NSET", "ELSET", "MATERIAL", "ELASTIC", "DENSITY",
              "SOLID SECTION", "BOUNDARY", "STEP", "FREQUENCY"} | _IGNORED
_BOUNDARY_TYPES = {"ENCASTRE": (1, 3), "PINNED": (1, 3)}  # solids carry translations only


@dataclass(frozen=True)
class Material:
    """An isotropic elastic material of a deck (SI)."""

    name: str
    youngs_modulus: float  # Pa
    poisson_ratio: float
    density: float  # kg/m³


@dataclass
class Deck:
    """A solid mesh with materials, fixed degrees of freedom and the number of modes wanted."""

    node_ids: np.ndarray
    coordinates: np.ndarray  # (nodes, 3) m
    element_type: str
    element_ids: np.ndarray
    connectivity: np.ndarray  # (elements, nodes per element) node ids, Abaqus ordering
    materials: dict[str, Material]
    sections: list[tuple[str, str]]  # (elset, material)
    fixed: list[tuple[str, int, int]]  # (nset or node id as text, first dof, last dof)
    nsets: dict[str, np.ndarray] = field(default_factory=dict)
    elsets: dict[str, np.ndarray] = field(default_factory=dict)
    n_modes: int | None = None
    source: str = "deck"

    def node_positions(self, ids) -> np.ndarray:
        """Row of each node id in ``node_ids``; ConfigError naming the first unknown id."""
        ids = np.atleast_1d(np.asarray(ids, dtype=np.int64))
        order = np.argsort(self.node_ids)
        found = np.searchsorted(self.node_ids, ids, sorter=order)
        found = np.minimum(found, len(order) - 1)
        positions = order[found]
        missing = self.node_ids[positions] != ids
        if missing.any():
            raise ConfigError(f"{self.source}: node {ids[missing][0]} is not in the mesh "
                              f"(node ids {self.node_ids.min()}..{self.node_ids.max()})")
        return positions

    def node_set(self, name_or_id: str) -> np.ndarray:
        """Node ids of a set name or of one node id written as text."""
        key = name_or_id.strip().upper()
        if key in self.nsets:
            return self.nsets[key]
        if re.fullmatch(r"\d+", key):
            ids = np.array([int(key)])
            self.node_positions(ids)
            return ids
        raise ConfigError(f"{self.source}: no node set {name_or_id!r}")

    def element_positions(self, elset: str) -> np.ndarray:
        """Rows of the elements of set ``elset`` in ``element_ids``."""
        key = elset.upper()
        if key not in self.elsets:
            raise ConfigError(f"{self.source}: no element set {elset!r}")
        ids = self.elsets[key]
        if not len(self.element_ids):
            raise ConfigError(f"{self.source}: element set {elset!r}: the deck has no elements")
        order = np.argsort(self.element_ids)
        found = order[np.minimum(np.searchsorted(self.element_ids, ids, sorter=order),
                                 len(order) - 1)]
        missing = self.element_ids[found] != ids
        if missing.any():
            raise ConfigError(f"{self.source}: element set {elset!r}: element "
                              f"{ids[missing][0]} is not defined")
        return found


class _Reader:
    """Line-by-line state of the parser; every error names the file and the line."""

    def __init__(self, path: Path):
        self.path = path
        self.nodes: dict[int, tuple[float, float, float]] = {}
        self.elements: dict[int, list[int]] = {}
        self.element_type: str | None = None
        self.nsets: dict[str, list[int]] = {}
        self.elsets: dict[str, list[int]] = {}
        self.materials: dict[str, dict] = {}
        self.current_material: str | None = None
        self.sections: list[tuple[str, str]] = []
        self.fixed: list[tuple[str, int, int]] = []
        self.n_modes: int | None = None
        self.in_step = False
        self.steps = 0

    def error(self, line_number: int, message: str) -> ConfigError:
        return ConfigError(f"{self.path}:{line_number}: {message}")


def _keyword(text: str):
    """``*SOLID SECTION, ELSET=A, MATERIAL=B`` -> ("SOLID SECTION", {"ELSET": "A", ...})."""
    parts = [part.strip() for part in text[1:].split(",")]
    parameters = {}
    for part in parts[1:]:
        if not part:
            continue
        key, _, value = part.partition("=")
        parameters[key.strip().upper()] = value.strip()
    return " ".join(parts[0].upper().split()), parameters


def _fields(text: str) -> list[str]:
    return [part.strip() for part in text.split(",") if part.strip()]


def parse_inp(path) -> Deck:
    """Read a deck (see the module docstring for the keywords supported)."""
    path = Path(path)
    lines = read_text(path, "a text input deck").splitlines()
    reader = _Reader(path)
    keyword, parameters, pending = None, {}, []
    if not any(line.lstrip().startswith("*") and not line.lstrip().startswith("**")
               for line in lines):
        raise FileFormatError(f"{path}: not an input deck (no *KEYWORD line)")
    for number, raw in enumerate(lines, start=1):
        line = raw.strip()
        if not line or line.startswith("**"):
            continue
        if line.startswith("*"):
            if pending:
                raise reader.error(number, f"*ELEMENT {pending[0]}: incomplete node list")
            keyword, parameters = _keyword(line)
            if keyword not in _SUPPORTED:
                raise reader.error(number, f"keyword *{keyword} is not supported by the embedded "
                                           "modal FEM")
            _open_keyword(reader, number, keyword, parameters)
            continue
        if keyword is None:
            raise reader.error(number, "data line before any *KEYWORD")
        try:
            pending = _data_line(reader, number, keyword, parameters, _fields(line), pending)
        except ConfigError:
            raise
        except (ValueError, IndexError, KeyError, OverflowError):
            raise reader.error(number, f"cannot read the *{keyword} data {line!r}") from None
    if pending:
        raise reader.error(len(lines), f"*ELEMENT {pending[0]}: incomplete node list")
    return _build(reader)


def read_nodes(path) -> tuple[np.ndarray, np.ndarray]:
    """Node ids and coordinates of the ``*NODE`` blocks of any deck (other keywords skipped)."""
    path = Path(path)
    nodes: dict[int, tuple[float, float, float]] = {}
    in_nodes = False
    for number, raw in enumerate(read_text(path, "a text input deck").splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith("**"):
            continue
        if line.startswith("*"):
            in_nodes = _keyword(line)[0] == "NODE"
        elif in_nodes:
            values = _fields(line)
            try:
                nodes[int(values[0])] = tuple(float(v) for v in values[1:4])
            except (ValueError, IndexError):
                raise ConfigError(f"{path}:{number}: cannot read the *NODE data {line!r}") from None
    if not nodes:
        raise FileFormatError(f"{path}: no *NODE data")
    ids = np.array(sorted(nodes), dtype=np.int64)
    return ids, np.array([nodes[i] for i in ids], dtype=float).reshape(len(ids), 3)


def _open_keyword(reader: _Reader, number: int, keyword: str, parameters: dict) -> None:
    if keyword == "ELEMENT":
        element_type = parameters.get("TYPE", "").upper()
        if element_type not in ELEMENT_NODES:
            raise reader.error(number, f"element type {element_type or '(none)'} is not supported "
                                       f"(supported: {', '.join(ELEMENT_NODES)})")
        if reader.element_type not in (None, element_type):
            raise reader.error(number, f"mixing {reader.element_type} and {element_type} elements "
                                       "is not supported")
        reader.element_type = element_type
    elif keyword == "MATERIAL":
        name = parameters.get("NAME", "").upper()
        if not name:
            raise reader.error(number, "*MATERIAL needs NAME=")
        reader.materials[name] = {"line": number}
        reader.current_material = name
    elif keyword in ("ELASTIC", "DENSITY"):
        if not reader.materials:
            raise reader.error(number, f"*{keyword} outside a *MATERIAL")
        if keyword == "ELASTIC" and parameters.get("TYPE", "ISO").upper() != "ISO":
            raise reader.error(number, f"*ELASTIC, TYPE={parameters['TYPE']} is not supported "
                                       "(isotropic only)")
    elif keyword == "SOLID SECTION":
        elset, material = parameters.get("ELSET", ""), parameters.get("MATERIAL", "")
        if not elset or not material:
            raise reader.error(number, "*SOLID SECTION needs ELSET= and MATERIAL=")
        reader.sections.append((elset.upper(), material.upper()))
    elif keyword == "STEP":
        reader.steps += 1
        if reader.steps > 1:
            raise reader.error(number, "only one *STEP (a *FREQUENCY step) is supported")
        reader.in_step = True
    elif keyword == "FREQUENCY" and not reader.in_step:
        raise reader.error(number, "*FREQUENCY outside a *STEP")
    elif keyword in ("NSET", "ELSET"):
        name = parameters.get(keyword, "").upper()
        if not name:
            raise reader.error(number, f"*{keyword} needs {keyword}=")
        (reader.nsets if keyword == "NSET" else reader.elsets).setdefault(name, [])


def _data_line(reader: _Reader, number: int, keyword: str, parameters: dict, values: list[str],
               pending: list[int]) -> list[int]:
    """Consume one data line; returns the element still being read (continued on next line)."""
    if keyword in _IGNORED:
        return []
    if keyword == "NODE":
        if len(values) < 4:
            raise reader.error(number, "a *NODE line needs id, x, y, z")
        node = int(values[0])
        if node in reader.nodes:
            raise reader.error(number, f"node {node} is defined twice")
        reader.nodes[node] = tuple(float(v) for v in values[1:4])
        if not all(math.isfinite(v) for v in reader.nodes[node]):
            raise reader.error(number, f"node {node}: coordinates must be finite")
        if "NSET" in parameters:
            reader.nsets.setdefault(parameters["NSET"].upper(), []).append(node)
    elif keyword == "ELEMENT":
        pending = pending + [int(v) for v in values]
        needed = 1 + ELEMENT_NODES[reader.element_type]
        if len(pending) < needed:
            return pending
        if len(pending) > needed:
            raise reader.error(number, f"element {pending[0]}: {len(pending) - 1} nodes for a "
                                       f"{reader.element_type} ({needed - 1} expected)")
        if pending[0] in reader.elements:
            raise reader.error(number, f"element {pending[0]} is defined twice")
        reader.elements[pending[0]] = pending[1:]
        if "ELSET" in parameters:
            reader.elsets.setdefault(parameters["ELSET"].upper(), []).append(pending[0])
    elif keyword in ("NSET", "ELSET"):
        target = (reader.nsets if keyword == "NSET" else reader.elsets)[parameters[keyword].upper()]
        if "GENERATE" in parameters:
            start, stop, *step = (int(v) for v in values)
            target.extend(range(start, stop + 1, step[0] if step else 1))
        else:
            sets = reader.nsets if keyword == "NSET" else reader.elsets
            for value in values:
                if re.fullmatch(r"-?\d+", value):
                    target.append(int(value))
                elif value.upper() in sets:
                    target.extend(sets[value.upper()])
                else:
                    raise reader.error(number, f"*{keyword}: unknown set {value!r}")
    elif keyword == "ELASTIC":
        material = reader.materials[reader.current_material]
        if "elastic" in material:
            raise reader.error(number, "temperature-dependent *ELASTIC is not supported")
        material["elastic"] = (float(values[0]), float(values[1]))
    elif keyword == "DENSITY":
        material = reader.materials[reader.current_material]
        if "density" in material:
            raise reader.error(number, "temperature-dependent *DENSITY is not supported")
        material["density"] = float(values[0])
    elif keyword == "BOUNDARY":
        target = values[0]
        if len(values) == 2 and values[1].upper() in _BOUNDARY_TYPES:
            first, last = _BOUNDARY_TYPES[values[1].upper()]
        else:
            first = int(values[1])
            last = int(values[2]) if len(values) > 2 else first
            if len(values) > 3 and float(values[3]) != 0.0:
                raise reader.error(number, "prescribed non-zero displacements are not supported "
                                           "(fixed *BOUNDARY only)")
            if not 1 <= first <= last <= 6:
                raise reader.error(number, f"degrees of freedom {first}-{last} are not 1-6")
            if first > 3:
                return []  # rotations: solids have none, as in CalculiX
            last = min(last, 3)
        reader.fixed.append((target, first, last))
    elif keyword == "FREQUENCY":
        reader.n_modes = int(values[0])
        if reader.n_modes < 1:
            raise reader.error(number, f"*FREQUENCY asks for {reader.n_modes} modes")
    elif keyword in ("MATERIAL", "SOLID SECTION", "STEP"):
        pass  # MATERIAL/STEP carry no data; a SOLID SECTION data line is a thickness, unused
    return []


def _build(reader: _Reader) -> Deck:
    path = reader.path
    if not reader.nodes or not reader.elements:
        raise FileFormatError(f"{path}: no {'*NODE' if not reader.nodes else '*ELEMENT'} data")
    node_ids = np.array(sorted(reader.nodes), dtype=np.int64)
    coordinates = np.array([reader.nodes[i] for i in node_ids], dtype=float)
    element_ids = np.array(sorted(reader.elements), dtype=np.int64)
    connectivity = np.array([reader.elements[i] for i in element_ids], dtype=np.int64)
    materials = {}
    for name, data in reader.materials.items():
        for needed, keyword in (("elastic", "*ELASTIC"), ("density", "*DENSITY")):
            if needed not in data:
                raise ConfigError(f"{path}:{data['line']}: material {name} has no {keyword}")
        youngs, poisson = data["elastic"]
        materials[name] = Material(name, youngs, poisson, data["density"])
    deck = Deck(
        node_ids=node_ids, coordinates=coordinates, element_type=reader.element_type,
        element_ids=element_ids, connectivity=connectivity, materials=materials,
        sections=reader.sections, fixed=reader.fixed,
        nsets={k: np.array(v, dtype=np.int64) for k, v in reader.nsets.items()},
        elsets={k: np.array(v, dtype=np.int64) for k, v in reader.elsets.items()},
        n_modes=reader.n_modes, source=str(path))
    check_deck(deck)
    return deck


def check_deck(deck: Deck) -> None:
    """Every element's nodes exist, every element has one section, every section a material."""
    deck.node_positions(np.unique(deck.connectivity))
    covered = np.zeros(len(deck.element_ids), dtype=int)
    for elset, material in deck.sections:
        if material not in deck.materials:
            raise ConfigError(f"{deck.source}: *SOLID SECTION uses unknown material {material}")
        covered[deck.element_positions(elset)] += 1
    if (covered == 0).any():
        raise ConfigError(f"{deck.source}: element {deck.element_ids[covered == 0][0]} has no "
                          "*SOLID SECTION")
    if (covered > 1).any():
        raise ConfigError(f"{deck.source}: element {deck.element_ids[covered > 1][0]} is in two "
                          "*SOLID SECTIONs")
    for target, _, _ in deck.fixed:
        deck.node_set(target)


def write_inp(deck: Deck, path, n_modes: int | None = None) -> Path:
    """Write ``deck`` as a CalculiX frequency-step deck (mode shapes to the ``.frd``)."""
    path = Path(path)
    n_modes = n_modes or deck.n_modes or 10
    lines = ["*HEADING", f"stickslip modal deck from {deck.source}", "*NODE"]
    lines += [f"{i}, {x:.12g}, {y:.12g}, {z:.12g}"
              for i, (x, y, z) in zip(deck.node_ids, deck.coordinates)]
    lines.append(f"*ELEMENT, TYPE={deck.element_type}")
    for element, nodes in zip(deck.element_ids, deck.connectivity):
        values = [str(element)] + [str(n) for n in nodes]
        lines += [", ".join(values[i:i + 16]) + ("," if i + 16 < len(values) else "")
                  for i in range(0, len(values), 16)]
    for name, ids in deck.nsets.items():
        lines.append(f"*NSET, NSET={name}")
        lines += [", ".join(str(i) for i in ids[k:k + 16]) for k in range(0, len(ids), 16)]
    for name, ids in deck.elsets.items():
        lines.append(f"*ELSET, ELSET={name}")
        lines += [", ".join(str(i) for i in ids[k:k + 16]) for k in range(0, len(ids), 16)]
    for material in deck.materials.values():
        lines += [f"*MATERIAL, NAME={material.name}", "*ELASTIC",
                  f"{material.youngs_modulus:.12g}, {material.poisson_ratio:.12g}", "*DENSITY",
                  f"{material.density:.12g}"]
    for elset, material in deck.sections:
        lines.append(f"*SOLID SECTION, ELSET={elset}, MATERIAL={material}")
    lines.append("*BOUNDARY")
    lines += [f"{target}, {first}, {last}" for target, first, last in deck.fixed]
    lines += ["*STEP", "*FREQUENCY", str(n_modes), "*NODE FILE", "U", "*END STEP"]
    return write_text(path, "\n".join(lines) + "\n")
