"""Which predicted instabilities really squeal: transients of the reduced brake (issue 27).

Run:  python benchmarks/transient.py [--coarse] [--mu 0.3,0.45] [--duration 0.2] [--basis paper]
             [--method ETD4] [--step S] [--check-step] [--workers K] [--tag NAME]

The damped nominal brake (brake pressure 0.5 MPa, sliding speed 8 m/s, modal ratios 0.2 %,
falling friction -0.005 mu s/m: the README's damping example) at each friction value, from a
seeded perturbation of 1e-3 of the lift-off opening, one transient per core. ``--coarse`` runs
the suite's coarse paper model (meshes 20 / 12 mm, 20 modes each, 48 x 8 contact elements)
instead. Prints, per mu, what the transient reached, its dominant frequency beside the CEA's
unstable roots with their fitted and predicted growth rates and energy shares, and the time;
writes ``benchmarks/results/transient[_coarse].json``.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

from brakefe.analysis.transient import METHODS, transient_study
from brakefe.params import Case, with_overrides
from brakefe.study.stage import model_stage
from result_file import write_result

DAMPING = ["damping.drum_modal_ratio=0.002", "damping.shoe_modal_ratio=0.002", "damping.friction_slope_per_mu=-0.005",
           "damping.lining_pressure=5e5", "damping.sliding_speed=8"]
COARSE = ["mesh.drum_size=0.02", "mesh.shoe_size=0.012", "modal.drum_modes=20", "modal.shoe_modes=20",
          "contact.n_theta=48", "contact.n_z=8", "analysis.basis=paper", "analysis.full_order_modes=0"]


def _line(s) -> str:
    return (f"{s.state}, dominant {s.dominant_frequency_hz:.0f} Hz, opening up to {s.max_opening:.2f} x lift-off, "
            f"{100 * s.open_fraction.mean():.1f} % open, rotor {s.rms_rotor_velocity:.4f} m/s RMS, "
            f"~{s.sound_power_level_db:.1f} dB (estimate)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--coarse", action="store_true", help="the suite's coarse paper model")
    parser.add_argument("--basis", choices=("whole_brake", "paper"), default="whole_brake")
    parser.add_argument("--mu", default="0.3,0.45", help="friction values MU[,MU...]")
    parser.add_argument("--duration", type=float, default=0.2, help="simulated time [s]")
    parser.add_argument("--method", choices=METHODS, default="ETD4")
    parser.add_argument("--step", type=float, default=None, help="ETD4's step [s] (default: the output interval)")
    parser.add_argument("--check-step", action="store_true",
                        help="run each mu again at half the step and print what changes (the step's error)")
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--tag", default="", help="suffix of the results file")
    args = parser.parse_args()
    mus = [float(v) for v in args.mu.split(",")]
    extra = COARSE if args.coarse else ([] if args.basis == "whole_brake" else ["analysis.basis=paper"])
    case = with_overrides(Case(), [*DAMPING, *extra])
    t0 = time.perf_counter()
    st = model_stage(case)
    t_model = time.perf_counter() - t0
    rate = 4.0 * st.top_hz
    t0 = time.perf_counter()
    found = transient_study(st.reduction, case, mus, args.duration, rate, method=args.method, workers=args.workers,
                            step=args.step)
    t_runs = time.perf_counter() - t0
    machine = f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"
    print(f"{machine}; {st.basis} basis, {st.model.n} coordinates, {st.reduction.contact.grid.area.size} contact "
          f"elements; model {t_model:.1f} s (cache), {len(mus)} transients of {args.duration} s in {t_runs:.1f} s "
          f"({args.method})")
    out = []
    for run, s in found:
        print(f"mu = {s.mu}: {_line(s)}, {run.stats['nfev']} right-hand sides"
              + (f", step {1e6 * run.stats['step_s']:.2f} us" if "step_s" in run.stats else ""))
        for m in s.modes:
            print(f"    CEA {m['frequency_hz']:7.1f} Hz  growth {m['cea_growth_rate']:8.2f} 1/s  fitted "
                  f"{m['linear_growth_rate']:8.2f}  energy {100 * m['energy_share']:5.1f} %")
        out.append({**s.record(), "integrator": run.stats})
    checks = None
    if args.check_step:
        steps = [run.stats.get("step_s", 1.0 / rate) for run, _ in found]
        t0 = time.perf_counter()
        halved = [transient_study(st.reduction, case, [mu], args.duration, rate, method="ETD4", step=0.5 * h,
                                  workers=1)[0] for mu, h in zip(mus, steps)]
        t_half = time.perf_counter() - t0
        print(f"at half the step ({t_half:.1f} s):")
        checks = []
        for (_, s), (run, half) in zip(found, halved):
            print(f"mu = {half.mu}: {_line(half)}, step {1e6 * run.stats['step_s']:.2f} us")
            checks.append({**half.record(), "integrator": run.stats})
    name = ("transient_coarse" if args.coarse else f"transient_{st.basis}") + args.tag + ".json"
    path = Path(__file__).resolve().parent / "results" / name
    write_result(path, {"basis": st.basis, "n": st.model.n, "elements": int(st.reduction.contact.grid.area.size),
                        "duration_s": args.duration, "sample_rate_hz": rate, "method": args.method,
                        "seconds_model": t_model, "seconds_transients": t_runs,
                        "results": out, "half_step": checks})
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
