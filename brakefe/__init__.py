"""brakefe: drum brake squeal prediction from first principles.

Reproduces the method of Huang, Krousgrill & Bajaj, J. Sound Vib. 289 (2006): parametric gmsh
meshes of drum and shoe, component modes with scikit-fem, a reduced friction-coupled modal model
and its complex eigenvalue analysis.
"""

from brakefe.params import Case, CaseError, dump_case, load_case, with_overrides

__version__ = "0.1.0"

__all__ = [
    "__version__",
    "Case",
    "CaseError",
    "load_case",
    "dump_case",
    "with_overrides",
]
