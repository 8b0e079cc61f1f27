"""The brake's reduced models: the reductors (component modes, coupled modes, parametric basis),
the reduced model they make with its damping terms and its half-turn blocks.

* :mod:`~brakefe.rom.coupled_modes` -- the whole brake's coupled modes and the reduced model on
  them: the default model's basis (:mod:`brakefe.rom.whole_brake`) and the reference for the paper's
  reduced model;
* :mod:`~brakefe.rom.damping` -- damping of the reduced model: modal (material) damping and the
  linearised friction law;
* :mod:`~brakefe.rom.model` -- the reduced, friction-coupled modal model of the brake (Eq. 10), its
  checks and its file;
* :mod:`~brakefe.rom.parametric` -- a parametric basis: the whole brake's coupled modes made valid
  away from the nominal case;
* :mod:`~brakefe.rom.reductor` -- the reductor: everything a reduced model was made from, kept apart
  from the model itself;
* :mod:`~brakefe.rom.symmetry` -- half-turn symmetry of a two-shoe brake: the reduced model splits
  into two exact blocks;
* :mod:`~brakefe.rom.whole_brake` -- the default model of ``brakefe run``: the whole FE brake
  projected on its own coupled modes.

Every public name of the modules is importable from the package itself (imported on first
use), e.g. ``from brakefe.rom import coupled_modes``.
"""

from brakefe.lazy import lazy_exports

#: Public name -> its module.
_EXPORTS = {
    "coupled_modes": "coupled_modes",
    "coupled_mode_model": "coupled_modes",
    "shoe_phases": "coupled_modes",
    "enriched_modes": "coupled_modes",
    "REFERENCE_TOL": "coupled_modes",
    "DAMPING_FACTORS": "damping",
    "DampingBasis": "damping",
    "component_damping": "damping",
    "coupled_damping_basis": "damping",
    "damping_terms": "damping",
    "friction_damping": "damping",
    "friction_sums": "damping",
    "modal_damping": "damping",
    "ModelError": "model",
    "ReducedModel": "model",
    "NPZ_KEYS": "model",
    "load_model": "model",
    "lining_terms": "model",
    "support_terms": "model",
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
    "SymmetryBlock": "symmetry",
    "half_turn_blocks": "symmetry",
    "SYMMETRY_TOL": "symmetry",
    "COUPLED_CLASS_LABELS": "symmetry",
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
