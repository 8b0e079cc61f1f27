"""The paper's Fig. 6: frequencies (and growth rates) of the modes near 2.1-2.9 kHz versus mu.

Run:  python examples/fig06_friction.py [--fast] [--out DIR]   (nominal case; component modes cached
after the first run)
"""

import numpy as np
from common import case, parser

from brakefe.analysis.stability import stability_analysis
from brakefe.output.plot import plot_mu_sweep
from brakefe.output.tables import stability_text
from brakefe.rom.reductors.component_modes import component_reduction

args = parser(__doc__.splitlines()[0]).parse_args()
model = component_reduction(case(args)).model
result = stability_analysis(model, np.linspace(0.0, 0.5, 501))
print(stability_text(result), end="")
out = plot_mu_sweep(result, args.out / "fig06_friction.png", (2000.0, 3000.0))
print(f"wrote {out}")
