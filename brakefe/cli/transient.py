"""``brakefe transient``: which predicted instability really squeals (contact loss, nonlinear friction)."""

from __future__ import annotations

import argparse
from pathlib import Path

from brakefe.cli.arguments import (
    basis_argument,
    case_arguments,
    folder,
    mu_list,
    positive_float,
    positive_int,
    resolve_case,
    study_stage,
)

#: Integrators offered: :data:`brakefe.analysis.transient.METHODS` (spelled out here so that the
#: parser is built without loading scipy; a test keeps the two equal).
METHODS = ("ETD4", "RK45", "DOP853", "LSODA", "Radau")


def main(args: argparse.Namespace) -> int:
    from brakefe.analysis.transient import check_preload, transient_study
    from brakefe.output.plot import STATE_WORDS
    from brakefe.output.transient import write_transient

    case = resolve_case(args)
    check_preload(case)  # before any FE work
    case, st = study_stage(case, args.basis)
    rate = args.sample_rate or 4.0 * st.top_hz  # every mode of the basis resolved, twice over Nyquist
    found = transient_study(st.reduction, case, args.mu, args.duration, rate, args.amplitude, args.seed, args.rtol,
                            args.method, args.workers, args.step)
    settings = {"basis": case.analysis.basis, "duration_s": args.duration, "sample_rate_hz": rate,
                "amplitude": args.amplitude, "seed": args.seed, "rtol": args.rtol, "method": args.method,
                "step_s": found[0][0].stats.get("step_s") if found else None,
                "lining_pressure_pa": case.damping.lining_pressure, "sliding_speed_m_s": case.damping.sliding_speed,
                "friction_law": case.damping.friction_law}
    with folder(args) as out:
        write_transient(found, st.reduction.contact, settings, out)
    for _, summary in found:
        top = summary.modes[0] if summary.modes else None
        print(f"mu = {summary.mu:.4f}: {STATE_WORDS[summary.state]}, dominant {summary.dominant_frequency_hz:.0f} Hz, "
              f"opening up to {summary.max_opening:.2f} x lift-off, "
              f"{100 * float(summary.open_fraction.mean()):.1f} % of contact open"
              + (f"; strongest CEA root {top['frequency_hz']:.0f} Hz (growth {top['cea_growth_rate']:.1f} 1/s, "
                 f"{100 * top['energy_share']:.0f} % of the energy)" if top else ""))
    print(f"wrote {args.out}/transient.json, transient.html, history_*.npz, transient_*.png")
    return 0


def add_parser(sub) -> None:
    """Add the command to the subparsers ``sub``."""
    p = sub.add_parser("transient", help="time integration of the reduced brake with contact loss and nonlinear "
                                         "friction: which instability grows into a limit cycle")
    case_arguments(p)
    basis_argument(p)
    p.add_argument("--mu", type=mu_list, required=True, metavar="MU[,MU...]",
                   help="friction values, one transient each (in parallel over the cores)")
    p.add_argument("--duration", type=positive_float, default=0.2, help="simulated time [s] (default 0.2)")
    p.add_argument("--sample-rate", type=positive_float, default=None,
                   help="output samples per second [Hz] (default: 4 x the highest frequency of the basis)")
    p.add_argument("--amplitude", type=positive_float, default=1e-3,
                   help="start: a seeded random displacement whose largest element opening is this share "
                        "of the lift-off opening (default 1e-3, in the linear regime)")
    p.add_argument("--seed", type=int, default=0, help="seed of the start (default 0)")
    p.add_argument("--method", choices=METHODS, default="ETD4",
                   help="integrator (default ETD4: exponential time differencing, every mode of the basis "
                        "exact, the contact loss and friction to fourth order at a fixed step; RK45 and "
                        "DOP853: adaptive explicit, their steps held down by the basis' highest mode; "
                        "LSODA switches to a stiff method where elements stick)")
    p.add_argument("--step", type=positive_float, default=None,
                   help="ETD4: the largest time step [s] (default: the output interval, 1 / sample rate); "
                        "halve it to see the step's effect on the results")
    p.add_argument("--rtol", type=positive_float, default=1e-5,
                   help="relative tolerance of the adaptive integrators (default 1e-5)")
    p.add_argument("--workers", type=positive_int, default=None, help="processes (default: one per core)")
    p.add_argument("--out", type=Path, default=Path("transient"), help="output folder (default: transient)")
    p.set_defaults(run=main)
