"""Studies of a case: its model stage, the one evaluation (model -> stability -> checks ->
headline), the trust rule, ``brakefe run``, studies away from the nominal case (exact or with
their error stated), mesh convergence of the coupled brake.

* :mod:`~brakefe.study.evaluation` -- the one evaluation of a case: model stage -> stability ->
  every instability checked -> headline;
* :mod:`~brakefe.study.mesh_convergence` -- mesh convergence of the instabilities: the whole-brake
  model with drum and shoe meshes refined together (``brakefe convergence --coupled``);
* :mod:`~brakefe.study.pipeline` -- the whole chain, geometry to squeal report: ``brakefe run``;
* :mod:`~brakefe.study.stage` -- the model stage of ``brakefe run``: the reduced model of
  ``analysis.basis`` and what the checks and outputs need (meshes, component sizes, the doubled-grid
  model, the whole-brake reference);
* :mod:`~brakefe.study.trust` -- the trust rule of ``brakefe run``: which instabilities are
  converged, and the headline;
* :mod:`~brakefe.study.verified` -- studies away from the nominal case, exact or with their error
  measured and controlled.

Every public name of the modules is importable from the package itself (imported on first
use), e.g. ``from brakefe.study import Evaluation``.
"""

from brakefe.lazy import lazy_exports

#: Public name -> its module.
_EXPORTS = {
    "Evaluation": "evaluation",
    "evaluate": "evaluation",
    "friction_grid": "evaluation",
    "study_grid": "evaluation",
    "CoupledConvergence": "mesh_convergence",
    "coupled_convergence": "mesh_convergence",
    "run": "pipeline",
    "LiningMap": "pipeline",
    "lining_map_stage": "pipeline",
    "without_damping": "pipeline",
    "CUTOFF_RULE": "stage",
    "ModelStage": "stage",
    "model_stage": "stage",
    "CONTACT_TOL": "trust",
    "BASIS_FREQ_TOL": "trust",
    "BASIS_MU_TOL": "trust",
    "GAP_RULE": "trust",
    "CHECK_STRIDE": "trust",
    "Checks": "trust",
    "check_grid": "trust",
    "check_rows": "trust",
    "checked_instabilities": "trust",
    "headline": "trust",
    "study_rule": "trust",
    "trust_summary": "trust",
    "TOL": "verified",
    "MAX_ROUNDS": "verified",
    "StudyModels": "verified",
    "study_models": "verified",
    "study_fields": "verified",
    "field_of": "verified",
    "sweep_parameter": "verified",
    "point_case": "verified",
    "compare": "verified",
    "relative_difference": "verified",
    "stage_basis": "verified",
    "parametric_stage": "verified",
}

__all__ = list(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
