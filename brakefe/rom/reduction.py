"""A reduced model with the data of its reduction: the one interface every reductor returns.

After pyMOR's reductors (``rom = reductor.reduce()``, ``u = reductor.reconstruct(u_rom)``): a
:class:`~brakefe.rom.model.ReducedModel` is only its affine operator, labels and nominal values --
small, self-contained, what sweeps, symmetry blocks and worker processes get and what
``reduced_model.npz`` holds. A :class:`Reduction` pairs it with the data of the reduction:

- ``contact``: the displacement of rotor and lining across the friction interfaces at the
  contact centroids per reduced coordinate (:class:`ContactModes`), from which the shoe phase of
  every mode is read (mode compatibility, paper section 3.1);
- ``reconstruction``: how a reduced vector maps back to displacement fields on the FE meshes
  (:class:`Reconstructs`: each part's field, placed where the part sits).

The reductors (:mod:`brakefe.rom.reductors`) are functions of a case that return a
:class:`Reduction`: the paper's component modes, the whole brake's coupled modes, the
parametric basis of a study.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

import numpy as np

from brakefe.fom.assembly import Assembly
from brakefe.fom.contact import ContactGrid, phase_correlation
from brakefe.rom.model import ReducedModel

if TYPE_CHECKING:  # a saved model loads without the FE system's modules
    from brakefe.fom.system import FullOrderSystem

__all__ = ["Fields", "Reconstructs", "ContactModes", "Reduction", "combine", "placed_fields", "contact_modes"]


#: Displacement fields by part name (``drum``, ``shoe1``, ...): (nodes (n, 3) [m] in the brake
#: frame, displacement (n, 3), complex).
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
    tangential, axial
        Shape (M, N): rotor minus lining displacement along the sliding direction (e_theta,
        counter-clockwise positive) and along the axis at each centroid per unit q_j (the
        nonlinear contact forces of :mod:`brakefe.analysis.transient`); None where a reductor
        keeps them not (the doubled-grid check models).
    """

    grid: ContactGrid
    rotor_radial: np.ndarray
    stator_radial: np.ndarray
    tangential: np.ndarray | None = None
    axial: np.ndarray | None = None

    @property
    def gap(self) -> np.ndarray:
        """Rotor minus lining radial displacement (M, N): the opening of each contact element per
        unit q_j."""
        return self.rotor_radial - self.stator_radial

    def restricted(self, index) -> "ContactModes":
        """The columns of the coordinates ``index`` (a selection or slice)."""
        return ContactModes(self.grid, *(None if a is None else a[:, index] for a in
                                         (self.rotor_radial, self.stator_radial, self.tangential, self.axial)))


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
        return phase_correlation(c.rotor_radial, c.stator_radial, c.grid, np.asarray(vectors), threshold)

    def restricted(self, index) -> "Reduction":
        """The reduction on the coordinates ``index`` (a selection or slice), without
        reconstruction."""
        return Reduction(self.model.restricted(index), self.contact.restricted(index))


def contact_modes(system: "FullOrderSystem", basis: np.ndarray) -> ContactModes:
    """The contact rows of the assembled brake ``system`` on the columns of ``basis``
    ((n_dofs, N)): radial on both sides, tangential and axial."""
    return ContactModes(system.grid, *(np.asarray(rows @ basis) for rows in (
        system.rotor_radial, system.stator_radial, system.tangential, system.axial)))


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


