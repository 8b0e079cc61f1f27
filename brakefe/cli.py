"""Command-line interface: ``brakefe SUBCOMMAND ...``; :func:`main` is testable in-process."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Sequence

import numpy as np

from brakefe import __version__
from brakefe.errors import BrakefeError
from brakefe.fe.components import COMPONENTS, check_mesh_sizes, component as describe
from brakefe.io import OutputError, check_results_folder, results_folder, unwritable_parent
from brakefe.params import Case, CaseError, load_case, with_overrides
from brakefe.progress import to_console

__all__ = ["main"]


def _case_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "case", nargs="?", type=Path, default=None,
        help="case file (TOML); default: the paper's nominal case",
    )
    parser.add_argument(
        "--set", dest="overrides", action="append", default=[], metavar="SECTION.KEY=VALUE",
        help="override a case field, e.g. --set mesh.drum_size=0.012 (repeatable)",
    )


#: --basis spellings -> analysis.basis
_BASES = {"whole-brake": "whole_brake", "component": "paper", "paper": "paper"}


def _basis_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--basis", choices=tuple(_BASES), default=None,
        help="model to study (shorthand for --set analysis.basis=...): the whole FE brake on its "
             "coupled modes (the default, cached) or the paper's component-mode model",
    )


def _exact_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--exact", action="store_true",
        help="re-solve the coupled modes of the whole brake at every point (default: the parametric "
             "basis, checked against exact re-solves at the ends and the middle, its error stated)",
    )


def _study_stage(case: Case, basis: str | None):
    """The case a study runs on (its ``--basis``) and its nominal model stage."""
    from brakefe.model_stage import model_stage

    if basis is not None:
        case = with_overrides(case, [f"analysis.basis={_BASES[basis]}"])
    if case.analysis.basis == "paper":
        case = with_overrides(case, ["analysis.full_order_modes=0"])  # a study needs no reference
    return case, model_stage(case)


def _basis_line(basis: dict) -> str:
    """One line on the basis of a study's models (:class:`brakefe.analysis.verified.StudyModels`)."""
    return f"basis ({basis['kind']}): {basis['statement']}"


def _resolve_case(args: argparse.Namespace) -> Case:
    """The case of the command line, every field checked (mesh sizes included), and its
    ``--out`` checked, before any work."""
    case = Case() if args.case is None else load_case(args.case)
    case = with_overrides(case, args.overrides)
    check_mesh_sizes(case)
    if args.command != "mesh":
        check_results_folder(args.out, args.command)
    return case


def _folder(args: argparse.Namespace):
    """The command's results folder, written all-or-nothing (:func:`brakefe.io.results_folder`)."""
    return results_folder(args.out, args.command, __version__)


def _cmd_mesh(args: argparse.Namespace) -> int:
    from brakefe.fe.mesh import mesh_component
    from brakefe.fe.gmsh_io import write_mesh

    case = _resolve_case(args)
    out = args.out or Path(f"{args.component}.msh")
    if out.suffix.lower() not in (".msh", ".vtu"):
        raise OutputError(f"--out {str(out)!r}: extension must be .msh or .vtu")
    if out.is_dir():
        raise OutputError(f"--out {str(out)!r}: is a folder; give a .msh or .vtu file")
    parent = unwritable_parent(out)
    if parent is not None:
        raise OutputError(f"--out {str(out)!r}: cannot write in {str(parent)!r} (permission denied)")
    start = time.perf_counter()
    mesh = mesh_component(case, args.component)
    write_mesh(mesh, out)
    groups = ", ".join(
        [f"{k} ({len(v)} tets)" for k, v in mesh.regions.items()]
        + [f"{k} ({len(v)} faces)" for k, v in mesh.surfaces.items()]
    )
    print(
        f"{args.component}: {mesh.n_nodes} nodes, {mesh.n_elements} tetra10 elements; "
        f"groups: {groups}; wrote {out} in {time.perf_counter() - start:.1f} s"
    )
    return 0


