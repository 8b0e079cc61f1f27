"""Analyses of a reduced model: stability with and without damping, sensitivities, sweeps and
maps, the matching rule of the checks.

* :mod:`~brakefe.analysis.compatibility` -- mode compatibility (paper, section 3.1, Fig. 8): do the
  two shoes, and the drum wall under them, move radially in phase or in anti-phase?;
* :mod:`~brakefe.analysis.damped` -- complex eigenvalue analysis of the damped model q'' + (D + mu
  D1) q' + K(mu) q = 0;
* :mod:`~brakefe.analysis.design` -- what would help: the design direction a run can compute without
  any FE work;
* :mod:`~brakefe.analysis.matching` -- the one rule by which an instability of one model is found in
  another;
* :mod:`~brakefe.analysis.sensitivity` -- sensitivities of the reduced model: eigenvalue derivatives
  and eigenvector sensitivity (Eq. 13), and the classification of near-approaches of two frequency
  loci as veering or crossing;
* :mod:`~brakefe.analysis.spectrum` -- what the undamped and the damped complex eigenvalue analyses
  share: the record of an interval of instability, the statically coupled order of the modes, the
  dense eigen-solve, and the tolerances by which an eigenvalue is complex, zero, or a step is
  halved. Both :mod:`brakefe.analysis.stability` and :mod:`brakefe.analysis.damped` build on it, so
  neither imports the other's internals;
* :mod:`~brakefe.analysis.stability` -- complex eigenvalue analysis of the reduced model (Eq. 11)
  versus the friction coefficient;
* :mod:`~brakefe.analysis.sweeps` -- parameter sweeps of the reduced model that never touch the FE
  stages (the model is affine in its parameters, :mod:`brakefe.affine`): any of them, e.g. the
  lining stiffness k (Eq. 12, Fig. 9), the hydraulic stiffness k_h (Fig. 12), the backing-plate
  stiffnesses.

Every public name of the modules is importable from the package itself (imported on first
use), e.g. ``from brakefe.analysis import PHASE_NAMES``.
"""

from brakefe.lazy import lazy_exports

#: Public name -> its module.
_EXPORTS = {
    "PHASE_NAMES": "compatibility",
    "pair_compatibility": "compatibility",
    "DampedStabilityResult": "damped",
    "damped_roots": "damped",
    "damped_stability": "damped",
    "selected": "damped",
    "complex_modes": "damped",
    "root_derivatives": "damped",
    "damped_onset_derivative": "damped",
    "damped_onset_derivatives": "damped",
    "PAIR_TOL": "damped",
    "design_direction": "design",
    "best_lining_index": "design",
    "RELATIVE_STEP": "design",
    "ZERO_STEPS": "design",
    "FREQ_TOL": "matching",
    "Compared": "matching",
    "pair_phase": "matching",
    "record_phase": "matching",
    "closest": "matching",
    "find": "matching",
    "unmatched": "matching",
    "eigenvalue_derivatives": "sensitivity",
    "eigenvector_sensitivity": "sensitivity",
    "onset_derivative": "sensitivity",
    "family_onset_derivative": "sensitivity",
    "NearApproach": "sensitivity",
    "classify_near_approaches": "sensitivity",
    "COMPLEX_TOL": "spectrum",
    "ZERO_TOL": "spectrum",
    "MAX_SUBDIVISIONS": "spectrum",
    "Instability": "spectrum",
    "Spectrum": "spectrum",
    "roots": "spectrum",
    "eigen": "spectrum",
    "static_order": "spectrum",
    "StabilityResult": "stability",
    "stability_analysis": "stability",
    "StiffnessSweep": "sweeps",
    "stiffness_sweep": "sweeps",
    "StabilityMap": "sweeps",
    "stability_map": "sweeps",
    "map_points": "sweeps",
    "hydraulic_onset": "sweeps",
    "squeal_propensity": "sweeps",
}

__all__ = list(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
