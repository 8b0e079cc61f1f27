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
from brakefe.fom.assembly import Assembly
from brakefe.fom.brake import brake_assembly
from brakefe.fom.contact import ContactGrid, contact_grid, phase_correlation
from brakefe.fom.coupling import lining_matrices
from brakefe.fom.spring_rows import brake_operators
from brakefe.params import Case
from brakefe.rom.damping import ZETA_D_COMPONENT, DampingBasis, damping_terms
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
    """Displacements across the friction interfaces at the contact centroids, per generalised
    coordinate.

    Attributes
    ----------
    grid
        The contact elements.
    rotor_radial, stator_radial
        Shape (M, N): displacement of the rotor surface and of the lining surface across the
        interface (outward positive) at each centroid per unit q_j.
    """

    grid: ContactGrid
    rotor_radial: np.ndarray
    stator_radial: np.ndarray

    def restricted(self, index) -> "ContactModes":
        """The columns of the coordinates ``index`` (a selection or slice)."""
        return ContactModes(self.grid, self.rotor_radial[:, index], self.stator_radial[:, index])


@dataclass(frozen=True, eq=False)
class Reconstruction:
    """Component-mode coordinates back on the FE meshes (each part's modes, in the assembly's
    order).

    Attributes
    ----------
    assembly
        The brake.
    modes
        The modes of each component, by component name (every part of a component has them).
    """

    assembly: Assembly
    modes: dict

    def fields(self, r: np.ndarray) -> Fields:
        """Physical displacement fields of a reduced (complex) vector ``r`` (:data:`Fields`)."""
        r = np.asarray(r)
        sizes = [self.modes[p.component].n_modes for p in self.assembly.parts]
        edges = np.cumsum([0] + sizes)
        return placed_fields(self.assembly, {c: m.mesh for c, m in self.modes.items()},
                             [combine(self.modes[p.component].shapes, r[a:b])
                              for p, a, b in zip(self.assembly.parts, edges[:-1], edges[1:])])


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
        if self.contact.rotor_radial.shape[1] != self.model.n:
            raise ValueError(f"contact data for {self.contact.rotor_radial.shape[1]} coordinates, "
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
        return phase_correlation(c.rotor_radial, c.stator_radial, c.grid.interface, np.asarray(vectors), threshold)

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


def placed_fields(assembly: Assembly, meshes: dict, displacements: list[np.ndarray]) -> Fields:
    """Each part's displacement field in the brake frame, by part name: the part's mesh
    (``meshes[component]``) and its field ``displacements[i]`` ((n_nodes, 3), in its own frame),
    turned and shifted to where the part sits."""
    return {p.name: (p.placed(meshes[p.component].nodes), u if p.angle == 0.0 else u @ p.rotation.T)
            for p, u in zip(assembly.parts, displacements)}


def reduce_components(case: Case, modes: dict[str, ComponentModes], grid: ContactGrid | None = None) -> Reduction:
    """The paper's reduction: couple the parts of the brake of ``case``
    (:func:`brakefe.fom.brake.brake_assembly`) through the lining springs and supports on their
    components' modes.

    Parameters
    ----------
    case
        Contact grid, lining, placement, supports and the nominal k, k_h.
    modes
        Component modes by component name (each in its component's frame; every part of a
        component uses the same modes, placed rigidly where it sits), with their
        residual-flexibility vectors if any.
    grid
        Contact elements (default: the case's uniform grid). Non-uniform linings (pressure-
        dependent modulus, chamfers, slots with zero modulus) are grids with other ``modulus``
        and ``thickness`` arrays, e.g. ``dataclasses.replace(contact_grid(brake_assembly(case)), modulus=...)``.
    """
    assembly = brake_assembly(case)
    grid = contact_grid(assembly) if grid is None else grid
    modes = {c: modes[c].augmented() for c in assembly.components}  # residual vectors act as further modes
    ops = brake_operators(case, {c: m.mesh for c, m in modes.items()}, grid)
    gaps, supports = ops.project({c: m.shapes for c, m in modes.items()})
    parts = assembly.parts
    own = np.concatenate([np.full(modes[p.component].n_modes, i) for i, p in enumerate(parts)])
    rotors = [i for i, p in enumerate(parts) if p.name in {f.rotor for f in assembly.interfaces}]
    rotor_radial = np.where(np.isin(own, rotors)[None, :], gaps.radial, 0.0)
    a1, b1 = lining_matrices(gaps, assembly.rotation)
    omega2 = np.concatenate([modes[p.component].omega2 for p in parts])
    labels = [(p.name, i + 1) for p in parts for i in range(modes[p.component].n_modes)]
    terms = (Term("modal", np.diag(omega2)), *lining_terms(a1, b1), *support_terms(supports))
    damped = np.array([parts[i].component == ZETA_D_COMPONENT for i in own])
    damping = damping_terms(case, DampingBasis.of_component_modes(omega2, damped, gaps, grid.area))
    model = ReducedModel(AffineOperator(terms), tuple(labels), case_values(case),
                         damping=AffineOperator(damping) if damping else None)
    return Reduction(model, ContactModes(grid, rotor_radial, rotor_radial - gaps.radial),
                     Reconstruction(assembly, modes))


def component_reduction(
    case: Case,
    *,
    directory: str | os.PathLike[str] | None = None,
) -> Reduction:
    """:func:`reduce_components` on the (cached) component modes of ``case``
    (:func:`brakefe.fe.store.get_modes`, cache folder ``directory``)."""
    return reduce_components(case, {c: get_modes(case, c, directory=directory) for c in COMPONENTS})
