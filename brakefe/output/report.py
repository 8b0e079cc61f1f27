"""``report.html``: one self-contained page (pictures and animations embedded) of a ``brakefe run``.

What a reader sees, in order: the verdict (does this brake squeal, where, how sure, what would
help), the case at a glance (key inputs with the ASSUMED ones marked, meshes, model, trust band, a
picture of the brake), the squeal modes deformed and moving, the figures with what to read from
them, then every instability with its checks, the components and the whole case.
"""

from __future__ import annotations

import base64
import dataclasses
import html
from pathlib import Path

from brakefe.analysis.matching import closest, record_phase
from brakefe.atomic import atomic_write_text
from brakefe.output.tables import end_text, modes_text, onset_text, pair_text
from brakefe.params import IN_PLACE_REPLACES, IN_PLACE_SHOES, PadGeometry, kind_sections, read_by
from brakefe.wording import phase_words, stator, stators

__all__ = ["write_report", "write_transient_report"]


_MIME = {".png": "image/png", ".gif": "image/gif"}


def _img(path: Path, alt: str, caption: str | None = None) -> str:
    """A figure embedded as a data URI, with ``caption`` (default ``alt``) below it."""
    data = base64.b64encode(path.read_bytes()).decode()
    return (f'<figure><img alt="{html.escape(alt)}" src="data:{_MIME[path.suffix]};base64,{data}">'
            f"<figcaption>{html.escape(caption or alt)}</figcaption></figure>")


def _cell(value: object) -> str:
    """A table cell's text: floats in their shortest exact-enough form (1.1e+11, 0.148)."""
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, list):
        return "[" + ", ".join(_cell(v) for v in value) + "]"
    return str(value)


def _table(head: list[str], rows: list[list[object]], css: str = "") -> str:
    th = "".join(f"<th>{html.escape(str(h))}</th>" for h in head)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(_cell(c))}</td>" for c in r) + "</tr>" for r in rows)
    cls = f" class='{css}'" if css else ""
    return f"<table{cls}><thead><tr>{th}</tr></thead><tbody>{body}</tbody></table>"


def _other(check: dict | None, modes: int | None) -> str:
    """The matching pair of another model (richer basis, whole brake), or why there is none."""
    if modes is None:
        return "not checked"
    if check is None:
        return f"gone with {modes} modes"
    return f"{check['modes'][0]}/{check['modes'][1]}, {check['mu_cr']:.4f}, {check['frequency_hz']:.0f}"


def _missing(pairs: list | None, text: str) -> list[str]:
    if not pairs:
        return []
    return [f"<p class='warn'>{html.escape(text)}</p>",
            _table(["modes", "mu_cr", "mu_end", "frequency [Hz]"],
                   [[pair_text(x["modes"]), onset_text(x, 4), end_text(x, 4),
                     f"{x['frequency_hz']:.1f}"] for x in pairs])]


def _checks_text(row: dict, trust: dict) -> str:
    """The convergence status of a row in words, with the checks' numbers."""
    c = row["checks"]
    parts = []
    if c.get("contact_mesh_relative_change") is not None:
        parts.append(f"contact grid doubled: mu_cr changes {c['contact_mesh_relative_change']:.1%}")
    for name, label, modes in (("nested_basis", "nested basis", trust.get("nested_basis_modes")),
                               ("richer_basis", "richer basis", trust.get("richer_basis_modes")),
                               ("full_order", "whole FE brake", trust.get("full_order_modes"))):
        if name in c and c[name] is not None:
            parts.append(f"{label} ({modes} modes): {c[name]['mu_cr']:.4f}")
    parts.append("in the trust band" if c["in_trust_band"] else "OUTSIDE the trust band")
    return ("converged: " if row["converged"] else "NOT converged: ") + "; ".join(parts)


def _map_basis(summary: dict) -> str:
    """How the lining-stiffness map's numbers were made, for the advice taken from it."""
    lsm = summary.get("lining_stiffness_map") or {}
    basis, best = lsm.get("basis") or {}, (summary.get("design") or {}).get("lining_map", {}).get("best")
    if basis.get("kind") != "parametric":
        return ""
    here = (summary.get("design") or {}).get("lining_map", {}).get("best_estimated_relative_error")
    factor = basis.get("estimate_factor", 1.0)
    text = (f" on the parametric basis: mu_cr within {factor * basis['max_estimated_relative_error']:.1e} of the "
            f"points' own coupled modes ({factor:g} x the residual estimate"
            + ("" if here is None else f"; {factor * here:.1e} at k = {best:g}") + ")")
    if basis.get("checks"):
        text += (f"; exact re-solves at {len(basis['checks'])} points differ by at most "
                 f"{basis['max_mu_cr_relative_difference']:.1e}")
    return text


