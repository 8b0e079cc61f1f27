"""Convergence of the instabilities in the contact-mesh density M = n_theta x n_z per shoe.

Run:  python benchmarks/contact_convergence.py [--grids 20x4,40x8,80x16,120x24,160x32]

Nominal case, cached component modes; for each grid: reduced-model assembly time, the CEA over
mu in [0, 0.5] (501 values) and every merging pair below 4 kHz with its mu_cr and squeal
frequency. The default grid must be where mu_cr of every such pair has settled to 5 %.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from brakefe.analysis.stability import stability_analysis
from brakefe.fe.store import get_modes
from brakefe.params import Case, with_overrides
from brakefe.rom.reductors.component_modes import reduce_components


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--grids", default="20x4,40x8,80x16,120x24,160x32")
    parser.add_argument("--fmax", type=float, default=4000.0)
    args = parser.parse_args()
    base = Case()
    drum, shoe = get_modes(base, "drum"), get_modes(base, "shoe")
    mu = np.linspace(0, base.analysis.mu_max, base.analysis.mu_steps)
    results = {}
    print(f"{os.cpu_count()} cores; {drum.n_modes} drum + 2 x {shoe.n_modes} shoe modes")
    for grid in args.grids.split(","):
        nt, nz = (int(v) for v in grid.split("x"))
        case = with_overrides(base, [f"contact.n_theta={nt}", f"contact.n_z={nz}"])
        t0 = time.perf_counter()
        model = reduce_components(case, {"drum": drum, "shoe": shoe}).model
        t1 = time.perf_counter()
        res = stability_analysis(model, mu)
        t2 = time.perf_counter()
        pairs = {i.modes: i for i in res.instabilities if i.frequency_hz < args.fmax}
        results[grid] = pairs
        low = min(pairs.values(), key=lambda i: i.mu_cr, default=None)
        print(f"{grid:>8}: build {t1 - t0:5.2f} s, CEA {t2 - t1:5.2f} s, {len(res.instabilities)} pairs "
              f"(< {args.fmax:.0f} Hz: {len(pairs)}), mu_cr,min = "
              + (f"{low.mu_cr:.4f} ({low.modes[0]}/{low.modes[1]}, {low.frequency_hz:.1f} Hz)" if low else "none"))
    keys = sorted({k for r in results.values() for k in r}, key=lambda k: k[0])
    grids = list(results)
    print("\nmu_cr per pair (below the frequency limit); '-' = stable on that grid")
    print(f"{'pair':>9} " + " ".join(f"{g:>10}" for g in grids))
    for key in keys:
        cells = [f"{results[g][key].mu_cr:10.4f}" if key in results[g] else f"{'-':>10}" for g in grids]
        f = next(results[g][key].frequency_hz for g in grids if key in results[g])
        print(f"{key[0]:>4}/{key[1]:<4} " + " ".join(cells) + f"   ({f:.0f} Hz)")


if __name__ == "__main__":
    main()
