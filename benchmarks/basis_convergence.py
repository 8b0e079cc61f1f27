"""Convergence of the nominal instabilities in the number of retained component modes.

Run:  python benchmarks/basis_convergence.py [--modes 50,80,120]

For each basis size (the same number of drum and shoe modes), the nominal reduced model is
rebuilt and analysed over mu in [0, 0.5]; each merging pair's mu_cr and squeal frequency are
tabulated side by side. A pair that moves or vanishes as modes are added is a modal-truncation
artifact.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from brakefe.analysis.stability import stability_analysis
from brakefe.params import Case, with_overrides
from brakefe.rom.reductors.component_modes import component_reduction


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--modes", default="50,80,120")
    args = parser.parse_args()
    sizes = [int(v) for v in args.modes.split(",")]
    mu = np.linspace(0, 0.5, 501)
    tables = {}
    for n in sizes:
        case = with_overrides(Case(), [f"modal.drum_modes={n}", f"modal.shoe_modes={n}"])
        t0 = time.perf_counter()
        reduction = component_reduction(case)
        model = reduction.model
        drum, shoe = (reduction.reconstruction.modes[c] for c in ("drum", "shoe"))
        res = stability_analysis(model, mu)
        f0 = res.static_frequencies_hz
        tables[n] = res
        print(f"{n} modes per component (drum to {drum.frequencies_hz[-1]:.0f} Hz, shoe to "
              f"{shoe.frequencies_hz[-1]:.0f} Hz), {time.perf_counter() - t0:.0f} s")
        for ins in res.instabilities:
            i, j = ins.modes
            print(f"   {i:>4}/{j:<4} f0 = {f0[i - 1]:7.1f} / {f0[j - 1]:7.1f} Hz  mu_cr = {ins.mu_cr:.4f}"
                  f"  f = {ins.frequency_hz:7.1f} Hz")
    print("\nmatched by squeal frequency (within 2 %):")
    base = tables[sizes[0]].instabilities
    for ins in base:
        cells = []
        for n in sizes[1:]:
            near = [x for x in tables[n].instabilities
                    if abs(x.frequency_hz - ins.frequency_hz) < 0.02 * ins.frequency_hz]
            best = min(near, key=lambda x: abs(x.frequency_hz - ins.frequency_hz), default=None)
            cells.append("-" if best is None else f"{best.mu_cr:.4f} @ {best.frequency_hz:.0f} Hz ({best.modes[0]}/{best.modes[1]})")
        print(f"  {ins.modes[0]}/{ins.modes[1]} {ins.mu_cr:.4f} @ {ins.frequency_hz:.0f} Hz  ->  " + "  |  ".join(cells))


if __name__ == "__main__":
    main()