def _derivative_source(step: dict) -> str:
    """How a design step's derivative was made."""
    return ("on the parametric basis: the coupled modes follow the parameter, as in separate runs"
            if step.get("basis") == "parametric" else "analytic")


def _direction(summary: dict) -> str:
    """The design direction in words (from ``summary["design"]``)."""
    design = summary.get("design") or {}
    out = []
    lm = design.get("lining_map")
    if lm:
        if lm["best"] == lm["nominal"] and lm["nominal_mu_cr_min"] == 0:
            out.append("no lining stiffness of the map helps: at every k of it a mode is unstable without friction")
        elif lm["best"] == lm["nominal"]:
            out.append(f"the nominal lining stiffness is already the best of the map (k = {lm['nominal']:g})")
        elif lm["best_mu_cr_min"] is None:
            out.append(f"a lining stiffness k = {lm['best']:g} (x nominal) makes the brake stable up to "
                       f"mu = {summary['mu_range'][1]:g} (lining-stiffness map)")
        else:
            now = lm["nominal_mu_cr_min"]
            gain = ("" if now is None else " (from unstable without friction at the nominal k)" if now == 0
                    else f" ({lm['best_mu_cr_min'] / now - 1:+.0%})")
            out.append(f"lining stiffness k = {lm['best']:g} (x nominal) raises mu_cr,min to "
                       f"{lm['best_mu_cr_min']:.4f}{gain}, then set by {modes_text(lm['best_pair'])} "
                       f"(lining-stiffness map{_map_basis(summary)}; its points are not convergence-checked)")
    steps = design.get("steps") or []
    if design.get("steps_note"):
        out.append(design["steps_note"])
    if steps and steps[0]["mu_cr_change"] > 0:
        s = steps[0]
        unit = "" if s["unit"] == "-" else f" {s['unit']}"
        step = f"{s['step'] / abs(s['nominal']):+.0%}" if s["nominal"] != 0 else f"{s['step']:+.3g}{unit}"
        if s.get("beyond_range"):  # the linear estimate leaves the range: say that, not a number
            out.append(f"locally, {step} {s['meaning']} ({s['parameter']}) moves the onset of this pair "
                       f"beyond mu = {summary['mu_range'][1]:g} by the linear estimate (d mu_cr / dp = "
                       f"{s['d_mu_cr']:.3g}, {_derivative_source(s)}; the pair is that sensitive to it)")
        else:
            out.append(f"locally, {step} {s['meaning']} ({s['parameter']}) raises mu_cr of this pair by "
                       f"{s['mu_cr_change']:.4f} (d mu_cr / dp = {s['d_mu_cr']:.3g}, {_derivative_source(s)})")
    return "; ".join(out) + "." if out else "nothing computed."


def _verdict(summary: dict) -> list[str]:
    """The box at the top: whether the brake squeals, where, how sure, and what would help."""
    trust, top = summary["trust"], summary.get("headline")
    plain = summary.get("without_damping")
    damped = plain is not None
    kind = brake_kind(summary)
    lo, hi = trust["band_hz"]
    mu0, mu1 = summary["mu_range"]
    if top is None:
        title = f"No squeal predicted: no converged instability for mu = {mu0:g} .. {mu1:g}"
        rows = []
        attrs = "data-mu-cr='none'"
    else:
        phase = top["phases"][0] if len(set(top["phases"])) == 1 else "mixed"
        title = (f"Squeal predicted: {top['frequency_hz']:.0f} Hz from mu = {onset_text(top, 4)} "
                 f"({modes_text(top['modes'])})")
        until = ("stays unstable to the end of the range" if top["mu_end"] is None
                 else f"stable again from mu = {end_text(top, 4)}")
        rows = [
            ("critical friction mu_cr,min", f"{onset_text(top, 4)}, {_how(top, damped)} ({until})"
             + ("" if top["onset_refined"] else "; onset within one friction step below")),
            ("squeal frequency", f"{top['frequency_hz']:.0f} Hz"),
            (f"{stator(kind)} phase", phase_words(kind, phase)),
            ("convergence", _checks_text(top, trust)),
        ]
        attrs = (f"data-mu-cr='{top['mu_cr']!r}' data-frequency-hz='{top['frequency_hz']!r}' "
                 f"data-pair='{top['modes'][0]}/{top['modes'][1]}' data-phase='{html.escape(phase)}'")
    rows += [
        ("friction range analysed", f"mu = {mu0:g} .. {mu1:g}; trusted frequencies {lo:.0f}-{hi:.0f} Hz"),
        ("squeal propensity", f"{summary['squeal_propensity']:.3f} = 1 - mu_cr,min / mu_max (0: no converged "
         "instability up to mu_max; 1: unstable without friction)"),
        ("what would help", _direction(summary)),
        *([("without damping", _undamped_text(top, plain))] if damped else []),
        ("model", trust["model"]),
    ]
    body = "".join(f"<tr><th>{html.escape(k)}</th><td>{html.escape(v)}</td></tr>" for k, v in rows)
    lines = [f"<section class='verdict {'squeal' if top else 'quiet'}' id='verdict' {attrs} "
             f"data-propensity='{summary['squeal_propensity']!r}'>",
             f"<h2>{html.escape(title)}</h2><table class='facts'>{body}</table>"]
    others = [r for r in summary["instabilities"] if r is not top and not r["converged"]]
    close = [r for r in others if r["checks"]["in_trust_band"] and not r["checks"].get("resolved_by_mesh", True)
             and (top is None or r["mu_cr"] < top["mu_cr"])]
    if close:
        pairs = "; ".join(f"{pair_text(r['modes'])} at mu_cr {r['mu_cr']:.4f}, {r['frequency_hz']:.0f} Hz "
                          f"(static gap {r['checks']['static_gap_hz']:.1f} Hz)" for r in close)
        lines.append(f"<p class='warn'>Lower onsets of nearly coincident modes, whose mu_cr the mesh "
                     f"cannot resolve: {html.escape(pairs)}. Treat them as possible squeal at low "
                     "friction, not as numbers.</p>")
    converged = [r for r in summary["instabilities"] if r["converged"] and r is not top]
    if converged:
        lines.append("<p>Further converged instabilities: " + html.escape("; ".join(
            f"{modes_text(r['modes'])} from mu = {onset_text(r, 4)} at {r['frequency_hz']:.0f} Hz"
            for r in converged)) + ".</p>")
    if others:
        lines.append(f"<p>{len(others)} further merging pair(s) are not converged or lie outside the "
                     "trust band; they are listed below, flagged, and never the headline.</p>")
    if damped:
        lines += _side_by_side(summary["instabilities"], plain)
    lines.append("</section>")
    return lines


