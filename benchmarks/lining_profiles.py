"""The trusted critical friction against the lining's profile: chamfer length and a slot (issue 24).

Run:  python benchmarks/lining_profiles.py [--coarse] [--chamfers 0,0.005,0.01,0.015,0.02]
                                           [--slots 0.005,0.01] [--angle 25]

Each variant is the nominal case (``--coarse``: the slow tests' coarse whole brake) with
``lining.chamfer_length`` (at ``lining.chamfer_angle_deg``) or a centre slot of
``lining.slot_width``, evaluated as ``brakefe run`` evaluates a case
(:func:`brakefe.study.evaluation.evaluate`: the whole brake on its coupled modes, every
instability checked): its headline mu_cr,min, the pair, the squeal frequency and the number of
converged instabilities. Each variant's shoe is meshed and its coupled modes solved anew (the
profile changes the shoe's FE lining and the springs). Prints, and writes
``benchmarks/results/lining_profiles[_coarse].json``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from brakefe.params import Case, with_overrides
from result_file import write_result
from variants import evaluate_variants, machine

RESULTS = Path(__file__).parent / "results"
#: The slow tests' coarse whole brake (tests/test_pipeline.py WHOLE_RUN).
COARSE = ["mesh.drum_size=0.03", "mesh.shoe_size=0.02", "modal.drum_modes=16", "modal.shoe_modes=16",
          "contact.n_theta=40", "contact.n_z=8", "analysis.mu_steps=201", "analysis.k_sweep_steps=4",
          "analysis.sweep_mu_steps=21", "analysis.basis_check_modes=24", "analysis.full_order_modes=120"]


def _values(text: str) -> list[float]:
    return [float(v) for v in text.split(",") if v.strip()]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--coarse", action="store_true", help="the coarse whole brake instead of the nominal one")
    parser.add_argument("--chamfers", type=_values, default=[0.0, 0.005, 0.01, 0.015, 0.02],
                        help="chamfer lengths [m]")
    parser.add_argument("--slots", type=_values, default=[0.005, 0.01], help="centre slot widths [m]")
    parser.add_argument("--angle", type=float, default=25.0, help="chamfer angle [deg]")
    args = parser.parse_args()
    base = with_overrides(Case(), COARSE) if args.coarse else Case()
    variants = [(f"chamfer {c * 1e3:g} mm", [f"lining.chamfer_length={c!r}", f"lining.chamfer_angle_deg={args.angle!r}"])
                for c in args.chamfers]
    variants += [(f"slot {w * 1e3:g} mm", [f"lining.slot_width={w!r}"]) for w in args.slots]
    machine_text = machine()
    print(machine_text, "coarse" if args.coarse else "nominal", flush=True)
    rows = evaluate_variants(base, variants)
    name = "lining_profiles_coarse.json" if args.coarse else "lining_profiles.json"
    write_result(RESULTS / name, {"rows": rows})


if __name__ == "__main__":
    main()
