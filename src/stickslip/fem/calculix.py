"""CalculiX results of a ``*FREQUENCY`` step: ``.dat`` tables, ``.frd`` mode shapes, matrices.

* ``.dat``: the ``E I G E N V A L U E   O U T P U T`` table (frequency in cycles/time), the
  ``P A R T I C I P A T I O N   F A C T O R S`` and ``E F F E C T I V E   M O D A L   M A S S``
  tables (x, y, z and rotations about the global origin) and ``T O T A L   E F F E C T I V E
  M A S S``, which CalculiX computes over the unconstrained nodes (the model's moving mass).
* ``.frd`` (ASCII, short or long format): the node block (``2C``, fixed columns: `` -1``, node id
  in 5 or 10 columns, coordinates in 12-column fields) and one ``DISP`` block per mode (``1PMODE``
  mode number, ``1PGM`` generalised mass, ``100CL`` frequency). CalculiX mass-normalises the shapes.
* ``*FREQUENCY, SOLVER=MATRIXSTORAGE`` files: ``job.sti`` and ``job.mas`` (upper triangle, one
  ``row column value`` per line, 1-based, over the free degrees of freedom) and ``job.dof`` (one
  ``node.direction`` per row). The generalised eigenproblem is solved here (shift-invert Lanczos);
  node coordinates come from ``job.inp`` beside them when it is there.
"""

from __future__ import annotations

import io
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.sparse

from ..inputs import read_text
from ..errors import ConfigError, FileFormatError
from .deck import read_nodes
from .modeset import ModeSet
from .solver import frequencies_from_eigenvalues, lowest_modes, rigid_body_fields

_EIGENVALUES = "E I G E N V A L U E   O U T P U T"
_PARTICIPATION = "P A R T I C I P A T I O N   F A C T O R S"
_EFFECTIVE = "E F F E C T I V E   M O D A L   M A S S"
_TOTAL = "T O T A L   E F F E C T I V E   M A S S"
_ROW = re.compile(r"^\s*(\d+)((?:\s+[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)+)\s*$")
_FREQUENCY_MATCH = 1e-5  # .dat prints 7 digits, .frd 10


def _text(path: Path, what: str) -> str:
    return read_text(path, f"a text {what}")


def table_rows(lines: list[str], start: int, columns: int) -> dict[int, np.ndarray]:
    """Rows ``mode value...`` (``columns`` values) after the header line ``start``, to the
    table's end."""
    rows: dict[int, np.ndarray] = {}
    for line in lines[start + 1:]:
        match = _ROW.match(line)
        if match:
            values = match.group(2).split()
            if len(values) == columns:
                rows[int(match.group(1))] = np.array([float(v) for v in values])
                continue
        if rows and line.strip():
            break
    return rows


def _header(lines: list[str], title: str, path: Path, required: bool = True) -> int | None:
    found = [i for i, line in enumerate(lines) if title in line]
    if len(found) > 1:
        raise FileFormatError(f"{path}: {len(found)} frequency steps; one is supported")
    if not found:
        if required:
            raise FileFormatError(f"{path}: no '{title}' table (not a CalculiX frequency-step "
                                  ".dat)")
        return None
    return found[0]


def read_dat(path) -> ModeSet:
    """Frequencies, participation factors, effective and total masses of a CalculiX ``.dat``."""
    path = Path(path)
    lines = _text(path, "CalculiX .dat").splitlines()
    eigen = table_rows(lines, _header(lines, _EIGENVALUES, path), 4)
    if not eigen:
        raise FileFormatError(f"{path}: the eigenvalue table has no rows")
    numbers = sorted(eigen)
    if numbers != list(range(1, len(numbers) + 1)):
        raise FileFormatError(f"{path}: eigenvalue table modes {numbers[:5]}... are not 1..n")
    eigenvalues = np.array([eigen[n][0] for n in numbers])
    frequencies = frequencies_from_eigenvalues(eigenvalues, path)
    tables = {}
    for title in (_PARTICIPATION, _EFFECTIVE):
        start = _header(lines, title, path, required=False)
        rows = {} if start is None else table_rows(lines, start, 6)
        if start is not None and sorted(rows) != numbers:
            raise FileFormatError(f"{path}: the {title} table does not list modes 1..{numbers[-1]}")
        tables[title] = (np.array([rows[n] for n in numbers]) if rows
                         else np.full((len(numbers), 6), np.nan))
    participation, effective = tables[_PARTICIPATION], tables[_EFFECTIVE]
    if np.isnan(effective).all():
        effective = participation**2
    total = None
    start = _header(lines, _TOTAL, path, required=False)
    if start is not None:
        for line in lines[start + 1:]:
            values = line.split()
            if len(values) == 6:
                try:
                    total = np.array([float(v) for v in values])
                    break
                except ValueError:
                    continue
    return ModeSet(frequencies=frequencies, participation=participation, effective_mass=effective,
                   modal_masses=np.ones(len(numbers)), reference_point=np.zeros(3),
                   total_mass=total, source=str(path))


