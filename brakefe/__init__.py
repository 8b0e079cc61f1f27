"""brakefe: drum and disc brake squeal prediction from first principles.

Reproduces the method of Huang, Krousgrill & Bajaj, J. Sound Vib. 289 (2006): parametric gmsh
meshes of drum and shoe (or of disc and pad), component modes with scikit-fem, a reduced
friction-coupled modal model and its complex eigenvalue analysis; by default the whole FE brake
on its coupled modes.

The top-level API::

    import brakefe
    case = brakefe.load_case("geometry/huang2006.toml")        # or brakefe.Case()
    summary = brakefe.run(case, "results")                      # the whole pipeline
    ev = brakefe.evaluate(case)                                 # its model, stability, checks, headline
    model = brakefe.load_model("results/reduced_model.npz")     # a ReducedModel
    result = brakefe.stability_analysis(model, numpy.linspace(0, 0.5, 501))

Everything but the case is imported on first use, so ``import brakefe`` stays light.
"""

from brakefe.lazy import lazy_exports
from brakefe.params import Case, CaseError, dump_case, load_case, with_overrides

__version__ = "0.1.0"

#: Public names imported on first use: name -> module.
_LAZY = {
    "run": "study.pipeline",
    "evaluate": "study.evaluation",
    "ReducedModel": "rom.model",
    "load_model": "rom.model",
    "AffineOperator": "affine",
    "stability_analysis": "analysis.stability",
    "StabilityResult": "analysis.stability",
    "Instability": "analysis.stability",
    "BrakefeError": "errors",
}

__all__ = ["__version__", "Case", "CaseError", "load_case", "dump_case", "with_overrides", *_LAZY]
__getattr__, __dir__ = lazy_exports(__name__, _LAZY)
