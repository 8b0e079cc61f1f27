"""The analytic onset sensitivity d mu_cr / dk of the nominal brake's converged pairs against the
slope of refined onsets at k +- h (the same pair followed by its squeal frequency).

Run:  python benchmarks/onset_sensitivity.py [--h 0.02]

Measured 2026-12-15 (x86_64, 2 cores; the default whole-brake model, cached), every pair in the
trust band: the four converged ones (40/41 -0.7059 vs -0.7060, 31/33 -0.2172 / -0.2175, 37/38
1.1312 / 1.1316, 68/69 -0.6150 / -0.6154 with h = 0.02; 40/41 is the slope of the
lining-stiffness map between k = 0.98 and 1.02) and the flagged ones within 0.8 %, but 49/50
(static gap 1.2 Hz): 8.565 analytic, -0.567 with h = 0.02, 8.564 with h = 0.002 -- its onset
turns within the step, which the derivative sees and a coarse slope does not.
"""

from __future__ import annotations

import argparse

import numpy as np

from brakefe.analysis.sensitivity import onset_derivative
from brakefe.analysis.stability import stability_analysis
from brakefe.params import Case
from brakefe.study.stage import model_stage
from brakefe.study.trust import CUTOFF_RULE


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--h", type=float, default=0.02, help="half step of k for the slope")
    args = parser.parse_args()
    st = model_stage(Case())
    model, mu = st.model, np.linspace(0, 0.5, 501)
    band = CUTOFF_RULE * st.top_hz
    base = stability_analysis(model, mu)

    def onset(k: float, x) -> float:
        res = stability_analysis(model, mu, k=k)
        return min(res.instabilities, key=lambda y: abs(y.frequency_hz / x.frequency_hz - 1)
                   + abs(y.mu_cr - x.mu_cr)).mu_cr

    print(f"{'pair':>8} {'mu_cr':>8} {'f [Hz]':>7} {'analytic':>10} {'slope':>10}")
    for x in (y for y in base.instabilities if y.frequency_hz <= band):
        a = onset_derivative(model, x.mu_cr, x.frequency_hz, "k")
        slope = (onset(1 + args.h, x) - onset(1 - args.h, x)) / (2 * args.h)
        print(f"{x.modes[0]:>3}/{x.modes[1]:<4} {x.mu_cr:8.4f} {x.frequency_hz:7.0f} {a:10.4f} {slope:10.4f}")


if __name__ == "__main__":
    main()