@dataclass(frozen=True)
class FrdModes:
    """Mode shapes and frequencies read from a CalculiX .frd file."""

    node_ids: np.ndarray
    coordinates: np.ndarray  # (nodes, 3)
    frequencies: np.ndarray  # (modes,) Hz
    modal_masses: np.ndarray  # (modes,) generalised masses (1PGM)
    shapes: np.ndarray  # (modes, nodes, 3)


def _record(line: str, long_format: bool, count: int, path: Path, number: int):
    """`` -1`` record: node id and ``count`` 12-column values (which may touch:
    ``1.0E+00-2.0E-01``)."""
    width = 10 if long_format else 5
    try:
        node = int(line[3:3 + width])
        start = 3 + width
        return node, [float(line[start + 12 * k:start + 12 * (k + 1)]) for k in range(count)]
    except ValueError:
        raise FileFormatError(f"{path}:{number}: cannot read the record {line.strip()!r}") from None


def read_frd(path) -> FrdModes:
    """Node coordinates and the ``DISP`` mode shapes of an ASCII CalculiX ``.frd``."""
    path = Path(path)
    lines = _text(path, "CalculiX .frd").splitlines()
    if not lines or lines[0].strip() != "1C":
        raise FileFormatError(f"{path}: not a CalculiX .frd file (no 1C header)")
    nodes: dict[int, list[float]] = {}
    modes: list[dict] = []
    current: dict = {}
    index = 0

    def block_end(start: int) -> int:
        """Index of the `` -3`` line closing the block opened at ``start`` (a truncated file has
        none)."""
        for end in range(start + 1, len(lines)):
            if lines[end].startswith(" -3"):
                return end
        raise FileFormatError(f"{path}:{start + 1}: block not closed by a -3 line (the file is "
                              "truncated)")

    while index < len(lines):
        line = lines[index]
        fields = line.split()
        key = fields[0] if fields else ""
        try:
            if key == "2C":
                flag = int(fields[-1])
                if flag > 1:
                    raise FileFormatError(f"{path}:{index + 1}: binary .frd is not supported "
                                          "(write it as ASCII: *NODE FILE output, no "
                                          "OUTPUT=BINARY)")
                end = block_end(index)
                for number in range(index + 1, end):
                    node, xyz = _record(lines[number], flag == 1, 3, path, number + 1)
                    if node in nodes:
                        raise FileFormatError(f"{path}:{number + 1}: node {node} appears twice")
                    nodes[node] = xyz
                index = end
            elif key == "1PMODE":
                current = {"number": int(fields[1])}
            elif key == "1PGM":
                current["modal_mass"] = float(fields[1])
            elif key == "100CL":
                current["frequency"] = float(line[12:24])
                current["long"] = fields[-1] == "1"
            elif line.startswith(" -4"):
                name = fields[1]
                end = block_end(index)
                values = {}
                for number in range(index + 1, end):
                    if lines[number].startswith(" -1"):
                        node, disp = _record(lines[number], current.get("long", True), 3, path,
                                             number + 1)
                        values[node] = disp
                if name == "DISP" and "number" in current:
                    modes.append({**current, "values": values, "line": index + 1})
                index = end
        except (ValueError, IndexError):
            raise FileFormatError(f"{path}:{index + 1}: cannot read {line.strip()!r}") from None
        index += 1
    if not nodes:
        raise FileFormatError(f"{path}: no node block (2C) in the .frd")
    if not modes:
        raise FileFormatError(f"{path}: no DISP mode shapes (request *NODE FILE with U in the "
                              "*FREQUENCY step)")
    node_ids = np.array(sorted(nodes), dtype=np.int64)
    row = {node: k for k, node in enumerate(node_ids)}
    shapes = np.zeros((len(modes), len(node_ids), 3))
    for k, mode in enumerate(modes):
        for node, disp in mode["values"].items():
            if node not in row:
                raise FileFormatError(f"{path}:{mode['line']}: mode {mode['number']} has a value "
                                      f"at node {node}, which is not in the node block")
            shapes[k, row[node]] = disp
    return FrdModes(node_ids=node_ids, coordinates=np.array([nodes[n] for n in node_ids]),
                    frequencies=np.array([m.get("frequency", np.nan) for m in modes]),
                    modal_masses=np.array([m.get("modal_mass", 1.0) for m in modes]),
                    shapes=shapes)