def _cmd_modes(args: argparse.Namespace) -> int:
    from brakefe.fe.gmsh_io import write_mesh
    from brakefe.fe.store import get_modes
    from brakefe.output.vtu import write_modes_npz, write_modes_vtu

    case = _resolve_case(args)
    modes = get_modes(case, args.component)
    with _folder(args) as tmp:
        write_modes_npz(modes, tmp / "modes.npz")
        write_mesh(modes.mesh, tmp / "mesh.msh")
        write_modes_vtu(modes, tmp / "modes.vtu")
    out = args.out
    f = modes.frequencies_hz
    print(f"{args.component}: {modes.n_modes} modes ({modes.n_rigid} rigid-body), "
          f"{f[modes.n_rigid]:.1f} - {f[-1]:.1f} Hz, mass {modes.mass:.4f} kg; wrote "
          f"{out / 'modes.npz'}, {out / 'mesh.msh'}, {out / 'modes.vtu'}")
    return 0


def _sizes(text: str) -> list[float]:
    try:
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected comma-separated sizes in m") from None


def _cmd_coupled_convergence(args: argparse.Namespace, case: Case) -> int:
    import json

    from brakefe.mesh_convergence import coupled_convergence
    from brakefe.io import atomic_write_text

    study = coupled_convergence(case, args.sizes)
    out = args.out
    data = {"scales": study.scales.tolist(), "mesh_sizes": study.mesh_sizes, "n_dofs": study.n_dofs,
            "followed": study.followed, "levels": study.levels}
    with _folder(args) as tmp:
        atomic_write_text(tmp / "coupled_convergence.csv", study.table())
        atomic_write_text(tmp / "coupled_convergence.json", json.dumps(data, indent=2) + "\n")
    print("levels: " + ", ".join(f"x {s:g} ({n} DOFs)" for s, n in zip(study.scales, study.n_dofs)))
    for row, (dmu, df) in zip(study.followed, study.largest_changes()):
        where = ("missing at some level" if dmu is None else
                 f"largest change mu_cr {dmu:.1%}, frequency {df:.2%}")
        values = ", ".join("-" if m is None else f"{m['mu_cr']:.4f} @ {m['frequency_hz']:.0f} Hz"
                           for m in row["levels"])
        print(f"  {row['modes'][0]}/{row['modes'][1]} ({row['phase']}): {values}; {where}")
    print(f"wrote {out / 'coupled_convergence.csv'}, {out / 'coupled_convergence.json'}")
    return 0


def _cmd_convergence(args: argparse.Namespace) -> int:
    from brakefe.fe.convergence import convergence_study
    from brakefe.io import atomic_write_text
    from brakefe.output.plot import plot_convergence

    case = _resolve_case(args)
    if args.coupled == (args.component is not None):
        raise CaseError("convergence: give either --component drum|shoe or --coupled")
    if args.coupled:
        return _cmd_coupled_convergence(args, case)
    for size in args.sizes:  # every level refused before any work
        check_mesh_sizes(describe(args.component).sized(case, size))
    study = convergence_study(case, args.component, args.sizes)
    out = args.out
    with _folder(args) as tmp:
        atomic_write_text(tmp / "convergence.csv", study.table())
        plot_convergence(study, tmp / "convergence.png")
    worst = np.nanmax(study.relative_change, axis=1)
    for h0, h1, w, n in zip(study.sizes[:-1], study.sizes[1:], worst, study.n_dofs[1:]):
        print(f"{h0 * 1e3:g} -> {h1 * 1e3:g} mm ({n} DOFs): largest relative change {w:.3e}")
    rate = study.observed_rate
    if np.any(np.isfinite(rate)):
        print(f"observed rate (median over modes): {np.nanmedian(rate):.2f}")
    print(f"wrote {out / 'convergence.csv'}, {out / 'convergence.png'}")
    return 0


def _value_range(text: str) -> np.ndarray:
    """START:STOP:N as an array (any finite values, START < STOP; each parameter's own bounds
    are checked by the command)."""
    try:
        start, stop, count = text.split(":")
        values = np.linspace(float(start), float(stop), int(count))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected START:STOP:N, e.g. 0.8:1.3:26") from None
    if values.size < 2 or not np.all(np.isfinite(values)) or values[0] >= values[-1]:
        raise argparse.ArgumentTypeError(f"{text!r}: need N >= 2 and START < STOP")
    return values


