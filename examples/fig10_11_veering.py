"""The paper's Figs. 10-11: frequency loci and eigenfunction sensitivities S_rs (Eq. 13) of a
veering and a crossing pair versus the lining stiffness k, found automatically.

Run:  python examples/fig10_11_veering.py [--fast] [--out DIR]
"""

import numpy as np
from common import case, parser
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from brakefe.analysis.sensitivity import classify_near_approaches, eigenvector_sensitivity
from brakefe.analysis.stability import static_order
from brakefe.rom.reductors.component_modes import component_reduction

args = parser(__doc__.splitlines()[0]).parse_args()
model = component_reduction(case(args)).model
ks = np.linspace(0.9, 1.3, 81)
approaches = classify_near_approaches(model, ks, modes=range(15, min(40, model.n + 1)))
for a in approaches:
    print(f"modes {a.modes[0]}/{a.modes[1]}: {a.kind:8s} at k = {a.k:.4f}, gap {a.gap_hz:.3f} Hz")
picks = [next((a for a in approaches if a.kind == kind), None) for kind in ("veering", "crossing")]
fig = Figure(figsize=(10, 7), layout="constrained")
FigureCanvasAgg(fig)
axes = fig.subplots(2, 2)
for col, a in enumerate(picks):
    if a is None:
        continue
    r, s = a.modes
    local = np.linspace(a.k - 0.05, a.k + 0.05, 101)
    f = np.array([np.sqrt(static_order(model.with_parameters(k=k))[0].real[[r - 1, s - 1]]) / (2 * np.pi) for k in local])
    srr, srs = eigenvector_sensitivity(model, local, r, s)
    axes[0, col].plot(local, f)
    axes[0, col].set_title(f"modes {r}/{s}: {a.kind}")
    axes[0, col].set_ylabel("frequency [Hz]")
    axes[1, col].plot(local[1:], srr, label=f"S_{r}{r}")
    axes[1, col].plot(local[1:], srs, label=f"S_{r}{s}")
    axes[1, col].set_xlabel("lining stiffness k")
    axes[1, col].legend()
out = args.out / "fig10_11_veering.png"
out.parent.mkdir(parents=True, exist_ok=True)
fig.savefig(out, dpi=120)
print(f"wrote {out}")
