"""brakefe: drum brake squeal prediction from first principles.

Reproduces the method of Huang, Krousgrill & Bajaj, J. Sound Vib. 289 (2006): parametric gmsh
meshes of drum and shoe, component modes with scikit-fem, a reduced friction-coupled modal model
and its complex eigenvalue analysis; by default the whole FE brake on its coupled modes.

The top-level API::

    import brakefe
    case = brakefe.load_case("geometry/huang2006.toml")        # or brakefe.Case()
    summary = brakefe.run(case, "results")                      # the whole pipeline
    model = brakefe.load_model("results/reduced_model.npz")     # a ReducedModel
    result = brakefe.stability_analysis(model, numpy.linspace(0, 0.5, 501))

Everything but the case is imported on first use, so ``import brakefe`` stays light.
"""

from brakefe.params import Case, CaseError, dump_case, load_case, with_overrides

__version__ = "0.1.0"

#: Public names imported on first use: name -> module.
_LAZY = {
    "run": "brakefe.pipeline",
    "ReducedModel": "brakefe.rom.model",
    "load_model": "brakefe.rom.model",
    "AffineOperator": "brakefe.rom.operator",
    "stability_analysis": "brakefe.analysis.stability",
    "StabilityResult": "brakefe.analysis.stability",
    "Instability": "brakefe.analysis.stability",
    "BrakefeError": "brakefe.errors",
}

__all__ = ["__version__", "Case", "CaseError", "load_case", "dump_case", "with_overrides", *_LAZY]


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'brakefe' has no attribute {name!r}")