def read_dat_frd(dat, frd) -> ModeSet:
    """The ``.dat`` tables with the ``.frd`` shapes of the same run (frequencies must agree)."""
    modes = read_dat(dat)
    shapes = read_frd(frd)
    if len(shapes.frequencies) != len(modes.frequencies) or not np.allclose(
            shapes.frequencies, modes.frequencies, rtol=_FREQUENCY_MATCH, atol=1e-6):
        raise FileFormatError(f"{frd} and {dat} are not from the same run: "
                              f"{len(shapes.frequencies)} vs {len(modes.frequencies)} modes, or "
                              "different frequencies")
    if not np.allclose(shapes.modal_masses, 1.0, rtol=1e-4):
        raise ConfigError(f"{frd}: generalised masses {shapes.modal_masses[:3]}... are not 1: the "
                          "shapes are not mass-normalised like the .dat participation factors")
    return ModeSet(frequencies=modes.frequencies, participation=modes.participation,
                   effective_mass=modes.effective_mass, modal_masses=modes.modal_masses,
                   reference_point=modes.reference_point, total_mass=modes.total_mass,
                   node_ids=shapes.node_ids, coordinates=shapes.coordinates, shapes=shapes.shapes,
                   source=str(dat))


def _matrix(path: Path, size: int) -> scipy.sparse.csr_matrix:
    text = read_text(path, "a CalculiX matrix file")
    try:
        data = np.loadtxt(io.StringIO(text), ndmin=2)
    except ValueError:
        raise FileFormatError(f"{path}: not a CalculiX matrix file (row column value)") from None
    if data.shape[1] != 3 or data.shape[0] == 0:
        raise FileFormatError(f"{path}: not a CalculiX matrix file (row column value)")
    if not np.isfinite(data).all():
        raise FileFormatError(f"{path}: non-finite entries in the matrix")
    rows, columns = data[:, 0].astype(np.int64) - 1, data[:, 1].astype(np.int64) - 1
    if rows.min() < 0 or max(rows.max(), columns.max()) >= size:
        raise FileFormatError(f"{path}: indices beyond the {size} degrees of freedom of the .dof")
    upper = scipy.sparse.coo_matrix((data[:, 2], (rows, columns)), shape=(size, size)).tocsr()
    return (upper + upper.T - scipy.sparse.diags(upper.diagonal())).tocsr()


def read_matrices(path, n_modes: int = 10, reference_point=(0.0, 0.0, 0.0)) -> ModeSet:
    """Modes from ``job.sti``/``job.mas``/``job.dof`` (``path`` is any of them, or the job name)."""
    stem = Path(path).with_suffix("")
    dof_path = stem.with_suffix(".dof")
    if not dof_path.exists():
        raise FileFormatError(f"{dof_path}: no such file (the .dof lists the matrices' rows)")
    dof_text = read_text(dof_path, "a CalculiX .dof file").split()
    try:
        pairs = np.array([[int(part) for part in entry.split(".")] for entry in dof_text])
    except ValueError:
        raise FileFormatError(f"{dof_path}: not a CalculiX .dof file (node.direction)") from None
    if pairs.ndim != 2 or pairs.shape[1] != 2 or not np.isin(pairs[:, 1], (1, 2, 3)).all():
        raise FileFormatError(f"{dof_path}: not a CalculiX .dof file (node.direction)")
    size = len(pairs)
    stiffness = _matrix(stem.with_suffix(".sti"), size)
    mass = _matrix(stem.with_suffix(".mas"), size)
    eigenvalues, vectors = lowest_modes(stiffness, mass, n_modes)
    frequencies = frequencies_from_eigenvalues(eigenvalues, stem.with_suffix(".sti"))

    deck_path = stem.with_suffix(".inp")
    if deck_path.exists():
        node_ids, coordinates = read_nodes(deck_path)
    else:
        node_ids, coordinates = np.unique(pairs[:, 0]), None
    row_of = {node: k for k, node in enumerate(node_ids)}
    missing = [node for node in np.unique(pairs[:, 0]) if node not in row_of]
    if missing:
        raise FileFormatError(f"{deck_path}: node {missing[0]} of the .dof is not in the deck")
    rows = np.array([row_of[node] for node in pairs[:, 0]])
    component = pairs[:, 1] - 1
    fields = rigid_body_fields(None if coordinates is None else coordinates[rows], component,
                               reference_point)
    participation = vectors.T @ (mass @ fields)
    shapes = np.zeros((n_modes, len(node_ids), 3))
    shapes[:, rows, component] = vectors.T
    return ModeSet(frequencies=frequencies, participation=participation,
                   effective_mass=participation**2, modal_masses=np.ones(n_modes),
                   reference_point=np.asarray(reference_point, dtype=float),
                   total_mass=np.einsum("ij,ij->j", fields, mass @ fields),
                   node_ids=node_ids, coordinates=coordinates, shapes=shapes,
                   source=str(stem.with_suffix(".sti")))
