"""Parametric geometries of motor structures, meshed with hexahedra, as :class:`Deck` objects.

A geometry is a TOML file (``stickslip/fem/geometries/*.toml`` ship with the package) naming a
builder, its parameters (quantities with units), materials, mesh settings and the source or
assumption behind every value::

    builder = "notched_oscillator"
    description = "..."
    [parameters]
    notch_thickness = "0.2 mm"
    [materials.oscillating_mass]
    youngs_modulus = "114 GPa"
    poisson_ratio = 0.33
    density = "4430 kg/m^3"
    [mesh]
    element = "C3D20"
    refinement = 1
    [sources]
    notch_thickness = "§3.1.1: e = 200 µm"

Builders draw the section in the x-y plane as quadrilateral patches (Coons patches, so an edge may
be a curve such as a circular notch), merge the patches' nodes and extrude them along z; C3D20
elements get their mid-side nodes at the straight edges' midpoints. Each builder also names the
ports of Fig.5.9 (actuator ends d1, d2 and contact point D) and the actuation direction.

* ``notched_oscillator`` - the SPA-tribometer of §3.1.1 (Fig.3.1, Fig.3.5, Fig.5.15): an
  equivalent actuator block (the APA's actuation stiffness and mass, base fixed: screw slots),
  the oscillating mass's root, a circular notch hinge (radius r, neck e), its head and the contact
  pin on top, off the thrust axis, optionally with the preload spring's equivalent mass (§5.2) as
  a layer of fictive density on the pin. Bending the notch is a low mode (the thesis' 361-370 Hz,
  §3.1.1.4 and Table 5.4) below the actuation mode; docs/fem-convergence.md shows its mesh
  convergence.
* ``ultrasonic_shaft`` - the ultrasonic SPA of §6.2.4 (Fig.6.15, Fig.6.17, Table 6.3), an
  assumed shape (the thesis gives only the shaft's 0.32 mm thickness and 7.10 mm length): a base
  clamped at x = 0, an equivalent actuator block (the amplified actuator's stiffness and mass), a
  shell yoke, a thin shaft of thickness t and length L on the thrust axis and a head carrying the
  contact pin at its far end. The two actuation modes are the chain's in-phase (f1) and
  out-of-phase (f2) axial modes; t and L set the shaft's axial stiffness E·t·b/L and so f2/f1
  (Fig.6.17). No notch (§6.2.4, after §5.4.2). The pin is free (the thesis' assumption for
  slip-slip) or ``pinned_pin`` holds its end face along y (a slider condition).
* ``prismatic_beam`` - a block clamped at x = 0: a slender cantilever (the Euler-Bernoulli
  check), or the equivalent beam of an actuator when ``axial_stiffness`` and ``mass`` replace
  the material (E = k L / A, ρ = m / (L A)). Hexahedra or, split six to a hexahedron, tetrahedra.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path
from typing import Callable

import numpy as np

from ..inputs import read_text
from ..limits import FEM_DOFS, guard
from ..errors import ConfigError, FileFormatError, unknown_name
from ..structure.modal import ModalModel
from ..units import positive, quantity
from .deck import Deck, Material, check_deck
from .solver import frequency_analysis


@dataclass(frozen=True)
class Geometry:
    """A meshed structure with its ports; :meth:`modal_model` runs the embedded FEM on it."""

    name: str
    deck: Deck
    direction: str
    actuator_axis: str
    actuator_points: tuple[tuple[float, float, float], tuple[float, float, float]]
    contact_point: tuple[float, float, float]
    description: str = ""
    sources: dict = field(default_factory=dict)

    def modal_model(self, n_modes: int | None = None,
                    reference_point=(0.0, 0.0, 0.0)) -> ModalModel:
        """The embedded FEM's modal model of this geometry, with its ports."""
        modes = frequency_analysis(self.deck, n_modes, reference_point=reference_point)
        return modes.to_modal_model(self.direction, actuator_points=self.actuator_points,
                                    contact_point=self.contact_point,
                                    actuator_axis=self.actuator_axis)


