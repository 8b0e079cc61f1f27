"""Does damping destabilise the nominal brake? mu_cr,min on the whole brake's coupled modes (the
default) and on the paper's basis (50 + 2 x 50 modes), with modal damping on the drum only, the
shoes only, both, and with a falling friction law.

Run:  python benchmarks/damping_paradox.py [--basis whole_brake|paper]  (default: both)

Counted as ``brakefe run`` counts (trust band, gap rule), on the nominal friction grid. The rows
are the README's "destabilisation paradox on the nominal brake" table.
"""

from __future__ import annotations

import argparse

import numpy as np

from brakefe.analysis.stability import stability_analysis
from brakefe.model_stage import model_stage
from brakefe.params import Case, with_overrides
from brakefe.trust import GAP_RULE

ROWS = [
    ("undamped", []),
    ("drum 1 %", ["damping.drum_modal_ratio=0.01"]),
    ("shoes 1 %", ["damping.shoe_modal_ratio=0.01"]),
    ("shoes 0.1 %", ["damping.shoe_modal_ratio=0.001"]),
    ("drum and shoes 1 %", ["damping.drum_modal_ratio=0.01", "damping.shoe_modal_ratio=0.01"]),
    ("drum and shoes 1 %, dmu/dv = -0.001 s/m, p = 0.5 MPa, V = 10 m/s",
     ["damping.drum_modal_ratio=0.01", "damping.shoe_modal_ratio=0.01", "damping.friction_velocity_slope=-0.001",
      "damping.lining_pressure=5e5", "damping.sliding_speed=10"]),
]


BASES = {"whole_brake": ["analysis.basis=whole_brake"],
         "paper": ["analysis.basis=paper", "analysis.full_order_modes=0"]}


def table(basis: str) -> None:
    """Print the rows on one basis."""
    base = with_overrides(Case(), BASES[basis])
    mu = np.linspace(base.analysis.mu_min, base.analysis.mu_max, base.analysis.mu_steps)
    print(f"\n{basis}\n{'damping':<70} {'mu_cr,min':>9} {'modes':>7} {'f [Hz]':>7}")
    for label, sets in ROWS:
        st = model_stage(with_overrides(base, sets))
        res = stability_analysis(st.model, mu, first_only=True, f_max=st.band_hz[1], min_gap=GAP_RULE)
        x = res.instabilities[0] if res.instabilities else None
        print(f"{label:<70} " + ("stable" if x is None else
                                 f"{x.mu_cr:9.4f} {x.modes[0]:>3}/{x.modes[1]:<3} {x.frequency_hz:7.0f}"))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--basis", choices=sorted(BASES), action="append")
    for basis in parser.parse_args().basis or list(BASES):
        table(basis)


if __name__ == "__main__":
    main()
