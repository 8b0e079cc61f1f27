"""The paper's reductor: the parts of a brake coupled through the lining springs and supports on
their components' free-interface modes (Huang et al. 2006, section 2, Eqs. 2-10).

Every part of a component uses the component's modes, placed rigidly where the part sits; the
reduced coordinates are each part's modal coordinates in the assembly's order. Returns a
:class:`~brakefe.rom.reduction.Reduction` (the model, its contact shapes and
:class:`Reconstruction` on the FE meshes).
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from brakefe.affine import AffineOperator, Term, case_values
from brakefe.fe.components import case_components
from brakefe.fe.modal import ComponentModes
from brakefe.fe.store import get_modes
from brakefe.fom.assembly import Assembly
from brakefe.fom.brake import brake_assembly
from brakefe.fom.contact import ContactGrid, contact_grid
from brakefe.fom.coupling import lining_matrices
from brakefe.fom.spring_rows import brake_operators
from brakefe.params import Case
from brakefe.rom.damping import DampingBasis, damping_terms, rotor_component
from brakefe.rom.model import ReducedModel, lining_terms, support_terms
from brakefe.rom.reduction import ContactModes, Fields, Reduction, combine, placed_fields

__all__ = ["Reconstruction", "reduce_components", "component_reduction"]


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
    rotors = [i for i, p in enumerate(parts) if p.name in assembly.rotors]
    rotor_radial = np.where(np.isin(own, rotors)[None, :], gaps.radial, 0.0)
    a1, b1 = lining_matrices(gaps, assembly.rotation)
    omega2 = np.concatenate([modes[p.component].omega2 for p in parts])
    labels = [(p.name, i + 1) for p in parts for i in range(modes[p.component].n_modes)]
    terms = (Term("modal", np.diag(omega2)), *lining_terms(a1, b1), *support_terms(supports))
    rotor = rotor_component(assembly)
    damped = np.array([parts[i].component == rotor for i in own])
    damping = damping_terms(case, DampingBasis.of_component_modes(omega2, damped, gaps, grid.area))
    model = ReducedModel(AffineOperator(terms), tuple(labels), case_values(case),
                         damping=AffineOperator(damping) if damping else None)
    return Reduction(model, ContactModes(grid, rotor_radial, rotor_radial - gaps.radial, gaps.tangential, gaps.axial),
                     Reconstruction(assembly, modes))


def component_reduction(
    case: Case,
    *,
    directory: str | os.PathLike[str] | None = None,
) -> Reduction:
    """:func:`reduce_components` on the (cached) component modes of ``case``
    (:func:`brakefe.fe.store.get_modes`, cache folder ``directory``)."""
    return reduce_components(case, {c: get_modes(case, c, directory=directory) for c in case_components(case)})