# ---------------------------------------------------------------------- patch mesher
@dataclass(frozen=True)
class Patch:
    """Quadrilateral p00-p10-p11-p01 (counter-clockwise) of ``cells`` = (along s, along t).

    ``bottom`` / ``top`` optionally replace the edges p00→p10 / p01→p11 by curves of s in [0, 1].
    """

    corners: tuple
    cells: tuple[int, int]
    region: str
    bottom: Callable | None = None
    top: Callable | None = None

    def points(self) -> np.ndarray:
        """(cells_s + 1, cells_t + 1, 2) node coordinates by transfinite (Coons) interpolation."""
        p00, p10, p11, p01 = (np.asarray(c, dtype=float) for c in self.corners)
        s = np.linspace(0, 1, self.cells[0] + 1)
        t = np.linspace(0, 1, self.cells[1] + 1)
        bottom = self.bottom or (lambda u: p00 + np.multiply.outer(u, p10 - p00))
        top = self.top or (lambda u: p01 + np.multiply.outer(u, p11 - p01))
        S, T = s[:, None, None], t[None, :, None]
        left = p00 + T * (p01 - p00)
        right = p10 + T * (p11 - p10)
        corners = ((1 - S) * (1 - T) * p00 + S * (1 - T) * p10 + S * T * p11
                   + (1 - S) * T * p01)
        return ((1 - T) * bottom(s)[:, None, :] + T * top(s)[:, None, :]
                + (1 - S) * left + S * right - corners)