def _how(row: dict, damped: bool) -> str:
    """How an instability starts: an undamped pair merges; a damped root grows, with a partner
    it couples with or alone."""
    a, b = row["modes"]
    if not damped:
        return f"modes {a}/{b} merge"
    return f"mode {a} grows on its own (no partner)" if a == b else f"modes {a}/{b} couple (damped flutter)"


def _undamped_text(top: dict | None, plain: dict) -> str:
    """The damped headline against the same brake's without damping (checked alike)."""
    base = plain["headline"]
    if base is None:
        was = "no converged instability without damping"
    else:
        was = (f"without damping mu_cr,min = {onset_text(base, 4)} ({modes_text(base['modes'])}, "
               f"{base['frequency_hz']:.0f} Hz)")
    if top is None or base is None:
        return was + "."
    change = top["mu_cr"] - base["mu_cr"]
    word = "raises" if change > 0 else "lowers"
    return (f"{was}; the damping {word} it by {abs(change):.4f}"
            + (" -- destabilisation by damping" if change < 0 else "") + ".")


def _side_by_side(damped_rows: list[dict], plain: dict) -> list[str]:
    """The converged unstable modes with and without damping, one row per instability, the same
    one side by side where the matching rule of the checks finds it in both."""
    ours = [r for r in damped_rows if r["converged"]]
    free = list(plain["converged"])  # undamped instabilities not matched yet
    rows = []
    for r in ours:
        i = closest(r["frequency_hz"], r["mu_cr"], record_phase(r),
                    [(x["frequency_hz"], x["mu_cr"], record_phase(x)) for x in free])
        x = None if i is None else free.pop(i)
        rows.append([modes_text(r["modes"]), onset_text(r, 4), f"{r['frequency_hz']:.0f}",
                     "-" if x is None else modes_text(x["modes"]), "stable" if x is None else onset_text(x, 4),
                     "-" if x is None else f"{x['frequency_hz']:.0f}"])
    rows += [["-", "stable", "-", modes_text(x["modes"]), onset_text(x, 4), f"{x['frequency_hz']:.0f}"] for x in free]
    if not rows:
        return ["<p>No converged instability with or without damping.</p>"]
    return ["<h3>With and without damping (converged instabilities)</h3>",
            _table(["damped: modes", "mu_cr", "Hz", "undamped: modes", "mu_cr", "Hz"], rows, "sbs")]


def brake_kind(summary: dict) -> str:
    """The kind of brake of a ``summary.json`` (``brake.kind``; a drum for summaries before it)."""
    return summary["case"].get("brake", {}).get("kind", "drum")


