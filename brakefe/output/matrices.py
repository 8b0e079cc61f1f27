"""The whole brake's matrices as files another FE or eigenvalue code can read."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import scipy.sparse as sp

from brakefe.atomic import atomic_path, atomic_write_text
from brakefe.fe.gmsh_io import write_mesh
from brakefe.fom.system import FullOrderSystem

__all__ = ["write_assembly"]


def write_assembly(system: FullOrderSystem, out: str | os.PathLike[str]) -> None:
    """Write the whole brake ``system`` into the folder ``out``: ``K.npz`` (at mu = 0, nominal k
    and supports [N/m]), ``B.npz`` (friction per unit mu [N/m]), ``M.npz`` [kg] (scipy sparse),
    ``dofs.csv`` (part, node, direction of every free DOF), each component's mesh
    (``<component>.msh``), ``system.json`` (the equation, units, parts and frames) and
    ``model.toml``, the same matrices as a model file of :mod:`brakefe.fom.foreign` (parameter
    mu; ``brakefe cea model.toml --at mu=0.3 --band 0:5000``)."""
    out = Path(out)

    k, k_h = system.k, system.k_h
    matrices = {"K": system.stiffness(0.0), "B": sp.csc_matrix(k * system.b1), "M": system.mass}
    for name, matrix in matrices.items():
        with atomic_path(out / f"{name}.npz") as tmp:
            sp.save_npz(tmp, matrix, compressed=False)
    parts = system.assembly.parts
    part, node, direction = system.dof_map()
    rows = ["dof,part,node,direction"] + [
        f"{i},{parts[c].name},{n},{'xyz'[d]}" for i, (c, n, d) in enumerate(zip(part, node, direction))]
    atomic_write_text(out / "dofs.csv", "\n".join(rows) + "\n")
    for name, mesh in system.meshes.items():
        write_mesh(mesh, out / f"{name}.msh")
    info = {
        "n_dofs": system.n_dofs, "k": k, "k_h": k_h,
        "equation": "M u'' + (K + mu B) u = 0 on the free DOFs (clamped DOFs removed)",
        "units": {"K": "N/m", "B": "N/m per unit mu", "M": "kg"},
        "frames": "each part's DOFs in its own frame (its component's .msh nodes), the part turned by "
                  "angle_deg about z (the brake axis) and shifted by offset_m along it",
        "parts": [{"name": p.name, "component": p.component, "mesh": f"{p.component}.msh",
                   "angle_deg": float(np.degrees(p.angle)), "offset_m": p.offset} for p in parts],
        "half_turn_symmetric": system.split is not None,
    }
    atomic_write_text(out / "system.json", json.dumps(info, indent=2) + "\n")
    atomic_write_text(out / "model.toml",
                      "# the whole brake, M u'' + (K + mu B) u = 0 (brakefe assemble; brakefe.fom.foreign)\n"
                      "[parameters]\nmu = 0.0\n[mass]\nM = \"M.npz\"\n[stiffness]\nK = \"K.npz\"\n"
                      "B = { file = \"B.npz\", coefficient = \"mu\" }\n")
