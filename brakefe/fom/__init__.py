"""The assembled brake, at full order: the virtual contact grid and interpolation at it, the
supports' node sets, every spring as sparse rows on the FE DOFs and the matrices springs give,
the whole FE system and its half-turn classes.

* :mod:`~brakefe.fom.contact` -- the virtual contact mesh on the lining/drum interfaces and
  interpolation of FE fields at it;
* :mod:`~brakefe.fom.coupling` -- coupling matrices of the reduced model: lining springs with
  friction (A, B, Eqs. 2-8) and supports (C, Eq. 9: hydraulic cylinders and backing plate);
* :mod:`~brakefe.fom.spring_rows` -- the lining springs and supports as sparse operators on the FE
  degrees of freedom;
* :mod:`~brakefe.fom.supports` -- where the hydraulic cylinders and the backing plate hold the shoes
  (paper, section 2, Eq. 9);
* :mod:`~brakefe.fom.symmetry` -- half-turn symmetry of the assembled two-shoe brake: the invariant
  subspaces of the rotation by pi on its FE DOFs, in which every matrix of a half-turn symmetric
  brake is block-diagonal (the reduced model's blocks: :mod:`brakefe.rom.symmetry`);
* :mod:`~brakefe.fom.system` -- the assembled brake: the whole FE system without component-mode
  truncation.

Every public name of the modules is importable from the package itself (imported on first
use), e.g. ``from brakefe.fom import phase_correlation``.
"""

from brakefe.lazy import lazy_exports

#: Public name -> its module.
_EXPORTS = {
    "phase_correlation": "contact",
    "ContactError": "contact",
    "ContactGrid": "contact",
    "contact_grid": "contact",
    "surface_interpolation": "contact",
    "cylindrical_rows": "contact",
    "Gaps": "coupling",
    "lining_matrices": "coupling",
    "spring_matrix": "coupling",
    "CouplingOperators": "spring_rows",
    "coupling_operators": "spring_rows",
    "rotation_z": "spring_rows",
    "rib_end_face_nodes": "supports",
    "backing_pad_nodes": "supports",
    "BACKING_PAD_HALF_WIDTH": "supports",
    "SYMMETRY_TOL": "symmetry",
    "HalfTurnSplit": "symmetry",
    "fe_half_turn_split": "symmetry",
    "FullOrderSystem": "system",
    "full_order_system": "system",
    "full_order_eigenvalues": "system",
    "lining_fe_matrices": "system",
    "regridded": "system",
}

__all__ = list(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
