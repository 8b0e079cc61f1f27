"""Onsets and ends of the damped analysis where a merged pair splits and the next merges within a
narrow stable gap: random models (the suite's ``tests/conftest.py::random_model``) scanned
for gaps below a width, each analysed on several friction grids and compared with an independent
count of growing roots (the suite's ``tests/test_damping.py::_counted_boundaries``).

Run:  python benchmarks/damped_gaps.py [--seeds 0:1500] [--gap 3e-3]

Each case is counted as *misplaced* where a reported onset or end is no transition of the count
(the defect of the issue: an onset inside a stable gap), and as *unresolved* where the count has
transitions the analysis does not report, all of them within one friction step of another
transition (an interval of flutter, or a stable gap, shorter than the grid's step: no grid value
samples it). Prints the cases and the totals: the README's "every boundary is verified" figures.
"""

from __future__ import annotations

import argparse
import platform
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from conftest import random_model as _random_model  # noqa: E402
from test_damping import _counted_boundaries, _damped  # noqa: E402

from brakefe.affine import Term  # noqa: E402
from brakefe.analysis.damped import damped_stability  # noqa: E402

GRIDS = (201, 137, 173, 251, 101, 161, 301)


def reported(model, steps: int) -> list[tuple[float, int]]:
    """The damped analysis' onsets (+1) and ends (-1) on ``steps`` friction values in [0, 1]."""
    found = damped_stability(model, np.linspace(0.0, 1.0, steps), workers=1)
    return sorted([(x.mu_cr, 1) for x in found.instabilities if x.mu_cr > 0]
                  + [(x.mu_end, -1) for x in found.instabilities if x.mu_end is not None])


def _gaps(counted: list[tuple[float, int]]) -> list[float]:
    """Widths of the stable gaps between an end and the next onset."""
    return [b[0] - a[0] for a, b in zip(counted, counted[1:]) if a[1] < 0 < b[1]]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="0:1500", help="START:STOP of the seeds scanned")
    parser.add_argument("--gap", type=float, default=3e-3, help="widest stable gap kept")
    args = parser.parse_args()
    lo, hi = (int(v) for v in args.seeds.split(":"))
    print(f"{platform.machine()}; seeds {lo}-{hi}, n = 4..7, gaps below {args.gap:g}, grids {GRIDS}")
    start, cases, wrong = time.perf_counter(), 0, [0, 0]
    for n in (4, 5, 6, 7):
        for seed in range(lo, hi):
            model = _damped(_random_model(n, seed), Term("damping", np.zeros((n, n))))
            gaps = _gaps(_counted_boundaries(model, points=2001))  # a first look, 5e-4 apart
            if not gaps or min(gaps) > args.gap:
                continue
            counted = _counted_boundaries(model, points=10001)
            gaps = _gaps(counted)
            if not gaps:
                continue
            for steps in GRIDS:
                cases += 1
                got = reported(model, steps)
                misplaced = [(v, k) for v, k in got if not any(abs(v - c) <= 1e-8 and k == q for c, q in counted)]
                missed = [(c, q) for c, q in counted if not any(abs(v - c) <= 1e-8 and k == q for v, k in got)]
                step = 1.0 / (steps - 1)
                short = all(any(0 < abs(c - d) < step for d, _ in counted) for c, _ in missed)
                if misplaced or missed:
                    wrong[0] += bool(misplaced)
                    wrong[1] += bool(missed) and short and not misplaced
                    print(f"  n {n} seed {seed} (gap {min(gaps):.2e}) on {steps} points: "
                          + (f"misplaced {[(round(v, 7), k) for v, k in misplaced]} " if misplaced else "")
                          + (f"unreported {[(round(v, 7), k) for v, k in missed]}"
                             + (" (within one step of another)" if short else "") if missed else ""), flush=True)
    print(f"{cases} model/grid cases: {wrong[0]} with a misplaced onset or end, {wrong[1]} with only boundaries "
          f"closer than one friction step unreported ({time.perf_counter() - start:.0f} s)")


if __name__ == "__main__":
    main()
