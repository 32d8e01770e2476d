"""Embedded modal FEM: linear-elastic 3-D frequency analysis of a :class:`~stickslip.fem.deck.Deck`.

Solves K φ = ω² M φ (Eq.5.1 without damping or load) with scikit-fem: isotropic linear
elasticity, consistent mass, fixed degrees of freedom removed. The modes are mass-normalised
(φᵀMφ = 1); the participation factors are Γ = φᵀ M r for the rigid-body fields r of a unit
translation along x, y, z and a unit rotation e × (X − P) about the reference point P, and the
effective masses Γ² (§5.1.2.1). Over the unconstrained degrees of freedom Σ φφᵀ = M⁻¹, so the
effective masses of a full set of modes add up to rᵀ M r, the mass (inertia) of the unconstrained
nodes, reported as ``total_mass`` - the same accounting as CalculiX and Abaqus.

Elements: C3D4 → ElementTetP1, C3D10 → ElementTetP2, C3D8 → ElementHex1, C3D20 → ElementHexS2,
integrated exactly on straight-sided elements (27 points on hexahedra, as CalculiX does on C3D20).
CalculiX integrates the tetrahedra's mass with fewer points (one on C3D4, four on C3D10: the embedded
FEM reproduces its frequencies to 1e-7 with those rules); on a coarse 12 x 3 x 2 mm beam the exact
mass moves the first eight frequencies by up to 0.11 % (C3D10) and 5 % (C3D4), a difference that
vanishes as the mesh is refined.
The deck's corner nodes become the mesh vertices (Abaqus hexahedron ordering is permuted to
scikit-fem's) and its mid-side nodes the edge degrees of freedom; a mid-side node off its edge's
midpoint (a curved element) is refused.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg
import scipy.sparse.linalg

from ..limits import FEM_DOFS, guard
from ..errors import ConfigError
from .deck import Deck
from .modeset import ModeSet

# Abaqus corner i of a hexahedron sits at the scikit-fem reference vertex HEX_PERMUTATION.index(i).
HEX_PERMUTATION = [0, 4, 3, 1, 7, 5, 2, 6]
# Corner pairs (0-based) of the Abaqus mid-side nodes, in their order after the corners.
MID_SIDE = {
    "C3D10": [(0, 1), (1, 2), (2, 0), (0, 3), (1, 3), (2, 3)],
    "C3D20": [(0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (5, 6), (6, 7), (7, 4),
              (0, 4), (1, 5), (2, 6), (3, 7)],
}
CORNERS = {"C3D4": 4, "C3D10": 4, "C3D8": 8, "C3D20": 8}
# Exact integration orders on straight-sided elements: stiffness and mass.
_INTORDER = {"C3D4": 2, "C3D10": 4, "C3D8": 2, "C3D20": 4}
_SHIFT = -(2 * np.pi * 1.0) ** 2  # rad²/s², below every mode (also rigid-body ones)
_MIDPOINT_TOLERANCE = 1e-6
_ROUND_OFF = 1e-8  # negative eigenvalues smaller than this fraction of the largest: round-off


class _Discretisation:
    """scikit-fem mesh and basis of a deck, with the degrees of freedom of every deck node."""

    def __init__(self, deck: Deck):
        import skfem

        self.deck = deck
        kind = deck.element_type
        corners = deck.connectivity[:, :CORNERS[kind]]
        vertex_ids, vertex_of = np.unique(corners, return_inverse=True)
        vertex_of = vertex_of.reshape(corners.shape)
        points = np.ascontiguousarray(deck.coordinates[deck.node_positions(vertex_ids)].T)
        if kind in ("C3D8", "C3D20"):
            mesh = skfem.MeshHex1(points, vertex_of[:, HEX_PERMUTATION].T.copy())
            element = skfem.ElementHex1() if kind == "C3D8" else skfem.ElementHexS2()
        else:
            mesh = skfem.MeshTet1(points, vertex_of.T.copy())
            element = skfem.ElementTetP1() if kind == "C3D4" else skfem.ElementTetP2()
        self.element = skfem.ElementVector(element)
        self.mesh = mesh
        self.basis = skfem.Basis(mesh, self.element, intorder=_INTORDER[kind])
        # Degrees of freedom (x, y, z) of every deck node; -1 for nodes no element uses.
        dofs = np.full((len(deck.node_ids), 3), -1, dtype=np.int64)
        dofs[deck.node_positions(vertex_ids)] = self.basis.nodal_dofs.T
        if kind in MID_SIDE:
            self._map_mid_side(dofs, vertex_of)
        self.node_dofs = dofs

    def _map_mid_side(self, dofs: np.ndarray, vertex_of: np.ndarray) -> None:
        deck = self.deck
        edges = np.sort(self.mesh.edges, axis=0)
        edge_index = {(int(a), int(b)): k for k, (a, b) in enumerate(edges.T)}
        pairs = np.array(MID_SIDE[deck.element_type])
        first = np.sort(np.stack([vertex_of[:, pairs[:, 0]], vertex_of[:, pairs[:, 1]]]), axis=0)
        mid_ids = deck.connectivity[:, CORNERS[deck.element_type]:]
        rows = deck.node_positions(mid_ids.ravel()).reshape(mid_ids.shape)
        points = self.mesh.p
        for element in range(len(deck.element_ids)):
            for local in range(len(pairs)):
                a, b = first[0, element, local], first[1, element, local]
                edge = edge_index[(int(a), int(b))]
                row = rows[element, local]
                midpoint = 0.5 * (points[:, a] + points[:, b])
                length = np.linalg.norm(points[:, a] - points[:, b])
                if np.linalg.norm(deck.coordinates[row] - midpoint) > _MIDPOINT_TOLERANCE * length:
                    raise ConfigError(
                        f"{deck.source}: node {deck.node_ids[row]} of element "
                        f"{deck.element_ids[element]} is not at its edge's midpoint "
                        "(curved quadratic elements are not supported)")
                dofs[row] = self.basis.edge_dofs[:, edge]

    def matrices(self):
        """Stiffness and mass matrices, section by section."""
        import skfem
        from skfem.helpers import dot
        from skfem.models.elasticity import lame_parameters, linear_elasticity

        @skfem.BilinearForm
        def unit_mass(u, v, _):
            return dot(u, v)

        deck = self.deck
        stiffness = mass = 0
        for elset, material_name in deck.sections:
            material = deck.materials[material_name]
            basis = self.basis.with_elements(deck.element_positions(elset))
            lame = lame_parameters(material.youngs_modulus, material.poisson_ratio)
            stiffness = stiffness + skfem.asm(linear_elasticity(*lame), basis)
            mass = mass + material.density * skfem.asm(unit_mass, basis)
        return stiffness.tocsr(), mass.tocsr()

    def fixed_dofs(self) -> np.ndarray:
        deck = self.deck
        fixed = []
        for target, first, last in deck.fixed:
            rows = deck.node_positions(deck.node_set(target))
            fixed.append(self.node_dofs[rows, first - 1:last].ravel())
        fixed = np.unique(np.concatenate(fixed)) if fixed else np.array([], dtype=np.int64)
        return fixed[fixed >= 0]

    def rigid_body_fields(self, reference_point) -> np.ndarray:
        """(dofs, 6): unit translations x, y, z and unit rotations about ``reference_point``."""
        component = np.empty(self.basis.N, dtype=np.int64)
        for axis in range(3):
            component[self.basis.nodal_dofs[axis]] = axis
            if self.basis.edge_dofs.size:
                component[self.basis.edge_dofs[axis]] = axis
        return rigid_body_fields(self.basis.doflocs.T, component, reference_point)


def rigid_body_fields(locations, component: np.ndarray, reference_point) -> np.ndarray:
    """(dofs, 6) rigid-body fields r at degrees of freedom of the given ``component`` (0, 1, 2).

    Unit translations along x, y, z, then unit rotations e × (X − P) about the reference point P;
    the rotations are NaN when the ``locations`` (dofs, 3) are unknown (None).
    """
    size = len(component)
    fields = np.zeros((size, 6))
    fields[np.arange(size), component] = 1.0
    if locations is None:
        fields[:, 3:] = np.nan
        return fields
    arm = np.asarray(locations, dtype=float) - np.asarray(reference_point, dtype=float)
    for axis, unit in enumerate(np.eye(3)):
        fields[:, 3 + axis] = np.cross(unit, arm)[np.arange(size), component]
    return fields


def lowest_modes(stiffness, mass, n_modes: int, dense: bool = False):
    """Lowest eigenpairs of K φ = λ M φ, M-orthonormal, each with a reproducible sign.

    Dense (LAPACK) when asked or when nearly every mode is wanted, else shift-invert Lanczos just
    below zero, which also converges on rigid-body modes.
    """
    size = stiffness.shape[0]
    if n_modes > size:
        raise ConfigError(f"{n_modes} modes asked, the model has {size} free degrees of freedom")
    if dense or n_modes >= size - 1:
        eigenvalues, vectors = scipy.linalg.eigh(stiffness.toarray(), mass.toarray(),
                                                 subset_by_index=[0, n_modes - 1])
    else:
        # A fixed starting vector makes the Lanczos iteration, hence the result, reproducible.
        start = np.random.default_rng(1).standard_normal(size)
        eigenvalues, vectors = scipy.sparse.linalg.eigsh(stiffness.tocsc(), k=n_modes,
                                                         M=mass.tocsc(), sigma=_SHIFT, which="LM",
                                                         v0=start)
        order = np.argsort(eigenvalues)
        eigenvalues, vectors = eigenvalues[order], vectors[:, order]
    # The sign of an eigenvector is arbitrary: fix it by its projection on a fixed random vector
    # (the largest component is no rule for symmetric shapes, whose extremes tie).
    probe = np.random.default_rng(0).standard_normal(size)
    return eigenvalues, vectors * np.where(probe @ vectors < 0, -1.0, 1.0)


def frequencies_from_eigenvalues(eigenvalues: np.ndarray, source) -> np.ndarray:
    """Frequencies √λ/2π [Hz]. Rigid-body modes come out as round-off (λ ≈ ±1e-12 of the
    spectrum): kept as tiny frequencies; a clearly negative eigenvalue is an unstable structure."""
    eigenvalues = np.asarray(eigenvalues, dtype=float)
    negative = eigenvalues < -_ROUND_OFF * np.abs(eigenvalues).max()
    if negative.any():
        mode = int(np.flatnonzero(negative)[0]) + 1
        raise ConfigError(f"{source}: mode {mode} has a negative eigenvalue "
                          f"{eigenvalues[mode - 1]:.6g} (the structure is unstable)")
    return np.sqrt(np.maximum(eigenvalues, 0.0)) / (2 * np.pi)


def frequency_analysis(deck: Deck, n_modes: int | None = None, *, reference_point=(0.0, 0.0, 0.0),
                       dense: bool = False) -> ModeSet:
    """The lowest ``n_modes`` (default: the deck's ``*FREQUENCY``, else 10) modes of ``deck``.

    ``dense=True`` (or asking for every mode) uses a dense generalised eigensolver; otherwise
    shift-invert Lanczos (scipy ``eigsh``) below the lowest mode.
    """
    n_modes = n_modes or deck.n_modes or 10
    if isinstance(n_modes, bool) or not isinstance(n_modes, (int, np.integer)):
        raise ConfigError(f"number of modes: must be an integer, got {n_modes!r}")
    if n_modes < 1:
        raise ConfigError(f"number of modes: must be >= 1, got {n_modes}")
    guard(FEM_DOFS, 3 * len(deck.node_ids), f"{deck.source}: {len(deck.node_ids)} nodes")
    try:
        discretisation = _Discretisation(deck)
        stiffness, mass = discretisation.matrices()
    except Exception as error:  # scikit-fem raises a bare Exception for a degenerate element
        if "Jacobian" not in str(error):
            raise
        raise ConfigError(f"{deck.source}: an element is degenerate ({error}); check the node "
                          "coordinates and the element connectivity") from None
    free = np.setdiff1d(np.arange(stiffness.shape[0]), discretisation.fixed_dofs())
    if free.size == 0:
        raise ConfigError(f"{deck.source}: every degree of freedom is fixed")
    K = stiffness[free][:, free]
    M = mass[free][:, free]
    try:
        eigenvalues, vectors = lowest_modes(K, M, n_modes, dense)
    except (RuntimeError, np.linalg.LinAlgError) as error:  # ArpackError, a singular factor
        raise ConfigError(f"{deck.source}: the eigenvalue solution failed ({error}); the mesh may "
                          "be unconstrained, degenerate or have massless nodes") from None
    if not np.all(np.isfinite(eigenvalues)):
        raise ConfigError(f"{deck.source}: non-finite eigenvalues (degenerate mesh or material)")
    fields = discretisation.rigid_body_fields(reference_point)[free]
    participation = vectors.T @ (M @ fields)  # Γ = φᵀ M r, mass-normalised φ
    full = np.zeros((stiffness.shape[0], n_modes))
    full[free] = vectors
    dofs = discretisation.node_dofs
    shapes = np.where(dofs[None, :, :] >= 0, full[np.maximum(dofs, 0)].transpose(2, 0, 1), 0.0)
    return ModeSet(
        frequencies=frequencies_from_eigenvalues(eigenvalues, deck.source),
        participation=participation,
        effective_mass=participation**2,
        modal_masses=np.ones(n_modes),
        reference_point=np.asarray(reference_point, dtype=float),
        total_mass=np.einsum("ij,ij->j", fields, M @ fields),
        node_ids=deck.node_ids.copy(),
        coordinates=deck.coordinates.copy(),
        shapes=shapes,
        source=deck.source,
    )
