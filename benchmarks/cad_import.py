"""The nominal drum and shoe from CAD and from other FE codes' mesh files against the built ones
(issue 24).

Run:  python benchmarks/cad_import.py [--modes 50] [--component drum|shoe]

For each component: its built geometry written as STEP (gmsh's OpenCASCADE writer) and meshed
back at the default mesh size (roles by rule), its built mesh written as Abaqus and Nastran files
and read back; the first ``--modes`` frequencies of each against the built mesh's, beside the
built mesh's own change under one refinement step (14 -> 10 mm drum, 8 -> 6 mm shoe: the README's
mesh-convergence figures). Prints, and writes ``benchmarks/results/cad_import.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import tempfile
import time
from pathlib import Path

import numpy as np

from brakefe.fe.builders import write_cad
from brakefe.fe.imported import MeshSource, read_component_mesh, write_component_mesh
from brakefe.fe.mesh import mesh_component
from brakefe.fe.modal import component_materials, component_modes
from brakefe.params import Case, dumps_case, loads_case, with_overrides
from result_file import write_result

RESULTS = Path(__file__).parent / "results"
#: Per component: the CAD rules of its roles, and the coarser size of the refinement step.
SETUP = {
    "drum": ('{ clamp = "cylinder:0.008", friction_surface = "cylinder:0.16" }', "mesh.drum_size=0.014"),
    "shoe": ('{ steel = "box:0.04,-0.15,-0.052,0.15,0.15,0.052", lining = "box:0.07,-0.15,-0.051,0.161,0.15,0.051", '
             'friction_surface = "cylinder:0.16" }', "mesh.shoe_size=0.008"),
}


def _frequencies(mesh, case: Case, component: str, n: int) -> tuple[np.ndarray, float]:
    t0 = time.perf_counter()
    modes = component_modes(mesh, component_materials(case, component), n, clamp="clamp" if component == "drum" else None)
    return np.sqrt(np.maximum(modes.omega2[modes.n_rigid:], 0.0)) / (2 * np.pi), time.perf_counter() - t0


def _cad_case(case: Case, component: str, path: Path) -> Case:
    text = dumps_case(case)
    head, sep, rest = text.partition(f"[{component}]\n")
    body, nxt, tail = rest.partition("\n\n")
    body = "\n".join(f'cad = "{path}"' if line.startswith("cad = ") else
                     f"groups = {SETUP[component][0]}" if line.startswith("groups = ") else line
                     for line in body.split("\n"))
    return loads_case(head + sep + body + nxt + tail)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--modes", type=int, default=50)
    parser.add_argument("--component", choices=tuple(SETUP), action="append", default=None)
    args = parser.parse_args()
    machine = f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"
    print(machine, flush=True)
    case, record = Case(), {"modes": args.modes}
    for component in args.component or list(SETUP):
        built_mesh = mesh_component(case, component)
        f_built, t_built = _frequencies(built_mesh, case, component, args.modes)
        row = {"built": {"elements": built_mesh.n_elements, "seconds": t_built}}
        with tempfile.TemporaryDirectory() as tmp:
            step = write_cad(case, component, Path(tmp) / f"{component}.step")
            cad_mesh = mesh_component(_cad_case(case, component, step), component)
            f_cad, t = _frequencies(cad_mesh, case, component, args.modes)
            row["step"] = {"elements": cad_mesh.n_elements, "max_relative_difference": float(np.abs(f_cad / f_built - 1).max()),
                           "median_relative_difference": float(np.median(np.abs(f_cad / f_built - 1))), "seconds": t}
            for suffix in (".inp", ".bdf"):
                path = write_component_mesh(built_mesh, Path(tmp) / f"{component}{suffix}", units="mm")
                volumes = {"steel": "steel", "lining": "lining"} if component == "shoe" else None
                surfaces = {s: s for s in built_mesh.surfaces}
                if suffix == ".bdf":
                    tag = {k: str(i) for i, k in enumerate([*built_mesh.regions, *built_mesh.surfaces], start=1)}
                    volumes = None if volumes is None else {k: tag[k] for k in volumes}
                    surfaces = {k: tag[k] for k in surfaces}
                read = read_component_mesh(component, MeshSource(path, "mm", volumes, surfaces))
                f_read, t = _frequencies(read, case, component, args.modes)
                row[suffix[1:]] = {"max_relative_difference": float(np.abs(f_read / f_built - 1).max()), "seconds": t}
        coarse_case = with_overrides(case, [SETUP[component][1]])
        f_coarse, _ = _frequencies(mesh_component(coarse_case, component), case, component, args.modes)
        row["refinement_step"] = {"from": SETUP[component][1], "max_relative_change": float(np.abs(f_coarse / f_built - 1).max()),
                                  "median_relative_change": float(np.median(np.abs(f_coarse / f_built - 1)))}
        record[component] = row
        print(component, json.dumps(row), flush=True)
    write_result(RESULTS / "cad_import.json", record)


if __name__ == "__main__":
    main()
