"""The paper's Fig. 6: frequencies (and growth rates) of the modes near 2.1-2.9 kHz versus mu.

Run:  python examples/fig06_friction.py   (nominal case; component modes cached after the first run)
"""

from pathlib import Path

import numpy as np

from brakefe.analysis.stability import stability_analysis
from brakefe.output.plot import plot_mu_sweep
from brakefe.output.tables import stability_text
from brakefe.params import Case
from brakefe.rom.model import model_for_case

case = Case()
model = model_for_case(case)
result = stability_analysis(model, np.linspace(0.0, 0.5, 501))
print(stability_text(result), end="")
out = plot_mu_sweep(result, Path(__file__).with_name("output") / "fig06_friction.png", (2000.0, 3000.0))
print(f"wrote {out}")
