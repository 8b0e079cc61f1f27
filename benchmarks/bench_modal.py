"""Component modal analysis at the default meshes: time per stage, peak memory, and CalculiX.

Run:  python benchmarks/bench_modal.py [--case geometry/disc_brake.toml] [--components disc,pad] [--no-ccx]

For each component: mesh, assemble, factorise, Lanczos, with wall times and the process's peak
resident memory; then the identical mesh is solved by CalculiX (ccx, C3D10, *FREQUENCY) and the
frequencies are compared, both with brakefe's default mass quadrature (14 points) and with
CalculiX's own 4-point rule (like for like). Needs ``apt-get install calculix-ccx``.
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from calculix import run_ccx  # noqa: E402

from brakefe.fe.elasticity import assemble  # noqa: E402
from brakefe.fe.mesh import mesh_component  # noqa: E402
from brakefe.fe.modal import component_materials, rigid_body_modes, solve_modes  # noqa: E402
from brakefe.fe.components import case_components, component as describe  # noqa: E402
from brakefe.params import Case, load_case  # noqa: E402
from result_file import write_result  # noqa: E402


def _peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def bench(component: str, case: Case, ccx: bool) -> dict:
    n_modes, clamp = describe(component).n_modes(case), describe(component).clamp
    out: dict = {"component": component}
    t = time.perf_counter()
    mesh = mesh_component(case, component)
    out["mesh_s"] = time.perf_counter() - t
    out["n_nodes"], out["n_dofs"] = mesh.n_nodes, 3 * mesh.n_nodes
    materials = component_materials(case, component)
    results = {}
    for rule, order in (("mass14", 5), ("mass4", 2)):
        t = time.perf_counter()
        k, m = assemble(mesh, materials, mass_order=order)
        assemble_s = time.perf_counter() - t
        rigid = None if clamp else rigid_body_modes(mesh.nodes, m)
        omega2, _, info = solve_modes(k, m, n_modes, free=mesh.free_dofs(clamp), rigid=rigid)
        results[rule] = np.sqrt(np.maximum(omega2, 0)) / (2 * np.pi)
        if rule == "mass14":
            out.update(assemble_s=assemble_s, **{f"{k}_s": v for k, v in info["timings"].items()})
            out["solver"] = info["solver"]
            out["brakefe_total_s"] = assemble_s + sum(info["timings"].values())
    out["peak_rss_mb"] = _peak_mb()
    out["frequencies_hz"] = results["mass14"].tolist()
    if ccx:
        with tempfile.TemporaryDirectory() as tmp:
            f_ccx, wall = run_ccx(mesh, case, Path(tmp), n_modes, clamp)
        out["ccx_s"] = wall
        out["ccx_frequencies_hz"] = f_ccx.tolist()
        for rule, f in results.items():
            elastic = f[6:] if clamp is None else f  # ccx skips a free body's rigid modes
            n = min(len(elastic), len(f_ccx))
            rel = np.abs(elastic[:n] - f_ccx[:n]) / f_ccx[:n]
            out[f"max_rel_diff_{rule}"] = float(rel.max())
            out["n_compared"] = n
        out["time_ratio_brakefe_over_ccx"] = out["brakefe_total_s"] / wall
    return out


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--case", type=Path, default=None, help="case file (default: the paper's nominal case)")
    parser.add_argument("--components", default=None, help="comma-separated (default: the case's)")
    parser.add_argument("--no-ccx", action="store_true")
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args()
    case = Case() if args.case is None else load_case(args.case)
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}")
    rows = []
    for component in (args.components.split(",") if args.components else case_components(case)):
        r = bench(component, case, not args.no_ccx)
        rows.append(r)
        print(f"\n{component}: {r['n_nodes']} nodes, {r['n_dofs']} DOFs ({r['solver']})")
        for key in ("mesh_s", "assemble_s", "factorise_s", "lanczos_s", "refine_s", "brakefe_total_s", "ccx_s"):
            if key in r:
                print(f"  {key:18s} {r[key]:8.2f}")
        print(f"  peak RSS           {r['peak_rss_mb']:8.0f} MB")
        if "ccx_s" in r:
            print(f"  max |f - f_ccx| / f_ccx: {r['max_rel_diff_mass14']:.2e} (14-pt mass), "
                  f"{r['max_rel_diff_mass4']:.2e} (4-pt mass, as ccx)")
            print(f"  time brakefe / ccx: {r['time_ratio_brakefe_over_ccx']:.2f}")
    if args.json:
        write_result(args.json, {"rows": rows})


if __name__ == "__main__":
    main()
