"""The whole brake's matrices as files another FE or eigenvalue code can read."""

from __future__ import annotations

import json
import os
from pathlib import Path

import scipy.sparse as sp

from brakefe.atomic import atomic_path, atomic_write_text
from brakefe.fe.component_mesh import ComponentMesh
from brakefe.fe.gmsh_io import write_mesh
from brakefe.fom.system import FullOrderSystem
from brakefe.params import Case

__all__ = ["write_assembly"]


def write_assembly(case: Case, system: FullOrderSystem, drum: ComponentMesh, shoe: ComponentMesh,
                   out: str | os.PathLike[str]) -> None:
    """Write the whole brake ``system`` of ``case`` into the folder ``out``: ``K.npz`` (at mu = 0,
    nominal k and supports [N/m]), ``B.npz`` (friction per unit mu [N/m]), ``M.npz`` [kg] (scipy
    sparse), ``dofs.csv`` (component, node, direction of every free DOF), both meshes and
    ``system.json`` (the equation, units and frames)."""
    out = Path(out)

    k, k_h = system.k, system.k_h
    matrices = {"K": system.stiffness(0.0), "B": sp.csc_matrix(k * system.b1), "M": system.mass}
    for name, matrix in matrices.items():
        with atomic_path(out / f"{name}.npz") as tmp:
            sp.save_npz(tmp, matrix, compressed=False)
    component, node, direction = system.dof_map()
    names = ["drum"] + [f"shoe{i + 1}" for i in range(len(case.placement.shoe_angles_deg))]
    rows = ["dof,component,node,direction"] + [
        f"{i},{names[c]},{n},{'xyz'[d]}" for i, (c, n, d) in enumerate(zip(component, node, direction))]
    atomic_write_text(out / "dofs.csv", "\n".join(rows) + "\n")
    write_mesh(drum, out / "drum.msh")
    write_mesh(shoe, out / "shoe.msh")
    info = {
        "n_dofs": system.n_dofs, "k": k, "k_h": k_h,
        "equation": "M u'' + (K + mu B) u = 0 on the free DOFs (drum clamped at its bolt holes)",
        "units": {"K": "N/m", "B": "N/m per unit mu", "M": "kg"},
        "frames": "drum DOFs in the drum frame (z = drum axis); each shoe's DOFs in its own frame, "
                  "turned by placement.shoe_angles_deg about z (shoe.msh nodes)",
        "shoe_angles_deg": list(case.placement.shoe_angles_deg),
        "half_turn_symmetric": system.split is not None,
    }
    atomic_write_text(out / "system.json", json.dumps(info, indent=2) + "\n")
