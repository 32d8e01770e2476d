"""Modes as a frequency analysis gives them (every node, every direction), before ports are chosen.

Both the embedded solver and the importers produce a :class:`ModeSet`; its
:meth:`ModeSet.to_modal_model` picks the actuation direction and the ports of Fig.5.9 (actuator ends
d1, d2 and contact point D, by node id or by the node nearest a coordinate) and returns the
:class:`~stickslip.structure.modal.ModalModel` the motor uses.

Participation factors follow Abaqus, Γ = φᵀMr / φᵀMφ, six per mode (x, y, z and rotations rx, ry,
rz about ``reference_point``); the effective mass is φᵀMφ·Γ². For CalculiX and the embedded solver
the shapes are mass-normalised (φᵀMφ = 1) and Γ = φᵀMr.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..errors import ConfigError
from ..structure.modal import DIRECTIONS, TRANSLATIONS, ModalModel, Mode

AXES = {axis: index for index, axis in enumerate(TRANSLATIONS)}


@dataclass(frozen=True)
class ModeSet:
    """Frequencies, participation factors and (optionally) shapes of the modes of a mesh."""

    frequencies: np.ndarray  # (modes,) Hz
    participation: np.ndarray  # (modes, 6) Γ along x, y, z, rx, ry, rz
    effective_mass: np.ndarray  # (modes, 6) kg and kg·m²
    modal_masses: np.ndarray  # (modes,) φᵀMφ of the stored shapes
    reference_point: np.ndarray  # (3,) m, centre of the rotational factors
    total_mass: np.ndarray | None = None  # (6,) mass of the unconstrained nodes per direction
    node_ids: np.ndarray | None = None  # (nodes,)
    coordinates: np.ndarray | None = None  # (nodes, 3) m
    shapes: np.ndarray | None = None  # (modes, nodes, 3)
    source: str = ""

    def about(self, point) -> "ModeSet":
        """The same modes with rotational factors about ``point`` instead of ``reference_point``.

        A rotation about axis e through P is e × (X − P), so Γ_e(P) = Γ_e(O) − (e × (P − O))·Γ_t,
        Γ_t the translational factors. The total rotational inertia needs the mass's first moments,
        which the factors do not carry: it is dropped unless the point is unchanged.
        """
        point = np.asarray(point, dtype=float)
        shift = point - self.reference_point
        if not shift.any():
            return self
        participation = self.participation.copy()
        for index, axis in enumerate(np.eye(3)):
            participation[:, 3 + index] -= self.participation[:, :3] @ np.cross(axis, shift)
        effective = self.effective_mass.copy()
        effective[:, 3:] = self.modal_masses[:, None] * participation[:, 3:] ** 2
        total = None if self.total_mass is None else np.concatenate(
            [self.total_mass[:3], np.full(3, np.nan)])
        return replace(self, participation=participation, effective_mass=effective,
                       reference_point=point, total_mass=total)

    def node_row(self, port: str, node: int | None = None, point=None) -> int:
        """Row of the port's node: by id, or the node nearest ``point``."""
        if self.node_ids is None or self.shapes is None:
            raise ConfigError(f"{self.source}: the {port} port needs mode shapes "
                              "(a .frd file or the stiffness and mass matrices)")
        if node is not None:
            rows = np.flatnonzero(self.node_ids == node)
            if rows.size == 0:
                raise ConfigError(f"{self.source}: {port} node {node} is not in the mesh "
                                  f"(node ids {self.node_ids.min()}..{self.node_ids.max()})")
            return int(rows[0])
        if self.coordinates is None:
            raise ConfigError(f"{self.source}: the {port} port by coordinates needs the node "
                              "coordinates (the input deck beside the matrices)")
        distance = np.linalg.norm(self.coordinates - np.asarray(point, dtype=float), axis=1)
        return int(np.argmin(distance))

    def to_modal_model(self, direction: str = "x", *, actuator_nodes=None, actuator_points=None,
                       contact_node=None, contact_point=None, actuator_axis: str | None = None,
                       reference_point=None) -> ModalModel:
        """The :class:`ModalModel` for actuation along ``direction`` with the given ports.

        Ports are optional (without them the model serves CEMPF, not the state-space). The
        actuator-end values are taken along ``actuator_axis`` (default: ``direction``).
        """
        if direction not in TRANSLATIONS:
            raise ConfigError(f"direction: expected one of x, y, z, got {direction!r}")
        actuator_axis = actuator_axis or direction
        if actuator_axis not in TRANSLATIONS:
            raise ConfigError(f"actuator axis: expected one of x, y, z, got {actuator_axis!r}")
        modes = self if reference_point is None else self.about(reference_point)
        ports, ends, contact = {}, None, None
        if actuator_nodes is not None or actuator_points is not None:
            pairs = zip(("actuator end d1", "actuator end d2"),
                        actuator_nodes or (None, None), actuator_points or (None, None))
            rows = [modes.node_row(name, node, point) for name, node, point in pairs]
            ends = modes.shapes[:, rows, AXES[actuator_axis]]
            ports["actuator_ends"] = modes._port(rows, actuator_points)
        if contact_node is not None or contact_point is not None:
            row = modes.node_row("contact", contact_node, contact_point)
            contact = modes.shapes[:, row, AXES[direction]]
            ports["contact"] = modes._port([row], None if contact_point is None
                                           else [contact_point])
        mode_list = []
        for index, frequency in enumerate(modes.frequencies):
            keep = np.isfinite(modes.participation[index])
            mode_list.append(Mode(
                frequency=float(frequency),
                modal_mass=float(modes.modal_masses[index]),
                participation_factor={axis: float(value) for axis, value, ok in
                                      zip(DIRECTIONS, modes.participation[index], keep) if ok},
                effective_mass={axis: float(value) for axis, value, ok in
                                zip(DIRECTIONS, modes.effective_mass[index], keep) if ok},
                actuator_ends=None if ends is None else tuple(ends[index]),
                contact=None if contact is None else float(contact[index]),
                number=index + 1))
        total = None
        if modes.total_mass is not None:
            total = {axis: float(value) for axis, value in zip(DIRECTIONS, modes.total_mass)
                     if np.isfinite(value) and value > 0}
        return ModalModel(modes=tuple(mode_list), direction=direction,
                          actuator_axis=actuator_axis, total_mass=total or None,
                          reference_point=tuple(modes.reference_point), ports=ports,
                          source=modes.source)

    def _port(self, rows, requested) -> dict:
        entry = {"nodes": [int(self.node_ids[row]) for row in rows]}
        if self.coordinates is not None:
            entry["coordinates"] = [self.coordinates[row].tolist() for row in rows]
        if requested is not None:
            entry["requested_points"] = [list(map(float, point)) for point in requested]
        return entry

