"""The reductor: everything a reduced model was made from, kept apart from the model itself.

After pyMOR's reductors (``rom = reductor.reduce()``, ``u = reductor.reconstruct(u_rom)``): a
:class:`~brakefe.rom.model.ReducedModel` is only its affine operator, labels and nominal values --
small, self-contained, what sweeps, symmetry blocks and worker processes get and what
``reduced_model.npz`` holds. A :class:`Reduction` pairs it with the data of the reduction:

- ``contact``: the radial displacement of drum and lining at the contact centroids per reduced
  coordinate (:class:`ContactModes`), from which the shoe phase of every mode is read (mode
  compatibility, paper section 3.1);
- ``reconstruction``: how a reduced vector maps back to displacement fields on the FE meshes
  (component modes placed at the shoe angles, :class:`Reconstruction`, or the whole brake's
  coupled modes, :class:`brakefe.rom.whole_brake.CoupledReconstruction`).

:func:`reduce_components` is the reductor of the paper's basis (component modes coupled through
the lining springs); :func:`brakefe.rom.whole_brake.reference_model` that of the whole brake.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from brakefe.affine import AffineOperator, Term, case_values
from brakefe.fe.components import COMPONENTS
from brakefe.fe.modal import ComponentModes
from brakefe.fe.store import get_modes
from brakefe.fom.contact import ContactGrid, contact_grid, phase_correlation
from brakefe.fom.coupling import lining_matrices
from brakefe.fom.spring_rows import coupling_operators, rotation_z
from brakefe.params import Case
from brakefe.rom.damping import DampingBasis, damping_terms
from brakefe.rom.model import ReducedModel, lining_terms, support_terms

__all__ = [
    "Fields",
    "ContactModes",
    "Reconstruction",
    "Reduction",
    "reduce_components",
    "component_reduction",
    "combine",
    "placed_fields",
]

#: Displacement fields by part (``drum``, ``shoe1``, ...): (nodes (n, 3) [m] in the drum frame,
#: displacement (n, 3), complex).
Fields = dict[str, tuple[np.ndarray, np.ndarray]]


class Reconstructs(Protocol):
    """Maps a reduced vector to displacement fields on the FE meshes."""

    def fields(self, r: np.ndarray) -> Fields: ...


@dataclass(frozen=True, eq=False)
class ContactModes:
    """Radial modal displacements at the contact centroids, per generalised coordinate.

    Attributes
    ----------
    grid
        The contact elements.
    drum_radial, shoe_radial
        Shape (M, N): radial displacement of the drum surface and of the lining surface at each
        centroid per unit q_j (outward positive).
    """

    grid: ContactGrid
    drum_radial: np.ndarray
    shoe_radial: np.ndarray

    def restricted(self, index) -> "ContactModes":
        """The columns of the coordinates ``index`` (a selection or slice)."""
        return ContactModes(self.grid, self.drum_radial[:, index], self.shoe_radial[:, index])


@dataclass(frozen=True, eq=False)
class Reconstruction:
    """Component-mode coordinates back on the FE meshes (drum, then each shoe's modes)."""

    drum: ComponentModes
    shoe: ComponentModes
    shoe_angles: tuple[float, ...]
    shoe_z: float

    def fields(self, r: np.ndarray) -> Fields:
        """Physical displacement fields of a reduced (complex) vector ``r`` (:data:`Fields`)."""
        r = np.asarray(r)
        nd, ns = self.drum.n_modes, self.shoe.n_modes
        shoes = [combine(self.shoe.shapes, r[nd + i * ns: nd + (i + 1) * ns])
                 for i in range(len(self.shoe_angles))]
        return placed_fields(self.drum.mesh.nodes, combine(self.drum.shapes, r[:nd]),
                             self.shoe.mesh.nodes, shoes, self.shoe_angles, self.shoe_z)


@dataclass(frozen=True, eq=False)
class Reduction:
    """A reduced model with the data of its reduction.

    Attributes
    ----------
    model
        The reduced model (light: operator, labels, nominal values).
    contact
        Radial shapes of its coordinates at the contact centroids.
    reconstruction
        Maps its vectors to the FE meshes; None for a sub-basis (nested check) that is never drawn.
    """

    model: ReducedModel
    contact: ContactModes
    reconstruction: Reconstructs | None = None

    def __post_init__(self) -> None:
        if self.contact.drum_radial.shape[1] != self.model.n:
            raise ValueError(f"contact data for {self.contact.drum_radial.shape[1]} coordinates, "
                             f"the model has {self.model.n}")

    def fields(self, r: np.ndarray) -> Fields:
        """Displacement fields on the FE meshes of the reduced vector ``r`` (:data:`Fields`)."""
        if self.reconstruction is None:
            raise ValueError("this reduction keeps no reconstruction (a sub-basis)")
        return self.reconstruction.fields(r)

    def phases(self, vectors: np.ndarray, threshold: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
        """Shoe phase (+1 in phase, -1 anti-phase, 0 mixed) and correlation of each mode in
        ``vectors`` (N x n, real or complex), by :func:`brakefe.fom.contact.phase_correlation` (the
        rule of :mod:`brakefe.analysis.compatibility`)."""
        c = self.contact
        return phase_correlation(c.drum_radial, c.shoe_radial, c.grid.shoe, np.asarray(vectors), threshold)

    def restricted(self, index) -> "Reduction":
        """The reduction on the coordinates ``index`` (a selection or slice), without
        reconstruction."""
        return Reduction(self.model.restricted(index), self.contact.restricted(index))


def combine(shapes: np.ndarray, q: np.ndarray) -> np.ndarray:
    """shapes @ q as (n_nodes, 3) for real shapes (n_dofs, n) and a complex q: one real product
    in the shapes' own precision (no complex or float64 copy of the shapes: 6x and, for the
    float32 coupled modes, 40x faster)."""
    q = np.asarray(q)
    both = shapes @ np.column_stack([q.real, q.imag]).astype(shapes.dtype, copy=False)
    return (both[:, 0] + 1j * both[:, 1]).reshape(-1, 3)


def placed_fields(drum_nodes: np.ndarray, drum_u: np.ndarray, shoe_nodes: np.ndarray,
                  shoe_us: list[np.ndarray], shoe_angles: tuple[float, ...], shoe_z: float) -> Fields:
    """Drum and shoe displacement fields in the drum frame: each shoe (nodes and field in its own
    frame) turned to its angle [rad] and lifted to the lining mid-plane ``shoe_z`` [m]."""
    out = {"drum": (drum_nodes, drum_u)}
    for i, (angle, u) in enumerate(zip(shoe_angles, shoe_us)):
        rot = rotation_z(angle)
        out[f"shoe{i + 1}"] = (shoe_nodes @ rot.T + [0.0, 0.0, shoe_z], u @ rot.T)
    return out


def reduce_components(case: Case, drum: ComponentModes, shoe: ComponentModes,
                      grid: ContactGrid | None = None) -> Reduction:
    """The paper's reduction: couple the drum and the shoes of ``case`` through the lining springs
    and supports on their component modes.

    Parameters
    ----------
    case
        Contact grid, lining, placement, supports and the nominal k, k_h.
    drum, shoe
        Component modes (the shoe in its own frame; every shoe uses the same modes, placed
        rigidly at its angle), with their residual-flexibility vectors if any.
    grid
        Contact elements (default: the case's uniform grid). Non-uniform linings (pressure-
        dependent modulus, chamfers, slots with zero modulus) are grids with other ``modulus``
        and ``thickness`` arrays, e.g. ``dataclasses.replace(contact_grid(case), modulus=...)``.
    """
    grid = contact_grid(case) if grid is None else grid
    drum, shoe = drum.augmented(), shoe.augmented()  # residual vectors act as further modes
    gaps, supports = coupling_operators(case, grid, drum.mesh, shoe.mesh).project(drum.shapes, shoe.shapes)
    drum_radial = np.zeros_like(gaps.radial)
    drum_radial[:, :drum.n_modes] = gaps.radial[:, :drum.n_modes]
    a1, b1 = lining_matrices(gaps, case.placement.rotation)
    n_shoes = len(case.placement.shoe_angles_deg)
    omega2 = np.concatenate([drum.omega2] + [shoe.omega2] * n_shoes)
    labels = [("drum", i + 1) for i in range(drum.n_modes)]
    for s in range(n_shoes):
        labels += [(f"shoe{s + 1}", i + 1) for i in range(shoe.n_modes)]
    terms = (Term("modal", np.diag(omega2)), *lining_terms(a1, b1), *support_terms(supports))
    damping = damping_terms(case, DampingBasis.of_component_modes(drum.omega2, shoe.omega2, n_shoes, gaps,
                                                                  grid.area))
    model = ReducedModel(AffineOperator(terms), tuple(labels), case_values(case),
                         damping=AffineOperator(damping) if damping else None)
    return Reduction(
        model, ContactModes(grid, drum_radial, drum_radial - gaps.radial),
        Reconstruction(drum, shoe, tuple(np.radians(case.placement.shoe_angles_deg)),
                       case.drum.ring_width / 2 + case.placement.axial_offset),
    )


def component_reduction(
    case: Case,
    *,
    directory: str | os.PathLike[str] | None = None,
) -> Reduction:
    """:func:`reduce_components` on the (cached) component modes of ``case``
    (:func:`brakefe.fe.store.get_modes`, cache folder ``directory``)."""
    drum, shoe = (get_modes(case, c, directory=directory) for c in COMPONENTS)
    return reduce_components(case, drum, shoe)
