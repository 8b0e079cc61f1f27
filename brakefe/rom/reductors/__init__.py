"""The reductors: functions of a case that return a :class:`~brakefe.rom.reduction.Reduction` (a
reduced model, its contact shapes and its way back to the FE meshes).

* :mod:`~brakefe.rom.reductors.component_modes` -- the paper's: each part of the brake on its
  component's free-interface modes, coupled by the lining springs and supports;
* :mod:`~brakefe.rom.reductors.whole_brake` -- the default of ``brakefe run``: the whole FE brake
  projected on its own coupled modes, with the doubled-grid model, cached;
* :mod:`~brakefe.rom.reductors.parametric` -- a study's: the coupled modes enriched for the fields
  it varies, each point Rayleigh-Ritz on them, and the exact re-solve.

Every public name of the modules is importable from the package itself (imported on first
use), e.g. ``from brakefe.rom.reductors import reference_model``.
"""

from brakefe.lazy import lazy_exports

#: Public name -> its module.
_EXPORTS = {
    **{n: "component_modes" for n in ("Reconstruction", "reduce_components", "component_reduction")},
    **{n: "whole_brake" for n in ("CoupledReconstruction", "Reference", "reference_inputs", "reference_model",
                                  "doubled_case", "nested_size", "NESTED_SHARE", "REFERENCE_FORMAT")},
    **{n: "parametric" for n in ("SPRING_FIELDS", "MATERIAL_FIELDS", "VARIABLE_FIELDS", "POD_TOL", "AffineBrake",
                                 "affine_brake", "ProjectedBrake", "parametric_basis", "piece_coefficients",
                                 "spring_ratio", "exact_reduction")},
}

__all__ = list(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
