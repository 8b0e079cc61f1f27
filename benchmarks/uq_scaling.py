"""Scaling of ``brakefe uq`` on the local Dask cluster: one study whose every sample needs a new
FE solve of the whole brake (the lining's radial modulus reaches the coupled modes), on 1 and on
2 workers, each from an empty cache; prints the wall times, the speed-up and the throughput, and
the per-sample costs a cluster estimate uses.

Run:  python benchmarks/uq_scaling.py [--samples 8] [--coarse | --nominal]

Coarse meshes by default (drum 0.03 m, shoe 0.02 m, 40 x 8 contact grid, 120 coupled modes:
about 10 s a sample); ``--nominal`` uses the default case (about 2 minutes a sample).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import tempfile
import time
from pathlib import Path

from brakefe.params import Case, with_overrides
from brakefe.uq.distributions import parse_vary
from brakefe.uq.study import Study, run_study

COARSE = ["mesh.drum_size=0.03", "mesh.shoe_size=0.02", "contact.n_theta=40", "contact.n_z=8",
          "analysis.full_order_modes=120", "analysis.mu_steps=101"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=8)
    parser.add_argument("--nominal", action="store_true")
    args = parser.parse_args()
    case = Case() if args.nominal else with_overrides(Case(), COARSE)
    study = Study(case, (parse_vary("lining_material.youngs_modulus_r=normal:2.1e8:1e7"),), args.samples, 1)
    print(f"{platform.machine()}, {os.cpu_count()} cores; {'nominal' if args.nominal else 'coarse'} case, "
          f"{args.samples} samples, each a new whole-brake FE solve")
    times = {}
    for workers in (1, 2):
        with tempfile.TemporaryDirectory() as tmp:
            os.environ["BRAKEFE_CACHE_DIR"] = str(Path(tmp) / "cache")
            start = time.perf_counter()
            s = run_study(study, Path(tmp) / "uq", workers=workers)
            times[workers] = time.perf_counter() - start
            rows = (Path(tmp) / "uq" / "samples.csv").read_text()
        print(f"{workers} worker(s): {times[workers]:.1f} s, {args.samples / times[workers] * 3600:.0f} samples/h, "
              f"P(unstable) = {s['probability_unstable']}, failed {s['n_failed']}")
        if workers == 1:
            first = rows
        else:
            print(f"same samples.csv on 1 and 2 workers: {rows == first}")
    print(f"speed-up 2 / 1 workers: {times[1] / times[2]:.2f} (target >= 1.4)")
    print(json.dumps({"per_sample_s_one_worker": times[1] / args.samples,
                      "per_sample_s_two_workers_each": 2 * times[2] / args.samples}))


if __name__ == "__main__":
    main()
