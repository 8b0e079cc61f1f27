"""The brake's reduced models: the reduced model with its damping terms and half-turn blocks, the
one interface every reductor returns, and the reductors (component modes, the whole brake's
coupled modes, the parametric basis of a study).

* :mod:`~brakefe.rom.model` -- the reduced, friction-coupled modal model of the brake (Eq. 10), its
  checks and its file;
* :mod:`~brakefe.rom.damping` -- damping of the reduced model: modal (material) damping and the
  linearised friction law;
* :mod:`~brakefe.rom.symmetry` -- half-turn symmetry of a two-shoe brake: the reduced model splits
  into two exact blocks;
* :mod:`~brakefe.rom.coupled_modes` -- the whole brake's coupled modes and the reduced model on
  them (the basis of :mod:`brakefe.rom.reductors.whole_brake` and of the paper's reference);
* :mod:`~brakefe.rom.reduction` -- a reduced model with the data of its reduction: the one
  interface every reductor returns (the model, its contact shapes, its reconstruction);
* :mod:`~brakefe.rom.reductors` -- the reductors: ``component_modes`` (the paper's),
  ``whole_brake`` (the default of ``brakefe run``), ``parametric`` (a study's basis).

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
    "SPRING_FIELDS": "reductors.parametric",
    "MATERIAL_FIELDS": "reductors.parametric",
    "VARIABLE_FIELDS": "reductors.parametric",
    "POD_TOL": "reductors.parametric",
    "AffineBrake": "reductors.parametric",
    "affine_brake": "reductors.parametric",
    "ProjectedBrake": "reductors.parametric",
    "parametric_basis": "reductors.parametric",
    "piece_coefficients": "reductors.parametric",
    "spring_ratio": "reductors.parametric",
    "exact_reduction": "reductors.parametric",
    "Fields": "reduction",
    "Reconstructs": "reduction",
    "ContactModes": "reduction",
    "Reconstruction": "reductors.component_modes",
    "Reduction": "reduction",
    "reduce_components": "reductors.component_modes",
    "component_reduction": "reductors.component_modes",
    "combine": "reduction",
    "placed_fields": "reduction",
    "SymmetryBlock": "symmetry",
    "half_turn_blocks": "symmetry",
    "SYMMETRY_TOL": "symmetry",
    "COUPLED_CLASS_LABELS": "symmetry",
    "CoupledReconstruction": "reductors.whole_brake",
    "Reference": "reductors.whole_brake",
    "reference_inputs": "reductors.whole_brake",
    "reference_model": "reductors.whole_brake",
    "doubled_case": "reductors.whole_brake",
    "nested_size": "reductors.whole_brake",
    "NESTED_SHARE": "reductors.whole_brake",
    "REFERENCE_FORMAT": "reductors.whole_brake",
}

__all__ = list(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