#: The inputs shown in "the case at a glance", by kind of brake.
KEY_INPUTS = {
    "drum": ("drum.inner_radius", "drum.ring_width", "drum.ring_thickness", "drum.bolt_hole_count", "shoe.arc_deg",
             "lining.arc_deg", "lining.width", "lining.thickness", "drum_material.youngs_modulus",
             "shoe_material.youngs_modulus", "lining_material.youngs_modulus_r", "lining_material.youngs_modulus_theta",
             "placement.shoe_angles_deg", "placement.rotation", "placement.arrangement", "supports.hydraulic_stiffness",
             "analysis.lining_stiffness_scale", "contact.n_theta", "contact.n_z", "mesh.drum_size", "mesh.shoe_size"),
    "disc": ("disc.outer_radius", "disc.thickness", "disc.hat_radius", "disc.hat_height", "disc.bolt_hole_count",
             "pad.inner_radius", "pad.outer_radius", "pad.arc_deg", "pad.thickness", "pad.backing_thickness",
             "disc_material.youngs_modulus", "friction_material.youngs_modulus_z", "friction_material.youngs_modulus_r",
             "caliper.piston_stiffness", "caliper.finger_stiffness", "caliper.abutment_stiffness", "placement.rotation",
             "analysis.lining_stiffness_scale", "contact.n_theta", "contact.n_r", "mesh.disc_size", "mesh.pad_size"),
}


def _field(section: str, key: str):
    from brakefe.params import Case

    return next(f for f in dataclasses.fields(getattr(Case(), section)) if f.name == key)


def _imported(summary: dict) -> dict | None:
    """The components read from mesh files: the sections and fields their meshes decide, and a
    paragraph naming the files and the friction interface fitted on them."""
    case, interface = summary["case"], summary.get("interface") or {}
    shoe = ("shoe.*", "lining.arc_deg", "lining.width", "lining.thickness")  # the lining's profile is the case's
    decided = {"drum": ("drum.*",), "shoe": shoe,
               **{c: (*shoe, *(f"placement.{f}" for f in IN_PLACE_REPLACES)) for c in IN_PLACE_SHOES},
               "disc": ("disc.*",), "pad": tuple(f"pad.{k}" for k in PadGeometry.SHAPE_FIELDS)}
    files = [(c, case[c].get("mesh") or case[c].get("cad"), case[c]["units"]) for c in decided
             if case.get(c, {}).get("mesh") or case.get(c, {}).get("cad")]
    if not files:
        return None
    own = ("mesh", "cad", "units", "groups")
    fields = list(dict.fromkeys(f"{s}.{k}" for c, _, _ in files for d in decided[c] for s, _, k in [d.partition(".")]
                                for k in (case[s] if k == "*" else (k,)) if k not in own))
    named = "; ".join(f"{c} from {Path(f).name} ({u}; groups {', '.join(f'{k} = {v}' for k, v in case[c]['groups'])})"
                      for c, f, u in files)
    if interface.get("kind") == "annulus":
        found = (f"the pads' friction material {interface['inner_radius'] * 1e3:.4f}-"
                 f"{interface['outer_radius'] * 1e3:.4f} mm, arc {interface['arc_deg']:.4f} deg, thickness "
                 f"{interface['thickness'] * 1e3:.4f} mm, on the disc's faces z = "
                 f"{', '.join(f'{z * 1e3:.4f}' for z in interface['faces_z'])} mm")
    else:
        found = f"radius {interface['radius'] * 1e3:.4f} mm; " + "; ".join(
            f"shoe {i + 1} at {lin['angle_deg']:.4f} deg, z = {lin['offset'] * 1e3:.4f} mm: lining arc "
            f"{lin['arc_deg']:.4f} deg, width {lin['width'] * 1e3:.4f} mm, thickness {lin['thickness'] * 1e3:.4f} mm"
            for i, lin in enumerate(interface.get("linings") or []))
    sections = list(dict.fromkeys(d.partition(".")[0] for c, _, _ in files for d in decided[c] if d.endswith("*")))
    unused = [f"the geometry fields of [{s}]" for s in sections] + [f for f in fields if f.partition(".")[0] not in sections]
    read = ", ".join(interface.get("fitted") or []) or "none"
    text = (f"<p>Imported meshes or CAD: {html.escape(named)}. {', '.join(unused).capitalize()} are not used: the files "
            f"decide them{' (each shoe in place where its file puts it)' if 'placement.axial_offset' in fields else ''}. "
            f"The friction interface (read on the meshes of: {read}; the rest from the tables): {found}.</p>")
    return {"fields": fields, "text": text}


