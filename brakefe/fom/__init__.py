"""The assembled brake, at full order: the brake as data (parts, friction interfaces, supports),
the virtual contact grid and interpolation at it, every spring as sparse rows on the FE DOFs and
the matrices springs give, the whole FE system and its half-turn classes.

* :mod:`~brakefe.fom.assembly` -- the brake as data: parts (placed components), friction
  interfaces with their contact surfaces, supports (springs at named node sets);
* :mod:`~brakefe.fom.drum_brake` -- the paper's drum brake as an assembly;
* :mod:`~brakefe.fom.brake` -- the assembly of a case;
* :mod:`~brakefe.fom.contact` -- the virtual contact mesh on the friction interfaces and
  interpolation of FE fields at it;
* :mod:`~brakefe.fom.coupling` -- coupling matrices of the reduced model: lining springs with
  friction (A, B, Eqs. 2-8) and supports (C, Eq. 9: hydraulic cylinders and backing plate);
* :mod:`~brakefe.fom.spring_rows` -- the lining springs and supports as sparse operators on the FE
  degrees of freedom;
* :mod:`~brakefe.fom.symmetry` -- half-turn symmetry of an assembled brake: the invariant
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
    "Part": "assembly",
    "CylinderPatch": "assembly",
    "LiningProfile": "assembly",
    "Interface": "assembly",
    "SpringEnd": "assembly",
    "Spring": "assembly",
    "Support": "assembly",
    "Assembly": "assembly",
    "rotation_z": "assembly",
    "SPRING_DIRECTIONS": "assembly",
    "drum_brake": "drum_brake",
    "lining_surface": "drum_brake",
    "brake_assembly": "brake",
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
    "brake_operators": "spring_rows",
    "component_node_sets": "spring_rows",
    "SpringGeometry": "spring_rows",
    "support_geometry": "spring_rows",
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