def _mu_range(text: str) -> np.ndarray:
    """START:STOP:N as an array (non-negative values)."""
    try:
        start, stop, count = text.split(":")
        values = np.linspace(float(start), float(stop), int(count))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected START:STOP:N, e.g. 0:0.5:501") from None
    if values.size < 2 or values.min() < 0 or not np.all(np.isfinite(values)) or values[0] >= values[-1]:
        raise argparse.ArgumentTypeError(f"{text!r}: need N >= 2 and 0 <= START < STOP")
    return values


def _cmd_cea(args: argparse.Namespace) -> int:
    from brakefe.analysis.damped import complex_modes, damped_stability
    from brakefe.analysis.stability import stability_analysis
    from brakefe.output.tables import (complex_modes_text, stability_text, write_complex_modes_csv,
                                       write_stability_csv, write_stability_json)
    from brakefe.rom.model import load_model

    check_results_folder(args.out, args.command)
    model = load_model(args.model)  # with the shoe phases of its modes, and D, D1 if saved
    result = damped_stability(model, args.mu) if model.damped else stability_analysis(model, args.mu, workers=None)
    table = complex_modes(model, args.at) if args.at is not None else None
    with _folder(args) as tmp:
        write_stability_json(result, tmp / "stability.json", model.phases)
        write_stability_csv(result, tmp / "stability.csv")
        if table is not None:
            write_complex_modes_csv(table, tmp / "complex_modes.csv")
    print(("damped model (D + mu D1): " if model.damped else "") + stability_text(result, model.phases), end="")
    if table is not None:
        print(complex_modes_text(table), end="")
    print(f"wrote {args.out}/stability.json, stability.csv" + (", complex_modes.csv" if table is not None else ""))
    return 0


def _mu_list(text: str) -> np.ndarray:
    """MU[,MU...] as an array of non-negative values."""
    try:
        values = np.array([float(v) for v in text.split(",")])
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected friction values MU[,MU...], e.g. 0.2,0.3") from None
    if values.size == 0 or not np.all(np.isfinite(values)) or values.min() < 0:
        raise argparse.ArgumentTypeError(f"{text!r}: friction values must be finite and >= 0")
    return values


def _cmd_run(args: argparse.Namespace) -> int:
    from brakefe.output.tables import end_text, modes_text, onset_text, pair_text
    from brakefe.pipeline import run

    case = _resolve_case(args)
    start = time.perf_counter()
    summary = run(case, args.out, full_output=args.full_output)
    rows, top = summary["instabilities"], summary["headline"]
    lo, hi = summary["trust"]["band_hz"]
    print(f"model: {summary['trust']['model']}; trusted band {lo:.0f}-{hi:.0f} Hz")
    print(f"{len(rows)} interval(s) of flutter for mu <= {case.analysis.mu_max:g}; " + (
        "no converged instability in the trusted band" if top is None else
        f"mu_cr,min = {onset_text(top, 4)} ({modes_text(top['modes'])}, "
        f"{top['frequency_hz']:.0f} Hz, shoes {top['phases'][0]}, converged)"))
    plain = summary["without_damping"]
    if plain is not None:
        base = plain["headline"]
        print("without damping (checked alike): " + ("no converged instability" if base is None else
              f"mu_cr,min = {onset_text(base, 4)} ({modes_text(base['modes'])}, "
              f"{base['frequency_hz']:.0f} Hz)"))
    for r in rows:
        flag = "" if r["converged"] else (
            "  (outside the trusted band)" if not r["checks"]["in_trust_band"] else "  (not converged)")
        print(f"  {modes_text(r['modes']):<11} mu_cr = {onset_text(r, 4):>7} "
              f"to {end_text(r, 4):>7}  "
              f"{r['frequency_hz']:7.1f} Hz  {'compatible' if r['compatible'] else 'incompatible'}{flag}")
    print(f"wrote {args.out}/ (summary.json, report.html, ...) in {time.perf_counter() - start:.1f} s")
    return 0


def _vary(text: str):
    from brakefe.uq.distributions import parse_vary

    try:
        return parse_vary(text)
    except CaseError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected a whole number >= 1") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r}: expected a whole number >= 1")
    return value


