"""The paper's Fig. 9 (and Fig. 12 with --kh 6.5e6): statically coupled frequencies and mu_cr,min
versus the lining stiffness k of Eq. 12, with the responsible pair named at every k.

Run:  python examples/fig09_lining_stiffness.py [--kh 6.5e6] [--fast] [--out DIR]
"""

import numpy as np
from common import case, parser

from brakefe.analysis.sweeps import stiffness_sweep
from brakefe.output.plot import plot_stiffness_map
from brakefe.rom.reductors.component_modes import component_reduction

p = parser(__doc__.splitlines()[0])
p.add_argument("--kh", type=float, default=0.0, help="hydraulic cylinder stiffness [N/m]")
args = p.parse_args()
model = component_reduction(case(args)).model.with_parameters(k_h=args.kh)
ks = np.linspace(0.9, 1.3, 11 if args.fast else 41)
sweep = stiffness_sweep(model, "lining_stiffness", ks, np.linspace(0.0, 0.5, 101))
for k, m, (i, j), f in zip(ks, sweep.mu_cr_min, sweep.pairs, sweep.squeal_hz):
    print(f"k = {k:.3f}: " + ("stable" if np.isnan(m) else f"mu_cr,min = {m:.4f}, modes {i}/{j}, {f:.0f} Hz"))
name = "fig09_lining_stiffness.png" if args.kh == 0 else f"fig12_lining_stiffness_kh{args.kh:.3g}.png"
out = plot_stiffness_map(sweep, args.out / name, (2000.0, 3000.0))
print(f"wrote {out}")
