"""Scaling of ``brakefe uq`` on the local Dask cluster: one study whose every sample needs a new
FE solve of the whole brake (the lining's radial modulus reaches the coupled modes), on 1 and on
2 workers, each from an empty cache; prints the wall times, the speed-up and the throughput, and
the per-sample costs a cluster estimate uses.

Run:  python benchmarks/uq_scaling.py [--samples 8] [--nominal] [--cluster]

Coarse meshes by default (drum 0.03 m, shoe 0.02 m, 40 x 8 contact grid, 120 coupled modes:
about 10 s a sample); ``--nominal`` uses the default case (about 2 minutes a sample).
``--cluster`` compares the local cluster of 2 workers with ``dask scheduler`` and ``dask worker
--nworkers 2 --nthreads 1`` started as Dask documents them (default, daemonic workers, no setting
of ours), each from an empty cache: the same ``samples.csv``, and the wall times.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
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
    parser.add_argument("--cluster", action="store_true")
    args = parser.parse_args()
    case = Case() if args.nominal else with_overrides(Case(), COARSE)
    # --exact's path: every sample its own FE solve (the parametric basis would make them cheap,
    # benchmarks/parametric_studies.py uq)
    study = Study(case, (parse_vary("lining_material.youngs_modulus_r=normal:2.1e8:1e7"),), args.samples, 1,
                  exact=True)
    print(f"{platform.machine()}, {os.cpu_count()} cores; {'nominal' if args.nominal else 'coarse'} case, "
          f"{args.samples} samples, each a new whole-brake FE solve")
    if args.cluster:
        return cluster(study)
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


def cluster(study: Study) -> None:
    """The study on a local cluster of 2 workers and on a default ``dask worker`` pair."""
    dask = str(Path(sys.executable).with_name("dask"))
    rows, times = {}, {}
    for where in ("local", "dask worker"):
        with tempfile.TemporaryDirectory() as tmp:
            env = {k: v for k, v in os.environ.items() if not k.startswith(("BRAKEFE_", "DASK_"))}
            env["XDG_CACHE_HOME"] = str(Path(tmp) / "home")  # the workers' default cache, empty
            os.environ.pop("BRAKEFE_CACHE_DIR", None)
            os.environ["XDG_CACHE_HOME"] = env["XDG_CACHE_HOME"]
            procs, scheduler = [], None
            if where != "local":
                file = Path(tmp) / "scheduler.json"
                quiet = {"env": env, "stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
                procs.append(subprocess.Popen([dask, "scheduler", "--scheduler-file", str(file), "--port", "0",
                                               "--dashboard-address", "127.0.0.1:0"], **quiet))
                while not (file.exists() and file.stat().st_size):
                    time.sleep(0.1)
                procs.append(subprocess.Popen([dask, "worker", "--scheduler-file", str(file), "--nworkers", "2",
                                               "--nthreads", "1"], **quiet))
                scheduler = json.loads(file.read_text())["address"]
                time.sleep(3.0)  # both workers registered
            try:
                start = time.perf_counter()
                s = run_study(study, Path(tmp) / "uq", workers=None if scheduler else 2, scheduler=scheduler)
                times[where] = time.perf_counter() - start
                rows[where] = (Path(tmp) / "uq" / "samples.csv").read_text()
            finally:
                for p in procs:
                    p.terminate()
                    p.wait(timeout=30)
        print(f"{where}: {times[where]:.1f} s, P(unstable) = {s['probability_unstable']}, failed {s['n_failed']}")
    print(f"same samples.csv on the local cluster and the dask worker pair: {rows['local'] == rows['dask worker']}")


if __name__ == "__main__":
    main()
