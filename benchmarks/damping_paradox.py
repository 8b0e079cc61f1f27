"""Does damping destabilise the nominal brake? mu_cr,min on the whole brake's coupled modes (the
default) and on the paper's basis (50 + 2 x 50 modes), with modal damping on the drum only, the
shoes only, both, and with a falling friction law; and (``--table friction_law``) mu_cr,min
against the slope of the friction law mu(v) = mu phi(v) (d mu / d v = mu phi'(V), zero without
friction) beside the absolute slope of the earlier model (the same d mu / d v at every mu).

Run:  python benchmarks/damping_paradox.py [--basis whole_brake|paper] [--table paradox|friction_law]
(default: both bases, both tables)

Counted as ``brakefe run`` counts (trust band, gap rule), on the nominal friction grid. The rows
are the README's "destabilisation paradox on the nominal brake" and "friction law" tables. The
slope table takes the cached nominal model with the damping terms of the case and sets the slope
(no FE work after the first run): 1 % modal damping of drum and shoes, 0.5 MPa, 10 m/s.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from brakefe.analysis.stability import stability_analysis
from brakefe.params import Case, with_overrides
from brakefe.study.stage import model_stage
from brakefe.study.trust import GAP_RULE

ROWS = [
    ("undamped", []),
    ("drum 1 %", ["damping.drum_modal_ratio=0.01"]),
    ("shoes 1 %", ["damping.shoe_modal_ratio=0.01"]),
    ("shoes 0.1 %", ["damping.shoe_modal_ratio=0.001"]),
    ("drum and shoes 1 %", ["damping.drum_modal_ratio=0.01", "damping.shoe_modal_ratio=0.01"]),
    ("drum and shoes 1 %, dmu/dv = -0.005 mu s/m, p = 0.5 MPa, V = 10 m/s",
     ["damping.drum_modal_ratio=0.01", "damping.shoe_modal_ratio=0.01", "damping.friction_slope_per_mu=-0.005",
      "damping.lining_pressure=5e5", "damping.sliding_speed=10"]),
    ("drum and shoes 1 %, absolute dmu/dv = -0.001 s/m, p = 0.5 MPa, V = 10 m/s",
     ["damping.drum_modal_ratio=0.01", "damping.shoe_modal_ratio=0.01", "damping.friction_law=absolute_slope",
      "damping.friction_velocity_slope=-0.001", "damping.lining_pressure=5e5", "damping.sliding_speed=10"]),
]


BASES = {"whole_brake": ["analysis.basis=whole_brake"],
         "paper": ["analysis.basis=paper", "analysis.full_order_modes=0"]}


def table(basis: str) -> None:
    """Print the rows on one basis."""
    base = with_overrides(Case(), BASES[basis])
    mu = np.linspace(base.analysis.mu_min, base.analysis.mu_max, base.analysis.mu_steps)
    print(f"\n{basis}\n{'damping':<70} {'mu_cr,min':>9} {'modes':>7} {'f [Hz]':>7}")
    for label, sets in ROWS:
        print(f"{label:<70} {_onset(model_stage(with_overrides(base, sets)), mu)}")


#: The damping of the slope table, and its slopes: phi'(V) [s/m] of the linear law, d mu / d v [s/m]
#: of the absolute one.
SLOPE_DAMPING = ["damping.drum_modal_ratio=0.01", "damping.shoe_modal_ratio=0.01", "damping.lining_pressure=5e5",
                 "damping.sliding_speed=10"]
PER_MU = [0.0, -0.005, -0.01, -0.02, -0.05, -0.1]
ABSOLUTE = [0.0, -0.001, -0.002, -0.003, -0.005, -0.01]


def _onset(st, mu) -> str:
    res = stability_analysis(st.model, mu, first_only=True, f_max=st.band_hz[1], min_gap=GAP_RULE)
    x = res.instabilities[0] if res.instabilities else None
    if x is None:
        return "stable"
    pair = f"{x.modes[0]}" if x.modes[0] == x.modes[1] else f"{x.modes[0]}/{x.modes[1]}"
    return f"{x.mu_cr:.4f} {pair:>7} {x.frequency_hz:6.0f} Hz"


def slope_table(basis: str) -> None:
    """Print mu_cr,min against both forms of the slope on one basis."""
    base = with_overrides(Case(), BASES[basis] + SLOPE_DAMPING)
    mu = np.linspace(base.analysis.mu_min, base.analysis.mu_max, base.analysis.mu_steps)
    st = model_stage(base)
    print(f"\n{basis}: phi'(V) [s/m per unit mu] -> mu_cr,min | d mu/dv [s/m] (absolute) -> mu_cr,min")
    for per_mu, absolute in zip(PER_MU, ABSOLUTE):
        t0 = time.perf_counter()
        new, old = _onset(st.with_parameters(dphi_dv=per_mu), mu), _onset(st.with_parameters(dmu_dv=absolute), mu)
        print(f"  {per_mu:8.3f}: {new:<28} | {absolute:8.3f}: {old:<28} ({time.perf_counter() - t0:.1f} s)",
              flush=True)


TABLES = {"paradox": table, "friction_law": slope_table}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--basis", choices=sorted(BASES), action="append")
    parser.add_argument("--table", choices=sorted(TABLES), action="append")
    args = parser.parse_args()
    for name in args.table or list(TABLES):
        for basis in args.basis or list(BASES):
            TABLES[name](basis)


if __name__ == "__main__":
    main()