def _cmd_uq(args: argparse.Namespace) -> int:
    from brakefe.uq.study import Study, StudyStopped, run_study

    case = _resolve_case(args)
    fields = [d.field for d in args.vary]
    if len(set(fields)) != len(fields):
        raise CaseError(f"--vary: each field once, got {fields}")
    start = time.perf_counter()
    try:
        s = run_study(Study(case, tuple(args.vary), args.samples, args.seed, args.method, args.exact), args.out,
                      workers=args.workers, scheduler=args.scheduler, resume=args.resume)
    except StudyStopped as exc:  # not the input's fault: exit 1, the reason in one line
        print(f"brakefe: error: {exc}", file=sys.stderr)
        return 1
    p, (lo, hi) = s["probability_unstable"], s["probability_unstable_95ci"]
    print(f"{s['n_samples']} samples ({s['reused']} reused, {s['n_invalid']} invalid, {s['n_failed']} failed): " + (
        "none evaluated" if p is None else f"P(unstable) = {p:.3f} (95 % interval {lo:.3f}-{hi:.3f})")
        + (f"; most influential {s['most_influential_field']}" if s["most_influential_field"] else ""))
    print(_basis_line(s["study_basis"]))
    print(f"wrote {args.out}/ (samples.csv, uq.json, uq.html, figures) in {time.perf_counter() - start:.1f} s")
    return 1 if args.strict and s["n_failed"] + s["n_invalid"] else 0


def _cmd_assemble(args: argparse.Namespace) -> int:
    from brakefe.fe.mesh import mesh_component
    from brakefe.rom.full_order import full_order_system

    case = _resolve_case(args)
    start = time.perf_counter()
    drum, shoe = mesh_component(case, "drum"), mesh_component(case, "shoe")
    system = full_order_system(case, drum, shoe)
    with _folder(args) as tmp:
        _write_assembly(case, system, drum, shoe, tmp)
    print(f"whole brake: {system.n_dofs} free DOFs; wrote {args.out}/K.npz, B.npz, M.npz, dofs.csv, "
          f"drum.msh, shoe.msh, system.json in {time.perf_counter() - start:.1f} s")
    return 0


def _write_assembly(case: Case, system, drum, shoe, out: Path) -> None:
    import json

    import scipy.sparse as sp

    from brakefe.fe.gmsh_io import write_mesh
    from brakefe.io import atomic_path, atomic_write_text

    k, k_h = system.k, system.k_h
    matrices = {"K": system.stiffness(0.0), "B": sp.csc_matrix(k * system.b1), "M": system.mass}
    for name, matrix in matrices.items():
        with atomic_path(out / f"{name}.npz") as tmp:
            sp.save_npz(tmp, matrix, compressed=False)
    component, node, direction = system.dof_map()
    names = ["drum"] + [f"shoe{i + 1}" for i in range(len(case.placement.shoe_angles_deg))]
    rows = ["dof,component,node,direction"] + [
        f"{i},{names[c]},{n},{'xyz'[d]}" for i, (c, n, d) in enumerate(zip(component, node, direction))]
    atomic_write_text(out / "dofs.csv", "\n".join(rows) + "\n")
    write_mesh(drum, out / "drum.msh")
    write_mesh(shoe, out / "shoe.msh")
    info = {
        "n_dofs": system.n_dofs, "k": k, "k_h": k_h,
        "equation": "M u'' + (K + mu B) u = 0 on the free DOFs (drum clamped at its bolt holes)",
        "units": {"K": "N/m", "B": "N/m per unit mu", "M": "kg"},
        "frames": "drum DOFs in the drum frame (z = drum axis); each shoe's DOFs in its own frame, "
                  "turned by placement.shoe_angles_deg about z (shoe.msh nodes)",
        "shoe_angles_deg": list(case.placement.shoe_angles_deg),
        "half_turn_symmetric": system.split is not None,
    }
    atomic_write_text(out / "system.json", json.dumps(info, indent=2) + "\n")


