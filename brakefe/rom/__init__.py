"""The brake's models: the affine operator of named terms, the contact grid and the spring rows,
the whole FE system, the reductors (component modes, coupled modes, parametric basis) and the
reduced model they make.

* :mod:`~brakefe.rom.affine` -- the reduced stiffness as an affine parametric operator (the idea of
  pyMOR's LincombOperator):;
* :mod:`~brakefe.rom.contact` -- the virtual contact mesh on the lining/drum interfaces and
  interpolation of FE fields at it;
* :mod:`~brakefe.rom.coupling` -- coupling matrices of the reduced model: lining springs with
  friction (A, B, Eqs. 2-8) and supports (C, Eq. 9: hydraulic cylinders and backing plate);
* :mod:`~brakefe.rom.damping` -- damping of the reduced model: modal (material) damping and the
  linearised friction law;
* :mod:`~brakefe.rom.full_order` -- the brake as one FE system, without component-mode truncation:
  the layer under the default model (:mod:`brakefe.rom.whole_brake`) and the reference for the
  paper's reduced model;
* :mod:`~brakefe.rom.model` -- the reduced, friction-coupled modal model of the brake (Eq. 10), its
  checks and its file;
* :mod:`~brakefe.rom.parametric` -- a parametric basis: the whole brake's coupled modes made valid
  away from the nominal case;
* :mod:`~brakefe.rom.reductor` -- the reductor: everything a reduced model was made from, kept apart
  from the model itself;
* :mod:`~brakefe.rom.spring_rows` -- the lining springs and supports as sparse operators on the FE
  degrees of freedom;
* :mod:`~brakefe.rom.supports` -- where the hydraulic cylinders and the backing plate hold the shoes
  (paper, section 2, Eq. 9);
* :mod:`~brakefe.rom.symmetry` -- half-turn symmetry of a two-shoe brake: the reduced model splits
  into two exact blocks;
* :mod:`~brakefe.rom.whole_brake` -- the default model of ``brakefe run``: the whole FE brake
  projected on its own coupled modes.

Every public name of the modules is importable from the package itself (imported on first
use), e.g. ``from brakefe.rom import Parameter``.
"""

from brakefe.lazy import lazy_exports

#: Public name -> its module.
_EXPORTS = {
    "Parameter": "affine",
    "PARAMETERS": "affine",
    "FIELD_PARAMETERS": "affine",
    "parameter_name": "affine",
    "Term": "affine",
    "coefficient": "affine",
    "AffineOperator": "affine",
    "phase_correlation": "contact",
    "ContactError": "contact",
    "ContactGrid": "contact",
    "contact_grid": "contact",
    "surface_interpolation": "contact",
    "cylindrical_rows": "contact",
    "Gaps": "coupling",
    "lining_matrices": "coupling",
    "spring_matrix": "coupling",
    "DAMPING_FACTORS": "damping",
    "DampingBasis": "damping",
    "component_damping": "damping",
    "damping_terms": "damping",
    "friction_damping": "damping",
    "friction_sums": "damping",
    "modal_damping": "damping",
    "FullOrderSystem": "full_order",
    "full_order_system": "full_order",
    "coupled_modes": "full_order",
    "coupled_mode_model": "full_order",
    "full_order_eigenvalues": "full_order",
    "shoe_phases": "full_order",
    "lining_fe_matrices": "full_order",
    "regridded": "full_order",
    "enriched_modes": "full_order",
    "ModelError": "model",
    "ReducedModel": "model",
    "TERM_FACTORS": "model",
    "NPZ_KEYS": "model",
    "load_model": "model",
    "lining_terms": "model",
    "support_terms": "model",
    "case_values": "model",
    "SPRING_FIELDS": "parametric",
    "MATERIAL_FIELDS": "parametric",
    "VARIABLE_FIELDS": "parametric",
    "POD_TOL": "parametric",
    "AffineBrake": "parametric",
    "affine_brake": "parametric",
    "ProjectedBrake": "parametric",
    "parametric_basis": "parametric",
    "piece_coefficients": "parametric",
    "spring_ratio": "parametric",
    "exact_reduction": "parametric",
    "Fields": "reductor",
    "ContactModes": "reductor",
    "Reconstruction": "reductor",
    "Reduction": "reductor",
    "reduce_components": "reductor",
    "component_reduction": "reductor",
    "combine": "reductor",
    "placed_fields": "reductor",
    "CouplingOperators": "spring_rows",
    "coupling_operators": "spring_rows",
    "rotation_z": "spring_rows",
    "rib_end_face_nodes": "supports",
    "backing_pad_nodes": "supports",
    "BACKING_PAD_HALF_WIDTH": "supports",
    "SymmetryBlock": "symmetry",
    "half_turn_blocks": "symmetry",
    "SYMMETRY_TOL": "symmetry",
    "COUPLED_CLASS_LABELS": "symmetry",
    "HalfTurnSplit": "symmetry",
    "fe_half_turn_split": "symmetry",
    "CoupledReconstruction": "whole_brake",
    "Reference": "whole_brake",
    "reference_inputs": "whole_brake",
    "reference_model": "whole_brake",
    "doubled_case": "whole_brake",
    "nested_size": "whole_brake",
    "NESTED_SHARE": "whole_brake",
    "REFERENCE_FORMAT": "whole_brake",
}

__all__ = list(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
