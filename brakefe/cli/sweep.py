"""``brakefe sweep``: mu_cr,min over one parameter (or the spectrum over mu)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path


from brakefe.cli.arguments import (
    basis_argument,
    basis_line,
    case_arguments,
    exact_argument,
    folder,
    resolve_case,
    study_stage,
    value_range,
)


def main(args: argparse.Namespace) -> int:
    from brakefe.analysis.sensitivity import classify_near_approaches
    from brakefe.analysis.stability import stability_analysis
    from brakefe.analysis.sweeps import stiffness_sweep
    from brakefe.atomic import atomic_write_text
    from brakefe.output.plot import plot_mu_sweep, plot_stiffness_map
    from brakefe.output.tables import stability_dict, stability_text, sweep_record, write_stability_csv, write_sweep_csv
    from brakefe.params import field_value
    from brakefe.study.evaluation import study_grid
    from brakefe.study.trust import study_rule
    from brakefe.study.verified import study_models, sweep_parameter

    case = resolve_case(args)
    values = args.values
    name = sweep_parameter(case, args.param, values)
    case, st = study_stage(case, args.basis)
    model, rule, grid = st.model, study_rule(st), study_grid(case)
    if name != "mu":
        study = study_models(case, [{args.param: float(v)} for v in values], mu=grid, exact=args.exact,
                             verify=args.verify, st=st, **rule)
    with folder(args) as out:
        if name == "mu":
            result = stability_analysis(model, values, workers=None)
            write_stability_csv(result, out / "sweep_mu.csv")
            atomic_write_text(out / "sweep_mu.json", json.dumps(stability_dict(result), indent=2) + "\n")
            plot_mu_sweep(result, out / "sweep_mu.png", trust_hz=rule["f_max"])
            print(stability_text(result), end="")
        else:
            sweep = stiffness_sweep(None, args.param, values, grid, models=study.models, **rule)
            write_sweep_csv(sweep, out / f"sweep_{args.param}.csv")
            data = sweep_record(sweep, study.basis)
            if name == "k":
                data["near_approaches"] = [
                    {"modes": list(n.modes), "k": n.k, "gap_hz": n.gap_hz, "kind": n.kind,
                     "rotation_rate": n.coupling}
                    for n in classify_near_approaches(model, values)
                ]
            atomic_write_text(out / f"sweep_{args.param}.json", json.dumps(data, indent=2) + "\n")
            plot_stiffness_map(sweep, out / f"sweep_{args.param}.png",
                               nominal=model.values[name] if name in model.values else field_value(case, name))
            for v, m, (i, j) in zip(values, sweep.mu_cr_min, sweep.pairs):
                print(f"{args.param} = {v:<12.6g} " + ("stable" if m != m else f"mu_cr,min = {m:.4f} ({i}/{j})"))
            print(basis_line(study.basis))
    print(f"wrote {args.out}/sweep_{args.param}.csv, .json, .png")
    return 0


def add_parser(sub) -> None:
    """Add the command to the subparsers ``sub``."""
    sweep = sub.add_parser("sweep", help="friction, lining-stiffness or hydraulic-stiffness study")
    case_arguments(sweep)
    sweep.add_argument("--param", required=True, metavar="PARAM",
                       help="mu, or any parameter of the reduced model, by case field or short name: "
                            "analysis.lining_stiffness_scale (k, lining_stiffness), "
                            "supports.hydraulic_stiffness (k_h, hydraulic_stiffness), "
                            "supports.backing_plate_stiffness_z (k_bz), "
                            "supports.backing_plate_stiffness_theta (k_bt), supports.anchor_stiffness (k_a), "
                            "supports.adjuster_stiffness (k_adj), a disc brake's caliper.piston_stiffness (k_p), "
                            "caliper.finger_stiffness (k_f), caliper.abutment_stiffness (k_ab), and of a damped model "
                            "damping.drum_modal_ratio (zeta_d), damping.shoe_modal_ratio "
                            "(zeta_s), damping.friction_slope_per_mu (dphi_dv, the linear law's "
                            "slope per unit mu), damping.friction_velocity_slope (dmu_dv, the "
                            "absolute slope); or, on the whole brake, a Young's modulus "
                            "(drum_material.youngs_modulus, shoe_material.youngs_modulus) or an elastic "
                            "constant of the lining (lining_material.*). Fields that reach the whole "
                            "brake's coupled modes run on its parametric basis (see --exact)")
    sweep.add_argument("--values", type=value_range("0.8:1.3:26"), required=True,
                       help="START:STOP:N (mu; k of Eq. 12; a stiffness in N/m; a damping ratio; "
                            "a friction-velocity slope in s/m, per unit mu or absolute)")
    sweep.add_argument("--out", type=Path, default=Path("sweep"), help="output folder (default: sweep)")
    basis_argument(sweep)
    exact_argument(sweep)
    sweep.set_defaults(run=main)