def _cmd_sweep(args: argparse.Namespace) -> int:
    import json

    from brakefe.trust import GAP_RULE
    from brakefe.analysis.sensitivity import classify_near_approaches
    from brakefe.analysis.stability import stability_analysis
    from brakefe.analysis.sweeps import stiffness_sweep
    from brakefe.io import atomic_write_text
    from brakefe.output.plot import plot_mu_sweep, plot_stiffness_map
    from brakefe.rom.operator import parameter_name
    from brakefe.output.tables import (
        stability_dict,
        stability_text,
        write_stability_csv,
        write_sweep_csv,
    )
    from brakefe.analysis.verified import study_models
    from brakefe.params import field_value
    from brakefe.rom.parametric import MATERIAL_FIELDS, SPRING_FIELDS, VARIABLE_FIELDS

    case = _resolve_case(args)
    values = args.values
    if args.param in VARIABLE_FIELDS:
        name = SPRING_FIELDS.get(args.param, args.param)
    else:
        try:
            name = parameter_name(args.param)
        except KeyError as exc:
            raise CaseError(f"--param {exc.args[0]}; or a material field of the whole brake: "
                            f"{', '.join(MATERIAL_FIELDS)}") from None
    if name == "k" and values.min() <= 0:
        raise CaseError("--values: lining stiffness scale k must be > 0")
    if name in ("mu", "k_h", "k_bz", "k_bt") and values.min() < 0:
        raise CaseError(f"--values: {args.param} must be >= 0")
    if name in ("zeta_d", "zeta_s") and not (values.min() >= 0 and values.max() < 1):
        raise CaseError(f"--values: {args.param} (a damping ratio) must lie in [0, 1)")
    law = {"dphi_dv": "linear", "dmu_dv": "absolute_slope"}.get(name)
    if law is not None and case.damping.friction_law != law:
        raise CaseError(f"--param {args.param}: the slope of damping.friction_law = {law!r}, and the case's "
                        f"law is {case.damping.friction_law!r}; set --set damping.friction_law={law}")
    case, st = _study_stage(case, args.basis)
    model, f_max = st.model, st.band_hz[1]
    if name != "mu":
        a = case.analysis
        grid = np.linspace(a.mu_min, a.mu_max, a.sweep_mu_steps)
        study = study_models(case, [{args.param: float(v)} for v in values], mu=grid, f_max=f_max,
                             min_gap=GAP_RULE, exact=args.exact, st=st)
    with _folder(args) as out:
        if name == "mu":
            result = stability_analysis(model, values, workers=None)
            write_stability_csv(result, out / "sweep_mu.csv")
            atomic_write_text(out / "sweep_mu.json", json.dumps(stability_dict(result), indent=2) + "\n")
            plot_mu_sweep(result, out / "sweep_mu.png", trust_hz=f_max)
            print(stability_text(result), end="")
        else:
            sweep = stiffness_sweep(None, args.param, values, grid, f_max=f_max, min_gap=GAP_RULE,
                                    models=study.models)
            write_sweep_csv(sweep, out / f"sweep_{args.param}.csv")
            data = {
                "parameter": args.param,
                "values": values.tolist(),
                "mu_cr_min": [None if m != m else float(m) for m in sweep.mu_cr_min],
                "pairs": sweep.pairs.tolist(),
                "squeal_hz": [None if f != f else float(f) for f in sweep.squeal_hz],
                "basis": study.basis,
            }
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
            print(_basis_line(study.basis))
    print(f"wrote {args.out}/sweep_{args.param}.csv, .json, .png")
    return 0


