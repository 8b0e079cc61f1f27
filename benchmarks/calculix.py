"""Run CalculiX (ccx) on a brakefe mesh: write the .inp, solve *FREQUENCY, read the frequencies.

CalculiX is the independent FE code of the benchmarks (Debian: ``apt-get install calculix-ccx``);
it is not a dependency of brakefe.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import time
from pathlib import Path

import numpy as np

from brakefe.fe.component_mesh import ComponentMesh
from brakefe.fe.components import component
from brakefe.params import Case, LiningMaterial, Material

#: gmsh tetra10 -> Abaqus/CalculiX C3D10 node order (mid-edge nodes 8 and 9 swapped).
GMSH_TO_C3D10 = [0, 1, 2, 3, 4, 5, 6, 7, 9, 8]


def _material_cards(name: str, material: Material | LiningMaterial) -> list[str]:
    lines = [f"*MATERIAL, NAME={name}"]
    if isinstance(material, LiningMaterial) and material.model == "orthotropic":
        m = material
        lines += [
            "*ELASTIC, TYPE=ENGINEERING CONSTANTS",
            f"{m.youngs_modulus_r:.10e}, {m.youngs_modulus_theta:.10e}, {m.youngs_modulus_z:.10e}, "
            f"{m.poisson_ratio_rtheta:.10e}, {m.poisson_ratio_rz:.10e}, {m.poisson_ratio_thetaz:.10e}, "
            f"{m.shear_modulus_rtheta:.10e}, {m.shear_modulus_rz:.10e},",
            f"{m.shear_modulus_thetaz:.10e}, 0.",
        ]
    elif isinstance(material, LiningMaterial):
        lines += ["*ELASTIC", f"{material.youngs_modulus_r:.10e}, {material.poisson_ratio_thetaz:.10e}"]
    else:
        lines += ["*ELASTIC", f"{material.youngs_modulus:.10e}, {material.poisson_ratio:.10e}"]
    lines += ["*DENSITY", f"{material.density:.10e}"]
    return lines


def write_inp(mesh: ComponentMesh, case: Case, path: Path, n_modes: int, clamp: str | None) -> None:
    """Abaqus-style input: C3D10 elements, one element set per volume group, *FREQUENCY."""
    lines = ["*HEADING", f"brakefe {mesh.name}", "*NODE"]
    # ccx reads at most 20 characters per number: 14 significant digits
    lines += [f"{i + 1}, {x:.13e}, {y:.13e}, {z:.13e}" for i, (x, y, z) in enumerate(mesh.nodes)]
    materials = {group: getattr(case, section) for group, section in component(mesh.name).materials.items()}
    for group, ids in mesh.regions.items():
        lines.append(f"*ELEMENT, TYPE=C3D10, ELSET={group.upper()}")
        conn = mesh.elements[ids][:, GMSH_TO_C3D10] + 1
        lines += [f"{e + 1}, " + ", ".join(map(str, row)) for e, row in zip(ids, conn)]
    lines += ["*ORIENTATION, NAME=CYL, SYSTEM=CYLINDRICAL", "0., 0., 0., 0., 0., 1."]
    for group, material in materials.items():
        lines += _material_cards(group.upper(), material)
        cylindrical = isinstance(material, LiningMaterial) and material.model == "orthotropic"
        orient = ", ORIENTATION=CYL" if cylindrical else ""
        lines.append(f"*SOLID SECTION, ELSET={group.upper()}, MATERIAL={group.upper()}{orient}")
    if clamp is not None:
        nodes = np.unique(mesh.surfaces[clamp]) + 1
        lines.append("*NSET, NSET=CLAMP")
        lines += [", ".join(map(str, chunk)) for chunk in np.array_split(nodes, max(1, len(nodes) // 8))]
        lines += ["*BOUNDARY", "CLAMP, 1, 3, 0."]
    # free body: a lower bound of 1 Hz shifts ccx off the singular K (rigid modes excluded)
    lines += ["*STEP", "*FREQUENCY", f"{n_modes}" if clamp else f"{n_modes}, 1.", "*END STEP"]
    path.write_text("\n".join(lines) + "\n")


def run_ccx(mesh: ComponentMesh, case: Case, workdir: Path, n_modes: int,
            clamp: str | None) -> tuple[np.ndarray, float]:
    """Solve with ccx; returns (frequencies [Hz], wall time [s]).

    For a free body (``clamp`` None) ccx returns elastic modes only (frequencies above 1 Hz).
    """
    ccx = shutil.which("ccx")
    if ccx is None:
        raise RuntimeError("ccx not found: apt-get install calculix-ccx")
    workdir.mkdir(parents=True, exist_ok=True)
    write_inp(mesh, case, workdir / "job.inp", n_modes, clamp)
    env = {**os.environ, "OMP_NUM_THREADS": str(os.cpu_count() or 1)}
    start = time.perf_counter()
    run = subprocess.run([ccx, "job"], cwd=workdir, capture_output=True, text=True, env=env)
    wall = time.perf_counter() - start
    if run.returncode != 0 or not (workdir / "job.dat").exists():
        raise RuntimeError(f"ccx failed:\n{run.stdout[-2000:]}\n{run.stderr[-2000:]}")
    return _read_frequencies(workdir / "job.dat"), wall


def _read_frequencies(dat: Path) -> np.ndarray:
    text = dat.read_text()
    block = text.split("E I G E N V A L U E   O U T P U T")[1]
    rows = re.findall(r"^\s*(\d+)\s+(\S+)\s+(\S+)\s+(\S+)\s+(\S+)\s*$", block, flags=re.M)
    freqs: list[float] = []
    first = int(rows[0][0]) if rows else 1  # a free body's list starts after its rigid modes
    for row in rows:
        if int(row[0]) != first + len(freqs):
            break
        freqs.append(float(row[3]))  # cycles/time
    return np.array(freqs)
