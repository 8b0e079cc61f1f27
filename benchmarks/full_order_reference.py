"""Which nominal instabilities are real? The component-mode model against the full FE system.

Run:  python benchmarks/full_order_reference.py [--coupled 100,150,200,250,300] [--modes 50]

The whole brake (drum + two shoes, lining and support springs on the FE nodes, the default
meshes) is projected on its own lowest real coupled modes at mu = 0 (brakefe.rom.coupled_modes):
a basis that already satisfies the stiff lining coupling, so that it converges in the number of
modes (the run shows it with two basis sizes). Its instabilities over mu in [0, 0.5] are the
reference: the nested bases (the first n coupled modes) show how the default model converges with
its size, each listing its pairs inside its own trust band (half its top frequency). The paper's
component-mode model (``--modes``) is listed beside. Prints where the time goes.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np

from brakefe.analysis.compatibility import PHASE_NAMES
from brakefe.analysis.stability import stability_analysis
from brakefe.fe.mesh import mesh_component
from brakefe.fe.store import get_modes
from brakefe.fom.system import full_order_system
from brakefe.params import Case, with_overrides
from brakefe.rom.coupled_modes import coupled_mode_model, coupled_modes
from brakefe.rom.reductors.component_modes import reduce_components
from brakefe.study.trust import CUTOFF_RULE


def _table(name: str, res, f_max: float | None = None, phases=None) -> None:
    print(f"  {name}: {len(res.instabilities)} merging pairs" + (f", listed up to {f_max:.0f} Hz" if f_max else ""))
    for x in res.instabilities:
        if f_max is None or x.frequency_hz <= f_max:
            phase = "" if phases is None else f"  {PHASE_NAMES[int(phases[x.modes[0] - 1])]}"
            print(f"    modes {x.modes[0]:3d}/{x.modes[1]:3d}  mu_cr {x.mu_cr:.4f}  {x.frequency_hz:7.1f} Hz{phase}")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--coupled", default="100,150,200,250,300")
    parser.add_argument("--modes", default="50")
    parser.add_argument("--f-max", type=float, default=4700.0, help="pairs listed up to [Hz]")
    args = parser.parse_args()
    sizes = [int(v) for v in args.coupled.split(",")]
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}")
    case = Case()
    mu = np.linspace(case.analysis.mu_min, case.analysis.mu_max, case.analysis.mu_steps)
    system = full_order_system(case, {c: mesh_component(case, c) for c in ("drum", "shoe")})
    print(f"full system: {system.n_dofs} free DOFs, assembled in {system.timings['assemble']:.1f} s")
    t0 = time.perf_counter()
    omega2, psi, info = coupled_modes(system, max(sizes))
    f = np.sqrt(np.maximum(omega2, 0)) / (2 * np.pi)
    print(f"{max(sizes)} coupled modes up to {f[-1]:.0f} Hz in {time.perf_counter() - t0:.0f} s "
          f"({', '.join(f'{k} {v:.0f} s' for k, v in info['timings'].items())})")
    for n in sizes:
        # nested: the first n of the coupled modes are the n-mode basis; its trust band ends at
        # half its top frequency (brakefe.study.trust.CUTOFF_RULE)
        model = coupled_mode_model(system, psi[:, :n], info["classes"][:n])
        res = stability_analysis(model, mu)
        _table(f"full system on {n} coupled modes (to {f[n - 1]:.0f} Hz)", res,
               min(args.f_max, CUTOFF_RULE * f[n - 1]), info["classes"][:n])
    for n in (int(v) for v in args.modes.split(",") if v):
        c = with_overrides(case, [f"modal.drum_modes={n}", f"modal.shoe_modes={n}"])
        model = reduce_components(c, {"drum": get_modes(c, "drum"), "shoe": get_modes(c, "shoe")}).model
        res = stability_analysis(model, mu)
        f0 = res.static_frequencies_hz
        band = (f0 > 100) & (f0 < args.f_max)
        k = min(band.sum(), (f > 100).sum())
        err = f0[band][:k] / f[f > 100][:k] - 1
        print(f"  component modes {n}: static frequencies below {args.f_max:.0f} Hz above the "
              f"full system's by {err.min() * 100:.1f} .. {err.max() * 100:.1f} %")
        _table(f"component modes {n} per component", res, args.f_max)


if __name__ == "__main__":
    main()