def _cmd_map(args: argparse.Namespace) -> int:
    import json

    from brakefe.trust import GAP_RULE
    from brakefe.analysis.sweeps import map_points, squeal_propensity, stability_map
    from brakefe.analysis.verified import study_models
    from brakefe.io import atomic_write_text
    from brakefe.output.plot import plot_stability_map
    from brakefe.output.tables import write_map_csv

    case = _resolve_case(args)
    if args.k.min() <= 0:
        raise CaseError("--k: lining stiffness scale k must be > 0")
    case, st = _study_stage(case, args.basis)
    model, f_max = st.model, st.band_hz[1]
    a = case.analysis
    grid = np.linspace(a.mu_min, a.mu_max, a.sweep_mu_steps)
    start = time.perf_counter()
    study = study_models(case, map_points(args.k, args.k_h), mu=grid, f_max=f_max, min_gap=GAP_RULE,
                         exact=args.exact, st=st)
    smap = stability_map(None, args.k, args.k_h, grid, f_max=f_max, min_gap=GAP_RULE, models=study.models)
    elapsed = time.perf_counter() - start
    with _folder(args) as out:
        write_map_csv(smap, out / "stability_map.csv")
        best = np.unravel_index(np.argmax(np.nan_to_num(smap.mu_cr_min, nan=np.inf)), smap.mu_cr_min.shape)
        data = {
            "k": smap.k.tolist(),
            "k_h": smap.k_h.tolist(),
            "mu_cr_min": [[None if m != m else float(m) for m in row] for row in smap.mu_cr_min],
            "pairs": smap.pairs.tolist(),
            "squeal_hz": [[None if f != f else float(f) for f in row] for row in smap.squeal_hz],
            "squeal_propensity": [[squeal_propensity(m, a.mu_max) for m in row] for row in smap.mu_cr_min],
            "most_stable": {"k": float(smap.k[best[0]]), "k_h": float(smap.k_h[best[1]]),
                            "mu_cr_min": None if np.isnan(smap.mu_cr_min[best]) else float(smap.mu_cr_min[best])},
            "mu_range": [a.mu_min, a.mu_max],
            "basis": study.basis,
        }
        atomic_write_text(out / "stability_map.json", json.dumps(data, indent=2) + "\n")
        plot_stability_map(smap, out / "stability_map.png", nominal=(model.k_h, model.k))
        ms = data["most_stable"]
        print(f"{smap.mu_cr_min.size} points in {elapsed:.1f} s; mu_cr,min from "
              f"{np.nanmin(smap.mu_cr_min) if np.isfinite(smap.mu_cr_min).any() else float('nan'):.4f}; most stable: "
              f"k = {ms['k']:g}, k_h = {ms['k_h']:g} N/m "
              + ("(stable over the mu range)" if ms["mu_cr_min"] is None else f"(mu_cr,min = {ms['mu_cr_min']:.4f})"))
        print(_basis_line(study.basis))
    print(f"wrote {args.out}/stability_map.csv, .json, .png")
    return 0


def _cmd_cache(args: argparse.Namespace) -> int:
    from brakefe.fe.store import cache_dir, cache_entries, clear_cache, software

    folder = cache_dir()
    if args.action == "clear":
        count, freed = clear_cache(stale_only=args.stale)
        print(f"removed {count} {'stale ' if args.stale else ''}entr{'y' if count == 1 else 'ies'} "
              f"({freed / 1e6:.1f} MB) from {folder}")
        return 0
    entries = cache_entries()
    total = sum(e.size for e in entries)
    stale = [e for e in entries if not e.current]
    if args.action == "list":
        now = software()
        print(f"{folder}: brakefe {now['brakefe']} (code {now['code_sha256'][:12]}), "
              + ", ".join(f"{k} {v}" for k, v in now.items() if k not in ("brakefe", "code_sha256")))
        for e in entries:
            made = e.software
            by = (f"brakefe {made.get('brakefe', '?')} (code {made.get('code_sha256', '?')[:12]})"
                  if made else "unknown software")
            print(f"  {e.path.name[:28]:<28} {e.kind:<9} {e.size / 1e6:9.1f} MB  "
                  f"{time.strftime('%Y-%m-%d %H:%M', time.localtime(e.mtime))}  "
                  f"{'current' if e.current else 'STALE, made by ' + by}")
    print(f"{len(entries)} entr{'y' if len(entries) == 1 else 'ies'}, {total / 1e6:.1f} MB"
          + (f"; {len(stale)} stale ({sum(e.size for e in stale) / 1e6:.1f} MB): "
             "'brakefe cache clear --stale' removes them" if stale else ""))
    return 0