def _glance(summary: dict, out: Path) -> list[str]:
    """Key inputs (units, ASSUMED marked), meshes and model, and the picture of the brake."""
    from brakefe.params import Case

    case, rows, assumed = summary["case"], [], 0
    kind = brake_kind(summary)
    for section in (s for s in kind_sections(kind) if s in case):
        for f in dataclasses.fields(getattr(Case(), section)):
            assumed += "ASSUMED" in f.metadata.get("doc", "") and read_by(kind, f"{section}.{f.name}")
    damped = summary.get("without_damping") is not None
    for name in KEY_INPUTS[kind] + (tuple(f"damping.{k}" for k in case["damping"]) if damped else ()):
        section, key = name.split(".")
        meta = _field(section, key).metadata
        rows.append([name, case[section][key], meta.get("unit") or "-", meta.get("doc", ""),
                     "ASSUMED" if "ASSUMED" in meta.get("doc", "") else ""])
    imported = _imported(summary)
    if imported:  # the fields an imported mesh decides are not used: shown as such
        unused = set(imported["fields"])
        rows = [[r[0], "not used: from the mesh" if r[0] in unused else r[1], *r[2:]] for r in rows]
    comp = summary["components"]
    meshes = "; ".join(f"{n}: {c['n_nodes']:,} nodes, {c['n_elements']:,} {c.get('element', 'tetra10')}, {c['n_dofs']:,} DOFs, "
                       f"{c['mass_kg']:.2f} kg" for n, c in comp.items())
    lo, hi = summary["trust"]["band_hz"]
    parts = ["<h2>The case at a glance</h2>",
             f"<p>Meshes: {html.escape(meshes)}. Model: {html.escape(summary['trust']['model'])} "
             f"({summary['coupled']['n_modes']} coordinates); trusted frequencies {lo:.0f}-{hi:.0f} Hz. "
             f"{assumed} inputs are not given by the paper and ASSUMED (marked; all in the full case "
             "at the end).</p>",
             *([imported["text"]] if imported else []),
             _table(["input", "value", "unit", "meaning", ""], rows, "inputs")]
    if summary.get("brake_picture"):
        parts.append(_img(out / summary["brake_picture"], "the brake as analysed", PICTURE_CAPTIONS[kind]
                          + " The centroids of the virtual contact elements (orange) are where the lining springs and "
                          "friction act; the supports of non-zero stiffness are drawn in the colours the picture "
                          "names: a spring between two node sets as the line joining their centroids, a spring to "
                          "ground as a short line along its direction ending in a cube."))
    return parts


#: What the picture of the brake shows, by kind of brake.
PICTURE_CAPTIONS = {
    "drum": "The brake as analysed: drum (grey; left, its front half cut away), the shoes with their linings (blue).",
    "disc": "The brake as analysed: disc (grey; left, its front half cut away), the outboard and inboard pads (blue), "
            "each its friction material on its backing plate.",
}
#: How the squeal modes are drawn, by kind of brake.
SQUEAL_CAPTIONS = {
    "drum": "drum and both shoes deformed (largest displacement drawn as 4 % of the drum diameter: a mode's "
            "amplitude is arbitrary), coloured by the displacement relative to its largest. Left: oblique view with "
            "the front half of the drum cut away; right: along the drum axis from the open side, where the shoes' "
            "radial motion shows their phase.",
    "disc": "disc and both pads deformed (largest displacement drawn as 4 % of the disc diameter: a mode's amplitude "
            "is arbitrary), coloured by the displacement relative to its largest. Left: oblique view with the front "
            "half of the disc cut away; right: along the disc axis from the hat's side; the pads' phase is their "
            "motion along the axis.",
}
#: What to read from each figure.
CAPTIONS = {
    "frequency_and_growth_vs_mu": (
        "Each line is one mode: its frequency (top) and growth rate (bottom) as friction rises. "
        "Where two lines meet (marked with their mode numbers) the two modes merge and one of them "
        "grows: that is squeal. Coloured: the merging pairs; grey: modes that stay stable; shaded: "
        "frequencies above the trust band, where the model is not converged."),
    "lining_stiffness_map": (
        "How the critical friction (bottom; higher is better) and the coupled frequencies (top) "
        "change with the lining stiffness. The nominal lining is marked with a dashed line, the most "
        "stable lining of the range with a star; the labels name the pair that sets mu_cr,min."),
    "whole_brake_frequency_and_growth_vs_mu": (
        "The same friction sweep for the whole FE brake on its coupled modes: the reference the "
        "paper's component basis is checked against."),
}


def _check_cell(r: dict, name: str, modes: int | None) -> str:
    return _other(r["checks"].get(name), modes) if name in r["checks"] else "not checked"


