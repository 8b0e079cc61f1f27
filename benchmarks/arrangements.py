"""The shoe arrangements (``placement.arrangement``) in both rotation directions (issue 24).

Run:  python benchmarks/arrangements.py [--nominal]

Each arrangement's example case (``geometry/huang2006.toml`` for duo-duplex with the example
cases' ASSUMED supports; ``geometry/leading_trailing.toml``, ``duplex.toml``, ``duo_servo.toml``)
on the slow tests' coarse whole brake (``--nominal``: default meshes), turning ccw and cw,
evaluated as ``brakefe run`` evaluates a case: the headline (pair, mu_cr,min, frequency), the
number of converged instabilities, the lowest onset of any instability, and the time. Prints, and
writes ``benchmarks/results/arrangements[_nominal].json``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

from brakefe.params import load_case, with_overrides
from brakefe.study.evaluation import evaluate
from brakefe.study.stage import model_stage
from result_file import write_result

from lining_profiles import COARSE  # noqa: E402  (the slow tests' coarse whole brake)

RESULTS = Path(__file__).parent / "results"
GEOMETRY = Path(__file__).parents[1] / "geometry"
CASES = {"duo-duplex": "leading_trailing.toml", "leading-trailing": "leading_trailing.toml",
         "duplex": "duplex.toml", "duo-servo": "duo_servo.toml"}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--nominal", action="store_true", help="default meshes instead of the coarse ones")
    args = parser.parse_args()
    machine = f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"
    print(machine, "nominal" if args.nominal else "coarse", flush=True)
    rows = []
    for arrangement, file in CASES.items():
        for rotation in ("ccw", "cw"):
            case = with_overrides(load_case(GEOMETRY / file), ([] if args.nominal else COARSE)
                                  + [f"placement.arrangement={arrangement}", f"placement.rotation={rotation}"])
            t0 = time.perf_counter()
            result = evaluate(case, model_stage(case))
            top = result.headline
            rows.append({"arrangement": arrangement, "rotation": rotation,
                         "headline": None if top is None else {"modes": top["modes"], "mu_cr": top["mu_cr"],
                                                               "frequency_hz": top["frequency_hz"]},
                         "converged": len(result.converged),
                         "lowest_onset": min((r["mu_cr"] for r in result.checks.rows), default=None),
                         "seconds": time.perf_counter() - t0})
            print(json.dumps(rows[-1]), flush=True)
    write_result(RESULTS / ("arrangements_nominal.json" if args.nominal else "arrangements.json"), {"rows": rows})


if __name__ == "__main__":
    main()
