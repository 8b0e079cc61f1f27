"""Where the time of the whole-brake eigen-solve goes: factorisation, block Lanczos, refinement.

Run:  python benchmarks/bench_eigen.py [--modes 200] [--solver pardiso|superlu] [--whole] [--arpack]

Builds the nominal whole brake at the default meshes (drum clamped, two free shoes, lining,
hydraulic and backing-plate springs: 343,752 DOFs) and computes its lowest coupled modes at
mu = 0 as ``brakefe run`` does (:func:`brakefe.rom.coupled_modes.coupled_modes`: the two half-turn
classes, block Lanczos on each); ``--whole`` solves the unsplit system instead. Prints assembly,
factorisation, Lanczos and refinement times, the number of solved right-hand sides and the peak
resident memory. ``--arpack`` also runs scipy's single-vector ``eigsh`` on the unsplit system with
the same factorisation and prints the largest relative frequency difference (an independent check
of the block method and of the split).
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import time

import numpy as np
import scipy.sparse.linalg as spla


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--modes", type=int, default=200)
    parser.add_argument("--solver", default="auto", choices=["auto", "pardiso", "superlu"])
    parser.add_argument("--whole", action="store_true", help="no half-turn split")
    parser.add_argument("--arpack", action="store_true")
    args = parser.parse_args()
    os.environ["BRAKEFE_SOLVER"] = args.solver
    from brakefe.fe.mesh import mesh_component
    from brakefe.fe.modal import solve_modes
    from brakefe.fe.solver import factorise
    from brakefe.fom.system import full_order_system
    from brakefe.params import Case
    from brakefe.rom.coupled_modes import REFERENCE_TOL, coupled_modes

    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}")
    case = Case()
    t0 = time.perf_counter()
    drum, shoe = mesh_component(case, "drum"), mesh_component(case, "shoe")
    t_mesh = time.perf_counter() - t0
    system = full_order_system(case, {"drum": drum, "shoe": shoe})
    print(f"whole brake: {system.n_dofs} DOFs, mesh {t_mesh:.1f} s, assemble {system.timings['assemble']:.1f} s")
    t0 = time.perf_counter()
    if args.whole:
        omega2, psi, info = solve_modes(system.stiffness(0.0), system.mass, args.modes, semidefinite=True,
                                        tol=REFERENCE_TOL)
    else:
        omega2, psi, info = coupled_modes(system, args.modes)
    total = time.perf_counter() - t0
    f = np.sqrt(np.maximum(omega2, 0)) / (2 * np.pi)
    tm = info["timings"]
    print(f"{args.modes} modes to {f[-1]:.0f} Hz, solver {info['solver']}: factorise {tm['factorise']:.1f} s, "
          f"lanczos {tm['lanczos']:.1f} s ({info['n_solves']} right-hand sides), refine {tm['refine']:.1f} s, "
          f"total {total:.1f} s, peak RSS {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6:.2f} GB")
    if args.arpack:
        k, m = system.stiffness(0.0), system.mass
        shift = -1e-7 * float(np.median(k.diagonal() / m.diagonal()))
        op, _ = factorise(k - shift * m)
        t0 = time.perf_counter()
        vals = spla.eigsh(k, k=args.modes, M=m, sigma=shift, which="LM", OPinv=op,
                          tol=1e-10, return_eigenvectors=False)
        fa = np.sqrt(np.maximum(np.sort(vals), 0)) / (2 * np.pi)
        elastic = fa > 1.0
        print(f"ARPACK eigsh on the same factorisation: {time.perf_counter() - t0:.1f} s; "
              f"max relative frequency difference {np.max(np.abs(f[elastic] / fa[elastic] - 1)):.2e}")


if __name__ == "__main__":
    main()