_STYLE = (
    "body{font-family:sans-serif;max-width:1200px;margin:2em auto;color:#222;line-height:1.4}"
    "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:3px 8px;"
    "text-align:right}th{background:#eee}img{max-width:100%}figure{margin:1em 0}"
    "figcaption{color:#444;max-width:900px}.warn{color:#a40}"
    ".verdict{border:3px solid #333;padding:.4em 1em;margin:1em 0}.verdict h2{margin:.3em 0}"
    ".verdict.squeal{border-color:#d55e00;background:#fff5ee}.verdict.quiet{border-color:#009e73;"
    "background:#f0fff8}.facts th{text-align:left;background:none;border:none;padding-right:1em;"
    "vertical-align:top}.facts td{text-align:left;border:none}.inputs td:first-child,"
    ".inputs td:nth-child(4){text-align:left}"
)


def _squeal_section(summary: dict, out: Path) -> list[str]:
    shots = [s for s in summary["squeal_modes"] if s.get("png")]
    if not shots:
        return []
    kind = brake_kind(summary)
    parts = ["<h2>Squeal modes</h2>",
             f"<p>Each trusted unstable mode at its onset, {SQUEAL_CAPTIONS[kind]} The animation is one period "
             "of the complex mode, Re(v) cos wt - Im(v) sin wt.</p>"]
    if summary.get("viewer"):
        parts.append(f"<p><b><a href='{html.escape(summary['viewer'])}'>Turn them in 3-D</a></b> "
                     f"({html.escape(summary['viewer'])}: one self-contained page, works offline in "
                     "any browser with WebGL 2; drag to turn, wheel to zoom).</p>")
    for s in shots:
        rotors = "".join(f", {name} {k} nodal diameter{'s' if k != 1 else ''} ({100 * share:.0f} % of its motion)"
                         for name, (k, share) in s.get("nodal_diameters", {}).items())
        label = (f"{modes_text(s['modes'])}: mu_cr = {s['mu_cr']:.4f}, "
                 f"{s['frequency_hz']:.0f} Hz, {stators(kind)} {' / '.join(sorted(set(s['phases'])))}{rotors}")
        parts.append(f"<h3>{html.escape(label)}</h3>")
        parts.append(_img(out / s["png"], label, f"{label}: at the instant of largest displacement."))
        if s.get("gif"):
            parts.append(_img(out / s["gif"], f"{label}, animated",
                              f"{label}: one period of the motion (ParaView: {s['vtu']})."))
    return parts


def write_report(summary: dict, out: Path) -> Path:
    """Write ``out/report.html`` from the run summary and the pictures in ``out``."""
    comp = summary["components"]
    trust = summary["trust"]
    basis_cols = [("nested_basis", "nested basis", trust.get("nested_basis_modes")),
                  ("richer_basis", "richer basis", trust.get("richer_basis_modes")),
                  ("full_order", "whole FE brake", trust.get("full_order_modes"))]
    basis_cols = [c for c in basis_cols if c[2]]
    parts = [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
        f"<title>brakefe squeal report</title><style>{_STYLE}</style></head><body>",
        "<h1>Drum brake squeal report</h1>",
        *_verdict(summary),
        *_glance(summary, out),
        *_squeal_section(summary, out),
    ]
    if summary.get("renders_skipped"):
        parts.append(f"<p class='warn'>Pictures skipped: "
                     f"{html.escape('; '.join(summary['renders_skipped']))}</p>")
    parts.append("<h2>Figures</h2>")
    for name, rel in summary["figures"].items():
        parts.append(_img(out / rel, name.replace("_", " "), CAPTIONS.get(name)))
    parts += [
        "<h2>Every instability and its checks</h2>",
        f"<p>Friction range mu = {summary['mu_range'][0]:g} .. {summary['mu_range'][1]:g}. "
        f"Trust rule: {html.escape(trust['rule'])}. "
        + (f"<span id='gap-rule'{'' if trust['gap_rule']['measured_for_this_brake'] else ' class=warn'}>Its "
           f"{html.escape(trust['gap_rule']['statement'])}.</span> " if trust.get("gap_rule") else "")
        + "Each row is one interval of flutter, from its "
        "onset mu_cr to mu_end, where the pair splits again ('-': still merged at the end of the "
        "range); a pair may merge more than once. '&lt;=x': a boundary root finding could not "
        "refine, within one friction step below the grid value x. Full-order residual: the squeal mode "
        "at its onset expanded on the whole FE brake, its relative residual in the full non-symmetric "
        "problem (energy dual norm; its square is the relative change of the root it implies): small where "
        "the whole brake has the root.</p>",
        _table(
            ["modes", "mu_cr", "mu_end", "squeal frequency [Hz]", "phases", "compatible", "in trust band", "converged",
             "mu_cr, contact grid doubled", *[f"{label}: modes, mu_cr, Hz" for _, label, _ in basis_cols],
             "full-order residual"],
            [[pair_text(r["modes"]), onset_text(r, 4), end_text(r, 4), f"{r['frequency_hz']:.1f}",
              " / ".join(r["phases"]), "yes" if r["compatible"] else "no",
              "yes" if r["checks"]["in_trust_band"] else "no",
              "yes" if r["converged"] else "NOT CONVERGED",
              "-" if r["checks"]["contact_mesh_doubled_mu_cr"] is None
              else f"{r['checks']['contact_mesh_doubled_mu_cr']:.4f}",
              *[_check_cell(r, name, modes) for name, _, modes in basis_cols],
              "-" if r["checks"].get("full_order_residual") is None else f"{r['checks']['full_order_residual']:.1e}"]
             for r in summary["instabilities"]],
        ),
    ]
    parts += _missing(trust.get("richer_basis_only"),
                      f"With {trust['richer_basis_modes']} modes per component these pairs (in the trust "
                      "band) also merge, which the reported basis misses:")
    parts += _missing(trust.get("full_order_only"),
                      f"The whole FE brake ({trust['full_order_modes']} coupled modes) also has these "
                      "merging pairs in its trust band, which the reported model misses:")
    parts += [
        "<h2>Components</h2>",
        _table(
            ["component", "nodes", "DOFs", "mass [kg]", "modes", "first elastic [Hz]", "highest [Hz]"],
            [[name, c["n_nodes"], c["n_dofs"], f"{c['mass_kg']:.3f}",
              len(c["frequencies_hz"]) if "frequencies_hz" in c else "-",
              f"{c['frequencies_hz'][c.get('n_rigid_body_modes', 0)]:.1f}" if "frequencies_hz" in c else "-",
              f"{c['frequencies_hz'][-1]:.1f}" if "frequencies_hz" in c else "-"] for name, c in comp.items()],
        ),
        f"<p>brakefe {html.escape(summary['version'])}: friction-coupled model of Huang, Krousgrill "
        "&amp; Bajaj (2006).</p>",
        "<h2>The whole case</h2>",
    ]
    kind = brake_kind(summary)
    for section in kind_sections(kind):  # the sections and fields this kind of brake reads
        values = summary["case"].get(section, {})
        parts.append(f"<h3>[{html.escape(section)}]</h3>")
        parts.append(_table(["key", "value"], [[k, v] for k, v in values.items() if read_by(kind, f"{section}.{k}")]))
    parts.append("</body></html>")
    path = out / "report.html"
    atomic_write_text(path, "\n".join(parts))
    return path