# Abaqus C3D20 mid-side nodes between these corners (0-based), in node order 9..20.
_HEX_EDGES = [(0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (5, 6), (6, 7), (7, 4),
              (0, 4), (1, 5), (2, 6), (3, 7)]
# Six tetrahedra around the diagonal 0-6 of a hexahedron; conforming across a structured mesh.
_KUHN = [(0, 1, 2, 6), (0, 2, 3, 6), (0, 3, 7, 6), (0, 7, 4, 6), (0, 4, 5, 6), (0, 5, 1, 6)]
_TET_EDGES = [(0, 1), (1, 2), (2, 0), (0, 3), (1, 3), (2, 3)]
_SNAP = 1e-9  # m: nodes of neighbouring patches closer than this are one node


def extrude(patches: list[Patch], width: float, layers: int, element: str,
            materials: dict[str, Material], source: str) -> Deck:
    """Hexahedral (or tetrahedral) deck of the patches extruded over z in [0, width].

    Each patch region becomes an element set (upper case) with the material ``materials[region]``.
    """
    # Sized before meshing: at most (2·cells + 1) nodes per direction (quadratic elements).
    nodes = sum((2 * p.cells[0] + 1) * (2 * p.cells[1] + 1) for p in patches) * (2 * layers + 1)
    guard(FEM_DOFS, 3 * nodes, f"{source}: a mesh of about {nodes:.3g} nodes")
    points, quads, regions = [], [], []
    offset = 0
    for patch in patches:
        grid = patch.points()
        ns, nt = grid.shape[:2]
        index = offset + np.arange(ns * nt).reshape(ns, nt)
        points.append(grid.reshape(-1, 2))
        for i in range(ns - 1):
            for j in range(nt - 1):
                quads.append((index[i, j], index[i + 1, j], index[i + 1, j + 1], index[i, j + 1]))
                regions.append(patch.region)
        offset += ns * nt
    points = np.vstack(points)
    _, unique, inverse = np.unique(np.round(points / _SNAP).astype(np.int64), axis=0,
                                   return_index=True, return_inverse=True)
    section = points[unique]
    quads = inverse.reshape(-1)[np.array(quads)]
    z = np.linspace(0.0, width, layers + 1)
    n2 = len(section)
    coordinates = np.column_stack([np.tile(section, (layers + 1, 1)), np.repeat(z, n2)])
    hexes = np.vstack([np.hstack([quads + k * n2, quads + (k + 1) * n2]) for k in range(layers)])
    hex_regions = np.tile(np.array(regions), layers)
    if element in ("C3D4", "C3D10"):
        cells = np.vstack([hexes[:, list(tet)] for tet in _KUHN])
        cell_regions = np.tile(hex_regions, len(_KUHN))
        cells = _positive_tetrahedra(cells, coordinates)
    elif element in ("C3D8", "C3D20"):
        cells, cell_regions = hexes, hex_regions
    else:
        raise ConfigError(f"mesh.element: expected C3D4, C3D10, C3D8 or C3D20, got {element!r}")
    if element in ("C3D10", "C3D20"):
        cells, coordinates = _add_mid_side_nodes(
            cells, coordinates, _TET_EDGES if element == "C3D10" else _HEX_EDGES)
    node_ids = np.arange(1, len(coordinates) + 1)
    element_ids = np.arange(1, len(cells) + 1)
    names = list(dict.fromkeys(regions))
    elsets = {name.upper(): element_ids[cell_regions == name] for name in names}
    return Deck(node_ids=node_ids, coordinates=coordinates, element_type=element,
                element_ids=element_ids, connectivity=cells + 1,
                materials={materials[name].name: materials[name] for name in names},
                sections=[(name.upper(), materials[name].name) for name in names], fixed=[],
                elsets=elsets, source=source)


def _positive_tetrahedra(cells: np.ndarray, coordinates: np.ndarray) -> np.ndarray:
    a, b, c, d = (coordinates[cells[:, k]] for k in range(4))
    volume = np.einsum("ij,ij->i", np.cross(b - a, c - a), d - a)
    cells = cells.copy()
    cells[volume < 0, 1], cells[volume < 0, 2] = cells[volume < 0, 2], cells[volume < 0, 1].copy()
    return cells


def _add_mid_side_nodes(cells, coordinates, edges):
    pairs = np.sort(np.stack([cells[:, [a for a, _ in edges]], cells[:, [b for _, b in edges]]],
                             axis=-1), axis=-1)
    unique, inverse = np.unique(pairs.reshape(-1, 2), axis=0, return_inverse=True)
    middle = 0.5 * (coordinates[unique[:, 0]] + coordinates[unique[:, 1]])
    mid_nodes = len(coordinates) + inverse.reshape(len(cells), len(edges))
    return np.hstack([cells, mid_nodes]), np.vstack([coordinates, middle])


def _box(x0, x1, y0, y1, nx, ny, region) -> Patch:
    return Patch(((x0, y0), (x1, y0), (x1, y1), (x0, y1)), (nx, ny), region)


def _snap(deck: Deck, point) -> tuple[float, float, float]:
    """The node of ``deck`` nearest ``point``: ports are nodes (Fig.5.9's nodal notations)."""
    row = np.argmin(np.linalg.norm(deck.coordinates - np.asarray(point, dtype=float), axis=1))
    return tuple(float(v) for v in deck.coordinates[row])


def _nodes_where(deck: Deck, mask) -> np.ndarray:
    return deck.node_ids[mask(deck.coordinates)]


# ---------------------------------------------------------------------- builders
NOTCHED_OSCILLATOR = {  # parameter: SI unit
    "actuator_length": "m", "actuator_height": "m", "actuator_stiffness": "N/m",
    "actuator_mass": "kg", "actuator_poisson_ratio": "", "root_length": "m", "notch_radius": "m",
    "notch_thickness": "m", "head_length": "m", "head_height": "m", "pin_length": "m",
    "pin_height": "m", "preload_mass": "kg", "preload_thickness": "m",
    "width": "m", "guided_pin": "",
}


def notched_oscillator(parameters: dict, materials: dict[str, Material], mesh: dict,
                       name: str) -> Geometry:
    """Actuator block + oscillating mass on a circular notch, along x (see the module docstring).

    Element sets ACTUATOR, ROOT, NOTCH, HEAD (root, notch and head share the oscillating mass's
    material) and, with ``preload_mass``, PRELOAD: a ``preload_thickness`` (default 0.5 mm) layer
    on the pin, the oscillating mass's stiffness with the density that makes it weigh
    ``preload_mass``. The root is as high as the notch blank, H = e + 2r (full semicircular
    grooves); the head rises to ``head_height`` on the +y side, so its centre of mass is off the
    thrust axis, and the pin sits at its far end on the +y face, where the contact force acts
    along x.
    """
    p = parameters
    refinement = int(mesh.get("refinement", 1))
    if refinement < 1:
        raise ConfigError(f"{name}: mesh.refinement must be >= 1, got {refinement}")
    e, r, b = p["notch_thickness"], p["notch_radius"], p["width"]
    H = e + 2 * r
    La, Ha = p["actuator_length"], p["actuator_height"]
    if Ha < H:
        raise ConfigError(f"{name}: actuator_height {Ha:g} m is below the notch blank e + 2r = "
                          f"{H:g} m")
    # Equivalent isotropic block with the actuator's actuation stiffness and mass.
    actuator = Material("ACTUATOR", p["actuator_stiffness"] * La / (Ha * b),
                        p["actuator_poisson_ratio"], p["actuator_mass"] / (La * Ha * b))
    oscillating = materials["OSCILLATING_MASS"]
    x_root, x_notch = La + p["root_length"], La + p["root_length"] + 2 * r
    x_pin = x_notch + p["head_length"]
    x_end = x_pin + p["pin_length"]
    centre = x_root + r
    # Cells across H (hence across the neck) and along the notch: the neck's bending converges
    # from 501 Hz (2 across, 8 along graded to the neck) to 392 Hz; 4 across and 32 uniform
    # along are within 1.5 % of it (docs/fem-convergence.md).
    ny = 4 * refinement
    size = H / ny  # target cell size along x away from the neck

    def cells(length):
        return max(1, int(round(length / size)))

    def groove(sign):
        def edge(s):
            x = x_root + 2 * r * s
            y = e / 2 + r - np.sqrt(np.maximum(r**2 - (x - centre) ** 2, 0.0))
            return np.column_stack([x, sign * y])
        return edge

    patches = [_box(0, La, -H / 2, H / 2, cells(La), ny, "actuator")]
    band = (Ha - H) / 2
    if band > 0:
        bands = max(1, int(round(band / size)))
        patches += [_box(0, La, -Ha / 2, -H / 2, cells(La), bands, "actuator"),
                    _box(0, La, H / 2, Ha / 2, cells(La), bands, "actuator")]
    head_top = -H / 2 + p["head_height"]
    if head_top < H / 2:
        raise ConfigError(f"{name}: head_height {p['head_height']:g} m is below the notch blank "
                          f"e + 2r = {H:g} m")
    top = head_top + p["pin_height"]
    patches += [
        _box(La, x_root, -H / 2, H / 2, cells(p["root_length"]), ny, "root"),
        Patch(((x_root, -H / 2), (x_notch, -H / 2), (x_notch, H / 2), (x_root, H / 2)),
              (32 * refinement, ny), "notch", bottom=groove(-1), top=groove(1)),
    ]
    # Head and pin-carrying end, each with the band above the notch blank (the offset mass).
    upper = max(1, int(round((head_top - H / 2) / size)))
    for x0, x1 in ((x_notch, x_pin), (x_pin, x_end)):
        patches.append(_box(x0, x1, -H / 2, H / 2, cells(x1 - x0), ny, "head"))
        if head_top > H / 2:
            patches.append(_box(x0, x1, H / 2, head_top, cells(x1 - x0), upper, "head"))
    patches.append(_box(x_pin, x_end, head_top, top, cells(p["pin_length"]),
                        max(1, int(round(p["pin_height"] / size))), "head"))
    materials_of = {"actuator": actuator, "root": oscillating, "notch": oscillating,
                    "head": oscillating}
    if "preload_mass" in p:
        # §5.2: the preload spring rides on the OM as 1/3 of its mass (Thomson and Dahleh), here
        # a layer of fictive density on the pin, the OM's material otherwise.
        thickness = p.get("preload_thickness", 0.5e-3)
        density = p["preload_mass"] / (thickness * p["pin_length"] * b)
        materials_of["preload"] = replace(oscillating, name="PRELOAD", density=density)
        patches.append(_box(x_pin, x_end, top, top + thickness, cells(p["pin_length"]), 1,
                            "preload"))
        top += thickness
    # Fig.5.15: plane contact on the pin, which slides along x and z but not along y.
    guide = ("PIN_TOP", lambda X: np.abs(X[:, 1] - top) < _FACE) if p["guided_pin"] else None
    return _clamped_along_x(patches, b, mesh, refinement, materials_of, name, La,
                            ((x_pin + x_end) / 2, top, b / 2), guide)


_FACE = 1e-9  # [m] nodes this close to a plane lie on it


def _clamped_along_x(patches, width, mesh, refinement, materials_of, name, actuator_length,
                     contact, guide=None) -> Geometry:
    """Extrude the section, clamp its x = 0 face (screw slots: full boundary conditions,
    Fig.5.9, 5.15), hold the node set ``guide`` = (name, mask) along y if given, and name the
    ports: actuator ends d1 at x = ``actuator_length`` and d2 at x = 0 on the axis, contact at
    the node nearest ``contact``."""
    layers = max(1, int(mesh.get("layers", 2)) * refinement)
    deck = extrude(patches, width, layers, mesh.get("element", "C3D20"), materials_of, name)
    deck.nsets["BASE"] = _nodes_where(deck, lambda X: np.abs(X[:, 0]) < _FACE)
    deck.fixed.append(("BASE", 1, 3))
    if guide is not None:
        deck.nsets[guide[0]] = _nodes_where(deck, guide[1])
        deck.fixed.append((guide[0], 2, 2))
    check_deck(deck)
    return Geometry(
        name=name, deck=deck, direction="x", actuator_axis="x",
        actuator_points=(_snap(deck, (actuator_length, 0.0, width / 2)),
                         _snap(deck, (0.0, 0.0, width / 2))),
        contact_point=_snap(deck, contact))


PRISMATIC_BEAM = {"length": "m", "height": "m", "width": "m", "axial_stiffness": "N/m",
                  "mass": "kg", "poisson_ratio": ""}


def prismatic_beam(parameters: dict, materials: dict[str, Material], mesh: dict,
                   name: str) -> Geometry:
    """Block [0, L] × [−h/2, h/2] × [0, w] clamped at x = 0; ports at the nodes nearest the end
    faces' centres (actuator ends d1 at x = L, d2 at x = 0; contact at x = L)."""
    p = parameters
    L, h, w = p["length"], p["height"], p["width"]
    if "axial_stiffness" in p:
        material = Material("BEAM", p["axial_stiffness"] * L / (h * w), p["poisson_ratio"],
                            p["mass"] / (L * h * w))
    else:
        material = materials["BEAM"]
    divisions = mesh.get("divisions", (10, 1, 1))
    if not isinstance(divisions, (list, tuple)) or len(divisions) != 3 or not all(
            isinstance(d, int) and not isinstance(d, bool) for d in divisions) \
            or min(divisions) < 1:
        raise ConfigError(f"{name}: mesh.divisions must be three integers >= 1, got {divisions}")
    nx, ny, nz = (int(d) for d in divisions)
    patch = Patch(((0, -h / 2), (L, -h / 2), (L, h / 2), (0, h / 2)), (nx, ny), "beam")
    deck = extrude([patch], w, nz, mesh.get("element", "C3D20"), {"beam": material}, name)
    deck.nsets["BASE"] = _nodes_where(deck, lambda X: np.abs(X[:, 0]) < 1e-9)
    deck.fixed.append(("BASE", 1, 3))
    check_deck(deck)
    return Geometry(name=name, deck=deck, direction="x", actuator_axis="x",
                    actuator_points=(_snap(deck, (L, 0.0, w / 2)), _snap(deck, (0.0, 0.0, w / 2))),
                    contact_point=_snap(deck, (L, 0.0, w / 2)))


ULTRASONIC_SHAFT = {  # parameter: SI unit
    "actuator_length": "m", "actuator_stiffness": "N/m", "actuator_mass": "kg",
    "actuator_poisson_ratio": "", "height": "m", "yoke_length": "m", "shaft_thickness": "m",
    "shaft_length": "m", "head_length": "m", "head_height": "m", "width": "m", "pinned_pin": "",
}


def ultrasonic_shaft(parameters: dict, materials: dict[str, Material], mesh: dict,
                     name: str) -> Geometry:
    """Base | actuator block | yoke | shaft | head along x (see the module docstring).

    Element sets ACTUATOR, YOKE, SHAFT and HEAD (yoke, shaft and head share the SHELL material).
    Actuator block and yoke are ``height`` high; the shaft is a ``shaft_thickness`` band on the
    thrust axis (y = 0) and the head ``head_height`` high. The ports: actuator ends d1 (x = La)
    and d2 (x = 0) on the axis, the contact point D at the head's end-face centre, on the axis, so
    the shaft's bending modes (along y) do not move it along x.
    """
    p = parameters
    refinement = int(mesh.get("refinement", 1))
    if refinement < 1:
        raise ConfigError(f"{name}: mesh.refinement must be >= 1, got {refinement}")
    t, L, b, H = p["shaft_thickness"], p["shaft_length"], p["width"], p["height"]
    La, Ly, Lh, Hh = p["actuator_length"], p["yoke_length"], p["head_length"], p["head_height"]
    for label, value in (("height", H), ("head_height", Hh)):
        if value <= t:
            raise ConfigError(f"{name}: {label} {value:g} m must exceed shaft_thickness {t:g} m")
    actuator = Material("ACTUATOR", p["actuator_stiffness"] * La / (H * b),
                        p["actuator_poisson_ratio"], p["actuator_mass"] / (La * H * b))
    shell = materials["SHELL"]
    ny = 2 * refinement  # cells across the shaft band (all blocks share the band)
    size = H / (4 * refinement)  # target cell size away from the shaft band

    def cells(length):
        return max(1, int(round(length / size)))

    def block(x0, x1, half_height, region, nx):
        outer = max(1, int(round((half_height - t / 2) / size)))
        return [_box(x0, x1, -half_height, -t / 2, nx, outer, region),
                _box(x0, x1, -t / 2, t / 2, nx, ny, region),
                _box(x0, x1, t / 2, half_height, nx, outer, region)]

    x_yoke, x_shaft = La, La + Ly
    x_head = x_shaft + L
    x_end = x_head + Lh
    patches = (block(0.0, La, H / 2, "actuator", cells(La))
               + block(x_yoke, x_shaft, H / 2, "yoke", cells(Ly))
               + [_box(x_shaft, x_head, -t / 2, t / 2, max(8 * refinement, cells(L)), ny,
                       "shaft")]
               + block(x_head, x_end, Hh / 2, "head", cells(Lh)))
    materials_of = {"actuator": actuator, "yoke": shell, "shaft": shell, "head": shell}
    # The pin held along y by the moving mass's guide: a slider condition on its end face.
    guide = ("PIN", lambda X: np.abs(X[:, 0] - x_end) < _FACE) if p.get("pinned_pin") else None
    return _clamped_along_x(patches, b, mesh, refinement, materials_of, name, La,
                            (x_end, 0.0, b / 2), guide)

BUILDERS = {"notched_oscillator": (notched_oscillator, NOTCHED_OSCILLATOR),
            "prismatic_beam": (prismatic_beam, PRISMATIC_BEAM),
            "ultrasonic_shaft": (ultrasonic_shaft, ULTRASONIC_SHAFT)}


# ---------------------------------------------------------------------- TOML files
def known_geometries() -> list[str]:
    """Names of the shipped geometries, sorted."""
    folder = resources.files("stickslip.fem") / "geometries"
    return sorted(entry.name[:-5] for entry in folder.iterdir() if entry.name.endswith(".toml"))


def geometry_from_dict(data: dict, name: str, overrides: dict | None = None) -> Geometry:
    """Build a geometry from its TOML table (``overrides`` replace parameters or mesh settings)."""
    builder_name = data.get("builder")
    if builder_name not in BUILDERS:
        raise unknown_name(f"{name}: geometry builder", str(builder_name), BUILDERS)
    builder, units = BUILDERS[builder_name]
    raw = dict(data.get("parameters", {}))
    mesh = dict(data.get("mesh", {}))
    for key, value in (overrides or {}).items():
        (mesh if key in ("element", "refinement", "layers", "divisions") else raw)[key] = value
    parameters = {}
    for key, value in raw.items():
        if key not in units:
            raise unknown_name(f"{name}: {builder_name} parameter", key, units)
        if isinstance(value, bool):
            parameters[key] = value
        elif units[key]:
            parameters[key] = positive(quantity(value, units[key], f"{name}: {key}"),
                                       f"{name}: {key}")
        else:
            parameters[key] = quantity(value, "dimensionless", f"{name}: {key}")
    materials = {}
    for key, table in data.get("materials", {}).items():
        label = f"{name}: materials.{key}"
        try:
            materials[key.upper()] = Material(
                key.upper(),
                positive(quantity(table["youngs_modulus"], "Pa", f"{label}.youngs_modulus"),
                         f"{label}.youngs_modulus"),
                quantity(table["poisson_ratio"], "dimensionless", f"{label}.poisson_ratio"),
                positive(quantity(table["density"], "kg/m**3", f"{label}.density"),
                         f"{label}.density"))
        except KeyError as missing:
            raise ConfigError(f"{label}: missing {missing.args[0]}") from None
    try:
        geometry = builder(parameters, materials, mesh, name)
    except KeyError as missing:
        raise ConfigError(f"{name}: {builder_name} needs {missing.args[0].lower()!r}") from None
    return replace(geometry, description=data.get("description", ""),
                   sources=dict(data.get("sources", {})))


def load_geometry(name_or_path, overrides: dict | None = None) -> Geometry:
    """A shipped geometry by name (see :func:`known_geometries`) or a TOML file by path."""
    text = str(name_or_path)
    if text in known_geometries():
        source = resources.files("stickslip.fem") / "geometries" / f"{text}.toml"
        name = text
    elif text.endswith(".toml") or Path(text).exists():
        source, name = Path(text), Path(text).stem
        if not source.exists():
            raise FileFormatError(f"{source}: no such file")
    else:
        raise unknown_name("geometry", text, known_geometries())
    try:
        data = tomllib.loads(read_text(source, "a geometry TOML file")
                             if isinstance(source, Path) else source.read_text())
    except tomllib.TOMLDecodeError as error:
        raise FileFormatError(f"{source}: not a geometry TOML file ({error})") from None
    return geometry_from_dict(data, name, overrides)
