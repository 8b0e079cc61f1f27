"""Hexahedral elements against the closed form and against the tetrahedra (issue 24).

Run:  python benchmarks/hexahedra.py [--finest]

1. The free thin ring of ``tests/test_hexahedra.py`` (mean radius 0.1 m, 4 mm radial by 10 mm
   axial, steel): its in-plane n = 2 bending frequency against the closed form (Hoppe; 255.87 Hz)
   for hexahedron20 and hexahedron27 refined around the ring (48, 96, 192 elements, one across
   the section) and trilinear hexahedra refined uniformly (96 x 1 x 1, 192 x 2 x 2, 384 x 4 x 4;
   ``--finest`` adds 768 x 8 x 8, 187k DOFs), with the observed convergence rates and times.
2. The nominal-geometry drum at 30 mm (tetra10) subdivided into hexahedron20 against the tetra10
   meshes at 30 and 15 mm: its first 16 clamped frequencies and the solve times.

Prints, and writes ``benchmarks/results/hexahedra.json``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import time
from pathlib import Path

import numpy as np

from brakefe.fe.elasticity import isotropic
from brakefe.fe.hexahedra import ring_mesh, subdivide
from brakefe.fe.mesh import mesh_component
from brakefe.fe.modal import component_materials, component_modes
from brakefe.params import Case, with_overrides
from result_file import write_result

RESULTS = Path(__file__).parent / "results"
E, NU, RHO = 2.1e11, 0.3, 7800.0
R, H, B = 0.1, 0.004, 0.01


def closed_form(n: int) -> float:
    """In-plane bending frequency [Hz] of the free thin ring with n nodal diameters."""
    i, a = B * H ** 3 / 12, B * H
    return math.sqrt(E * i / (RHO * a * R ** 4) * n ** 2 * (n ** 2 - 1) ** 2 / (n ** 2 + 1)) / (2 * math.pi)


def in_plane(kind: str, n_theta: int, n_r: int, n_z: int) -> dict:
    mesh = ring_mesh(kind, R - H / 2, R + H / 2, B, n_theta, n_r, n_z)
    start = time.perf_counter()
    modes = component_modes(mesh, {"ring": isotropic(E, NU, RHO)}, 10)
    seconds = time.perf_counter() - start
    for i in range(6, modes.n_modes):
        shape = modes.shapes[:, i]
        if np.linalg.norm(shape[2::3]) < 0.3 * np.linalg.norm(shape):
            f = float(modes.frequencies_hz[i])
            return {"element": kind, "mesh": [n_theta, n_r, n_z], "dofs": 3 * mesh.n_nodes, "frequency_hz": f,
                    "error": f / closed_form(2) - 1, "seconds": round(seconds, 2)}
    raise RuntimeError("no in-plane mode among the first ten")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--finest", action="store_true", help="add the 768 x 8 x 8 trilinear ring")
    args = parser.parse_args()
    machine = f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"
    print(machine, f"closed form {closed_form(2):.4f} Hz", flush=True)
    record: dict = {"closed_form_hz": closed_form(2), "ring": [], "drum": {}}
    sequences = {"hexahedron20": [(n, 1, 1) for n in (48, 96, 192)],
                 "hexahedron27": [(n, 1, 1) for n in (48, 96, 192)],
                 "hexahedron": [(96 * 2 ** k, 2 ** k, 2 ** k) for k in range(4 if args.finest else 3)]}
    for kind, meshes in sequences.items():
        rows = [in_plane(kind, *m) for m in meshes]
        f = [r["frequency_hz"] for r in rows]
        for k, row in enumerate(rows):
            if k >= 2:  # Richardson: the rate from three meshes, no exact value needed
                row["rate"] = math.log2((f[k - 2] - f[k - 1]) / (f[k - 1] - f[k]))
            print(json.dumps(row), flush=True)
        record["ring"].extend(rows)
    for size in (0.03, 0.015):
        case = with_overrides(Case(), [f"mesh.drum_size={size}"])
        tet = mesh_component(case, "drum")
        meshes = {f"tetra10 {size * 1e3:g} mm": tet}
        if size == 0.03:
            meshes["hexahedron20 of 30 mm"] = subdivide(tet, "hexahedron20")
        for name, mesh in meshes.items():
            start = time.perf_counter()
            f = component_modes(mesh, component_materials(case, "drum"), 16, clamp="clamp").frequencies_hz
            record["drum"][name] = {"dofs": 3 * mesh.n_nodes, "seconds": round(time.perf_counter() - start, 1),
                                    "frequencies_hz": f.tolist()}
            print(name, 3 * mesh.n_nodes, "DOFs", record["drum"][name]["seconds"], "s", np.round(f, 1), flush=True)
    fine = np.array(record["drum"]["tetra10 15 mm"]["frequencies_hz"])
    for name in ("tetra10 30 mm", "hexahedron20 of 30 mm"):
        ratio = np.array(record["drum"][name]["frequencies_hz"]) / fine - 1
        record["drum"][name]["vs_15_mm"] = [float(ratio.min()), float(ratio.max())]
        print(name, "vs tetra10 15 mm:", f"{ratio.min():+.4f} .. {ratio.max():+.4f}")
    write_result(RESULTS / "hexahedra.json", record)


if __name__ == "__main__":
    main()