#: A transient's state in the report's words.
_TRANSIENT_STATES = {"decays": "decays: no squeal", "limit_cycle": "grows into a limit cycle: squeal",
                     "irregular": "saturates by contact loss, irregular: squeal, several modes at once",
                     "grows": "still growing at the end of the run: run longer"}


def write_transient_report(data: dict, out: Path) -> Path:
    """Write ``out/transient.html`` from ``transient.json``'s ``data`` and its figures: the
    verdict first (what each friction value's motion reached, which CEA root dominates it), then
    per mu the CEA's unstable roots with their fitted and predicted growth and energy shares."""
    runs, st = data["results"], data["settings"]
    lines = []
    for r in runs:
        top = r["modes"][0] if r["modes"] else None
        lines.append(f"<li><b>mu = {r['mu']:g}</b>: {html.escape(_TRANSIENT_STATES[r['state']])}"
                     + (f"; dominant line {r['dominant_frequency_hz']:.0f} Hz, openings up to "
                        f"{r['max_opening_over_lift_off']:.1f} x lift-off, {100 * r['open_fraction']['mean']:.0f} % "
                        f"of the contact open, most energy in the CEA root at {top['frequency_hz']:.0f} Hz "
                        f"({100 * top['energy_share']:.0f} %)" if top and r["state"] != "decays" else "")
                     + "</li>")
    parts = ["<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
             f"<title>brakefe transient</title><style>{_STYLE}</style></head><body>",
             "<h1>Does it really squeal? Transients of the reduced brake</h1>",
             "<div class='verdict'><ul>" + "".join(lines) + "</ul></div>",
             f"<p>Each run: {st['duration_s']:g} s from a seeded perturbation ({st['amplitude']:g} of the lift-off "
             f"opening, seed {st['seed']}), brake pressure {st['lining_pressure_pa']:g} Pa, sliding speed "
             f"{st['sliding_speed_m_s']:g} m/s, friction law '{html.escape(st['friction_law'])}', integrator "
             + (f"ETD4 (exponential time differencing, the linearisation exact, step {1e6 * st['step_s']:.2f} us)"
                if st["method"] == "ETD4" and st.get("step_s") else f"{html.escape(st['method'])} (rtol {st['rtol']:g})")
             + f", {html.escape(st['basis'])} basis. The lining "
             "springs act only in compression about the preload; the growth rates are fitted to each CEA "
             "root's modal amplitude while the motion is linear, the energy shares late in the run. The sound "
             "power is an estimate with radiation efficiency 1 (an upper bound).</p>"]
    for r in runs:
        parts += [f"<h2>mu = {r['mu']:g}</h2>",
                  _table(["state", "dominant [Hz]", "largest opening / lift-off", "contact open (mean, max)",
                          "rotor surface velocity RMS [m/s]", "sound power [dB re 1 pW], estimate"],
                         [[_TRANSIENT_STATES[r["state"]], f"{r['dominant_frequency_hz']:.0f}",
                           f"{r['max_opening_over_lift_off']:.3g}",
                           f"{100 * r['open_fraction']['mean']:.1f} %, {100 * r['open_fraction']['max']:.1f} %",
                           f"{r['rms_rotor_velocity_m_s']:.3g}", f"{r['sound_power_level_db_estimate']:.0f}"]])]
        if r["modes"]:
            parts.append(_table(["CEA root [Hz]", "CEA growth Re(lambda) [1/s]", "fitted growth [1/s]",
                                 "energy share"],
                                [[f"{m['frequency_hz']:.1f}", f"{m['cea_growth_rate']:.2f}",
                                  "-" if m["linear_growth_rate"] != m["linear_growth_rate"]
                                  else f"{m['linear_growth_rate']:.2f}", f"{100 * m['energy_share']:.1f} %"]
                                 for m in r["modes"]]))
        parts.append(_img(out / r["figure"], f"transient at mu = {r['mu']:g}",
                          "envelope against the CEA growth; spectrum against the CEA frequencies; the share of "
                          "time each contact element is open"))
    parts.append("</body></html>")
    path = out / "transient.html"
    atomic_write_text(path, "\n".join(parts) + "\n")
    return path


