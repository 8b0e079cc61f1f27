"""The disc brake's trusted critical friction against the pad's modulus and the meshes (issue 26).

Run:  python benchmarks/disc_brake.py [--moduli 0.5,0.75,1,1.5,2] [--sizes 0.8] [--chamfers 0.004,0.008]
                                     [--set SECTION.KEY=VALUE] [--json NAME]

Each variant is ``geometry/disc_brake.toml`` with the friction material's modulus across the pad
(``friction_material.youngs_modulus_z``: the pad's FE stiffness across it and its contact springs
k_n = E_pad A_n / h_pad) times a factor, with both mesh sizes times a factor (the nominal pad
modulus), or with a chamfer of the pads' leading and trailing edges, evaluated as ``brakefe
run`` evaluates a case (:func:`brakefe.study.evaluation.evaluate`: the whole brake on its coupled
modes, every instability checked): its headline mu_cr,min, the pair, the squeal frequency, the
pads' phase and the number of converged instabilities. Prints, and writes
``benchmarks/results/disc_brake.json``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from brakefe.params import load_case, with_overrides
from result_file import write_result
from variants import evaluate_variants, machine

RESULTS = Path(__file__).parent / "results"
CASE = Path(__file__).resolve().parents[1] / "geometry" / "disc_brake.toml"


def _values(text: str) -> list[float]:
    return [float(v) for v in text.split(",") if v.strip()]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--moduli", type=_values, default=[0.5, 0.75, 1.0, 1.5, 2.0],
                        help="factors on friction_material.youngs_modulus_z")
    parser.add_argument("--sizes", type=_values, default=[0.8], help="factors on both mesh sizes")
    parser.add_argument("--chamfers", type=_values, default=[], help="pad chamfer lengths [m]")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="SECTION.KEY=VALUE",
                        help="a field of the base case, e.g. friction_material.youngs_modulus_z=7.5e8")
    parser.add_argument("--json", default="disc_brake.json", help="file name under benchmarks/results")
    args = parser.parse_args()
    base = with_overrides(load_case(CASE), args.overrides)
    e0, (d0, p0) = base.friction_material.youngs_modulus_z, (base.mesh.disc_size, base.mesh.pad_size)
    variants = [(f"E_pad x {f:g}", [f"friction_material.youngs_modulus_z={f * e0!r}"]) for f in args.moduli]
    variants += [(f"meshes x {s:g}", [f"mesh.disc_size={s * d0!r}", f"mesh.pad_size={s * p0!r}"]) for s in args.sizes]
    variants += [(f"chamfer {c * 1e3:g} mm", [f"pad.chamfer_length={c!r}"]) for c in args.chamfers]
    machine_text = machine()
    print(machine_text, flush=True)
    rows = evaluate_variants(base, variants)
    write_result(RESULTS / args.json, {"base": args.overrides, "rows": rows})


if __name__ == "__main__":
    main()