class _Parser(argparse.ArgumentParser):
    """Usage errors in the same form as every other input error: ``brakefe: error: ...``."""

    def error(self, message: str):  # noqa: D102 (argparse's hook)
        self.print_usage(sys.stderr)
        self.exit(2, f"brakefe: error: {message}\n")


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="brakefe",
        description="Drum brake squeal prediction (Huang, Krousgrill & Bajaj 2006).",
    )
    parser.add_argument("--version", action="version", version=f"brakefe {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    mesh = sub.add_parser("mesh", help="mesh the drum or the shoe and write .msh or .vtu")
    _case_arguments(mesh)
    mesh.add_argument("--component", choices=tuple(COMPONENTS), required=True)
    mesh.add_argument(
        "--out", type=Path, default=None,
        help="output file, .msh (gmsh 4.1 with physical groups) or .vtu; default COMPONENT.msh",
    )
    mesh.set_defaults(run=_cmd_mesh)

    modes = sub.add_parser("modes", help="component modes: modes.npz, mesh.msh, modes.vtu")
    _case_arguments(modes)
    modes.add_argument("--component", choices=tuple(COMPONENTS), required=True)
    modes.add_argument("--out", type=Path, default=Path("modes"), help="output folder (default: modes)")
    modes.set_defaults(run=_cmd_modes)

    conv = sub.add_parser("convergence", help="mesh convergence of component frequencies, or "
                                              "(--coupled) of the whole brake's instabilities")
    _case_arguments(conv)
    conv.add_argument("--component", choices=tuple(COMPONENTS), default=None)
    conv.add_argument("--coupled", action="store_true",
                      help="refine drum and shoe meshes together and follow every converged pair")
    conv.add_argument("--sizes", type=_sizes, required=True,
                      help="comma-separated element sizes [m], coarse to fine, e.g. 0.02,0.014,0.01; "
                           "with --coupled: factors of the case's mesh sizes, e.g. 1,0.8")
    conv.add_argument("--out", type=Path, default=Path("convergence"),
                      help="output folder (default: convergence)")
    conv.set_defaults(run=_cmd_convergence)

    run = sub.add_parser("run", help="the whole pipeline: meshes, modes, reduced model, CEA, report")
    _case_arguments(run)
    run.add_argument("--out", type=Path, default=Path("results"),
                     help="results folder (default: results), replaced as a whole when the run ends")
    run.add_argument("--full-output", action="store_true",
                     help="also write the component modes (paper basis) and the squeal modes of every "
                          "instability in the trust band, in float64 (default: the converged ones, float32)")
    run.set_defaults(run=_cmd_run)

    assemble = sub.add_parser("assemble", help="the whole-brake matrices K, B, M (scipy .npz) and the DOF map")
    _case_arguments(assemble)
    assemble.add_argument("--out", type=Path, default=Path("whole_brake"), help="output folder")
    assemble.set_defaults(run=_cmd_assemble)

    sweep = sub.add_parser("sweep", help="friction, lining-stiffness or hydraulic-stiffness study")
    _case_arguments(sweep)
    sweep.add_argument("--param", required=True, metavar="PARAM",
                       help="mu, or any parameter of the reduced model, by case field or short name: "
                            "analysis.lining_stiffness_scale (k, lining_stiffness), "
                            "supports.hydraulic_stiffness (k_h, hydraulic_stiffness), "
                            "supports.backing_plate_stiffness_z (k_bz), "
                            "supports.backing_plate_stiffness_theta (k_bt), and of a damped model "
                            "damping.drum_modal_ratio (zeta_d), damping.shoe_modal_ratio "
                            "(zeta_s), damping.friction_slope_per_mu (dphi_dv, the linear law's "
                            "slope per unit mu), damping.friction_velocity_slope (dmu_dv, the "
                            "absolute slope); or, on the whole brake, a Young's modulus "
                            "(drum_material.youngs_modulus, shoe_material.youngs_modulus) or an elastic "
                            "constant of the lining (lining_material.*). Fields that reach the whole "
                            "brake's coupled modes run on its parametric basis (see --exact)")
    sweep.add_argument("--values", type=_value_range, required=True,
                       help="START:STOP:N (mu; k of Eq. 12; a stiffness in N/m; a damping ratio; "
                            "a friction-velocity slope in s/m, per unit mu or absolute)")
    sweep.add_argument("--out", type=Path, default=Path("sweep"), help="output folder (default: sweep)")
    _basis_argument(sweep)
    _exact_argument(sweep)
    sweep.set_defaults(run=_cmd_sweep)

    uq = sub.add_parser("uq", help="robustness study: probability of squeal under scatter, on Dask")
    _case_arguments(uq)
    uq.add_argument("--vary", dest="vary", action="append", required=True, type=_vary, metavar="SECTION.KEY=DIST",
                    help="a varied real-valued field: DIST = uniform:LOW:HIGH, normal:MEAN:SD or "
                         "lognormal:MEDIAN:SIGMA_LN (repeat for several fields)")
    uq.add_argument("--samples", type=_positive_int, required=True, help="number of samples N")
    uq.add_argument("--seed", type=int, default=0, help="seed of the sample sequence (default 0)")
    uq.add_argument("--method", choices=("mc", "lhs"), default="mc",
                    help="mc (extends with --resume) or lhs (Latin hypercube of all N)")
    where = uq.add_mutually_exclusive_group()
    where.add_argument("--workers", type=_positive_int, default=None,
                       help="processes of the local Dask cluster (default: one per core)")
    where.add_argument("--scheduler", default=None, metavar="ADDRESS",
                       help="an existing Dask cluster, e.g. tcp://HOST:8786")
    uq.add_argument("--resume", action="store_true",
                    help="reuse the finished and the invalid samples in --out; retry the failed ones")
    uq.add_argument("--strict", action="store_true",
                    help="exit code 1 if any sample failed or was invalid")
    uq.add_argument("--out", type=Path, default=Path("uq"), help="study folder (default: uq)")
    _exact_argument(uq)
    uq.set_defaults(run=_cmd_uq)

    smap = sub.add_parser("map", help="two-parameter stability map: mu_cr,min over k x k_h")
    _case_arguments(smap)
    smap.add_argument("--k", type=_mu_range, required=True,
                      help="lining stiffness scales START:STOP:N (k of Eq. 12)")
    smap.add_argument("--k-h", type=_mu_range, required=True,
                      help="hydraulic stiffnesses START:STOP:N [N/m]")
    smap.add_argument("--out", type=Path, default=Path("map"), help="output folder (default: map)")
    _basis_argument(smap)
    _exact_argument(smap)
    smap.set_defaults(run=_cmd_map)

    cache = sub.add_parser("cache", help="list, size or clear the cache of component modes and "
                                         "whole-brake models ($BRAKEFE_CACHE_DIR, ~/.cache/brakefe)")
    cache.add_argument("action", choices=("list", "size", "clear"))
    cache.add_argument("--stale", action="store_true",
                       help="clear: only the entries made by other software (never used again)")
    cache.set_defaults(run=_cmd_cache)

    cea = sub.add_parser("cea", help="complex eigenvalue analysis of a reduced model .npz")
    cea.add_argument("model", type=Path, help="reduced model .npz (omega2, A, B, C[, labels, D, D1])")
    cea.add_argument("--mu", type=_mu_range, default=_mu_range("0:0.5:501"),
                     help="friction range START:STOP:N (default 0:0.5:501)")
    cea.add_argument("--at", type=_mu_list, default=None, metavar="MU[,MU...]",
                     help="also tabulate the unstable complex modes at these friction values "
                          "(frequency, real part, damping ratio: complex_modes.csv)")
    cea.add_argument("--out", type=Path, default=Path("cea"), help="output folder (default: cea)")
    cea.set_defaults(run=_cmd_cea)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI with ``argv`` (default ``sys.argv[1:]``); returns the exit code."""
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse exits on --help/--version/usage errors
        return int(exc.code or 0)
    try:
        with to_console():  # stage messages and progress bars on stderr
            return int(args.run(args))
    except BrakefeError as exc:  # an input we cannot use: the message names it
        return _error(str(exc))
    except OSError as exc:  # a file or folder the user named, or a full disk
        where = f"{exc.filename}: " if exc.filename else ""
        return _error(f"{where}{exc.strerror or exc}")
    except MemoryError:
        return _error("out of memory; use coarser meshes (mesh.drum_size, mesh.shoe_size) or fewer "
                      "modes (analysis.full_order_modes)")
    except KeyboardInterrupt:
        print("brakefe: interrupted", file=sys.stderr)
        return 130


def _error(message: str) -> int:
    print(f"brakefe: error: {message}", file=sys.stderr)
    return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