def write_sweep_report(data: dict, out: Path) -> Path:
    """Write ``out/report.html`` for a foreign model's sweep along a parameter from
    ``stability.json``'s ``data`` and ``stability.png``: the verdict first (the onsets of
    instability, the lowest named), then the model reduction with its measured error, the table
    of every onset and end, the figure."""
    name, values = data["parameter"], data["values"]
    crossings = data["crossings"]
    onsets = [c for c in crossings if c["kind"] == "onset"]
    unstable_start = data["unstable_at_each_value"][0]
    span = f"{name} = {values[0]:g} to {values[-1]:g}"
    if onsets:
        low = min(onsets, key=lambda c: c[name])
        verdict = (f"<b>Unstable</b>: {len(onsets)} onset{'s' if len(onsets) > 1 else ''} of instability over {span} "
                   f"in {data['band_hz'][0]:g}-{data['band_hz'][1]:g} Hz; the first at <b>{name} = {low[name]:.6g}"
                   f"</b>, {low['frequency_hz']:.1f} Hz.")
    else:
        verdict = f"No onset of instability over {span} in {data['band_hz'][0]:g}-{data['band_hz'][1]:g} Hz."
    if unstable_start:
        verdict += f" {unstable_start} eigenvalue{'s are' if unstable_start > 1 else ' is'} already growing at {name} = {values[0]:g}."
    red = data["reduction"]
    if red is None:
        basis = f"<p>Solved on the full model ({data['model']['dofs']} DOFs) at every value.</p>"
    else:
        checks = ", ".join(f"{c['eigenvalue_error']:.1e} at {name} = {c['values'][name]:.6g}" for c in red["checks"])
        basis = (f"<p>Solved on a {html.escape(red['kind'])} basis of {red['dimension']} of {red['full_dimension']} DOFs"
                 + (f" (eigenvectors at {len(red['snapshot_values'])} values of {name})" if red["snapshot_values"] else "")
                 + f". Its error, against full solves (max_i min_j |lambda_i - lambda_j^r| / max_i |lambda_i|): "
                 f"<b>{red['error']:.1e}</b> ({checks}); largest subspace angle "
                 f"{max(c['subspace_angle_rad'] for c in red['checks']):.1e} rad.</p>")
    parts = ["<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
             f"<title>brakefe sweep</title><style>{_STYLE}</style></head><body>",
             f"<h1>Stability of {html.escape(Path(data['model']['file']).name)} along {html.escape(name)}</h1>",
             f"<div class='verdict'><p>{verdict}</p></div>", basis,
             _table(["", name, "frequency [Hz]"], [[c["kind"], f"{c[name]:.10g}", f"{c['frequency_hz']:.2f}"]
                                                 for c in crossings]) if crossings else "",
             _img(out / "stability.png", "eigenvalues along the parameter",
                  "frequency and real part of every tracked eigenvalue in the band (red: growing); the onsets "
                  "(down) and ends (up) refined to 1e-9 of the span"),
             "</body></html>"]
    path = out / "report.html"
    atomic_write_text(path, "\n".join(parts) + "\n")
    return path

