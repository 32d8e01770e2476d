"""Meshes and mode shapes for ParaView: VTU or XDMF files through meshio.

The mesh of a :class:`~stickslip.fem.deck.Deck` (C3D4, C3D10, C3D8, C3D20 have the VTK node
order already: corners, then the mid-side nodes edge by edge) carries, as point data, one
displacement vector per mode, ``mode_<k>_<frequency>_Hz`` (e.g. ``mode_1_675.3_Hz``; shapes as
the :class:`ModeSet` holds them, mass-normalised for the embedded solver and CalculiX; ParaView's
*Warp By Vector* animates them), and ``node_id``. The frequencies are in the names only: meshio
writes no field data to VTU or XDMF.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import ConfigError
from .deck import Deck
from .modeset import ModeSet

MESHIO_CELLS = {"C3D4": "tetra", "C3D10": "tetra10", "C3D8": "hexahedron",
                "C3D20": "hexahedron20"}
EXPORT_SUFFIXES = (".vtu", ".xdmf")


def mode_name(number: int, frequency: float) -> str:
    """Point-data name of mode ``number`` (from 1) at ``frequency`` [Hz]."""
    return f"mode_{number}_{frequency:.6g}_Hz"


def mode_mesh(deck: Deck, modes: ModeSet | None = None):
    """A ``meshio.Mesh`` of ``deck`` with the mode shapes of ``modes`` as point data."""
    import meshio

    if deck.element_type not in MESHIO_CELLS:
        raise ConfigError(f"{deck.source}: cannot export {deck.element_type} elements; "
                          f"known: {', '.join(MESHIO_CELLS)}")
    order = np.argsort(deck.node_ids)
    rows = order[np.searchsorted(deck.node_ids, deck.connectivity, sorter=order)]
    if not np.array_equal(deck.node_ids[rows], deck.connectivity):
        raise ConfigError(f"{deck.source}: an element names a node the deck does not define")
    point_data = {"node_id": deck.node_ids.astype(np.int64)}
    if modes is not None:
        if modes.shapes is None or modes.node_ids is None:
            raise ConfigError(f"{modes.source}: no mode shapes to export (a .dat alone holds "
                              "only the tables; give the .frd or the matrices)")
        position = {int(node): row for row, node in enumerate(modes.node_ids)}
        missing = [int(node) for node in deck.node_ids if int(node) not in position]
        if missing:
            raise ConfigError(f"{modes.source}: no shape at node {missing[0]} of "
                              f"{deck.source} ({len(missing)} nodes missing)")
        take = np.array([position[int(node)] for node in deck.node_ids])
        for k, (shape, frequency) in enumerate(zip(modes.shapes, modes.frequencies), start=1):
            point_data[mode_name(k, frequency)] = np.ascontiguousarray(shape[take], dtype=float)
    return meshio.Mesh(np.asarray(deck.coordinates, dtype=float),
                       [(MESHIO_CELLS[deck.element_type], rows.astype(np.int64))],
                       point_data=point_data)


def export_modes(deck: Deck, modes: ModeSet | None, path) -> Path:
    """Write the mesh of ``deck`` with the shapes of ``modes`` to ``path`` (.vtu or .xdmf)."""
    import meshio

    target = Path(path)
    if target.suffix.lower() not in EXPORT_SUFFIXES:
        raise ConfigError(f"{target}: unknown format {target.suffix!r}; use .vtu or .xdmf")
    mesh = mode_mesh(deck, modes)
    if target.suffix.lower() == ".vtu":
        meshio.write(target, mesh, file_format="vtu")
    else:
        meshio.write(target, mesh, file_format="xdmf")
    return target
