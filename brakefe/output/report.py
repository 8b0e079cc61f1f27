"""``report.html``: one self-contained page (figures embedded) of a ``brakefe run``."""

from __future__ import annotations

import base64
import html
from pathlib import Path

from brakefe.io import atomic_write_text
from brakefe.output.tables import end_text, onset_text

__all__ = ["write_report"]


def _img(path: Path, alt: str) -> str:
    data = base64.b64encode(path.read_bytes()).decode()
    return f'<figure><img alt="{html.escape(alt)}" src="data:image/png;base64,{data}"><figcaption>{html.escape(alt)}</figcaption></figure>'


def _table(head: list[str], rows: list[list[object]]) -> str:
    th = "".join(f"<th>{html.escape(str(h))}</th>" for h in head)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in r) + "</tr>" for r in rows)
    return f"<table><thead><tr>{th}</tr></thead><tbody>{body}</tbody></table>"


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
                   [[f"{x['modes'][0]}/{x['modes'][1]}", onset_text(x, 4), end_text(x, 4),
                     f"{x['frequency_hz']:.1f}"] for x in pairs])]


def _verdict(summary: dict) -> list[str]:
    """The first lines of the report: which pair sets mu_cr,min, and whether it is converged."""
    trust, top = summary["trust"], summary.get("headline")
    lo, hi = trust["band_hz"]
    mu0, mu1 = summary["mu_range"]
    if top is None:
        text = (f"No converged instability in the trust band {lo:.0f}-{hi:.0f} Hz for mu = {mu0:g} .. "
                f"{mu1:g}: no squeal predicted by this model.")
    else:
        phase = top["phases"][0] if len(set(top["phases"])) == 1 else " / ".join(top["phases"])
        until = ("stay merged to the end of the range" if top["mu_end"] is None
                 else f"split again at mu = {end_text(top, 4)}")
        text = (f"mu_cr,min = {onset_text(top, 4)}: modes {top['modes'][0]}/{top['modes'][1]} merge and "
                f"squeal at {top['frequency_hz']:.0f} Hz, shoes {phase} ({until}); converged (all "
                f"checks passed) and inside the trust band {lo:.0f}-{hi:.0f} Hz.")
        if not top["onset_refined"]:
            text += " Its onset could not be refined: it lies within one friction step below."
    others = [r for r in summary["instabilities"] if r is not top and not r["converged"]]
    close = [r for r in others if r["checks"]["in_trust_band"] and not r["checks"].get("resolved_by_mesh", True)
             and (top is None or r["mu_cr"] < top["mu_cr"])]
    lines = [f"<p class='verdict'><b>{html.escape(text)}</b></p>",
             f"<p>Model: {html.escape(trust['model'])}. Squeal propensity "
             f"1 - mu_cr,min / mu_max = {summary['squeal_propensity']:.3f}.</p>"]
    if close:
        pairs = "; ".join(f"{r['modes'][0]}/{r['modes'][1]} at mu_cr {r['mu_cr']:.4f}, {r['frequency_hz']:.0f} Hz "
                          f"(static gap {r['checks']['static_gap_hz']:.1f} Hz)" for r in close)
        lines.append(f"<p class='warn'>Lower onsets of nearly coincident modes, whose mu_cr the mesh "
                     f"cannot resolve: {html.escape(pairs)}. Treat them as possible squeal at low "
                     "friction, not as numbers.</p>")
    if others:
        lines.append(f"<p>{len(others)} further merging pair(s) are not converged or lie outside the "
                     "trust band; they are listed below, flagged, and never the headline.</p>")
    return lines


def _check_cell(r: dict, name: str, modes: int | None) -> str:
    return _other(r["checks"].get(name), modes) if name in r["checks"] else "not checked"


def write_report(summary: dict, out: Path) -> Path:
    """Write ``out/report.html`` from the run summary and the figures in ``out``."""
    comp = summary["components"]
    trust = summary["trust"]
    basis_cols = [("nested_basis", "nested basis", trust.get("nested_basis_modes")),
                  ("richer_basis", "richer basis", trust.get("richer_basis_modes")),
                  ("full_order", "whole FE brake", trust.get("full_order_modes"))]
    basis_cols = [c for c in basis_cols if c[2]]
    parts = [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
        "<title>brakefe squeal report</title><style>",
        "body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}",
        "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:3px 8px;"
        "text-align:right}th{background:#eee}img{max-width:100%}figure{margin:1em 0}",
        ".warn{color:#a40}.verdict{font-size:1.2em;border:2px solid #333;padding:.6em}</style></head><body>",
        "<h1>Drum brake squeal report</h1>",
        *_verdict(summary),
        f"<p>brakefe {html.escape(summary['version'])}: friction-coupled model of Huang, Krousgrill "
        "&amp; Bajaj (2006).</p>",
        "<h2>Components</h2>",
        _table(
            ["component", "nodes", "DOFs", "mass [kg]", "modes", "first elastic [Hz]", "highest [Hz]"],
            [[name, c["n_nodes"], c["n_dofs"], f"{c['mass_kg']:.3f}",
              len(c["frequencies_hz"]) if "frequencies_hz" in c else "-",
              f"{c['frequencies_hz'][c.get('n_rigid_body_modes', 0)]:.1f}" if "frequencies_hz" in c else "-",
              f"{c['frequencies_hz'][-1]:.1f}" if "frequencies_hz" in c else "-"] for name, c in comp.items()],
        ),
        "<h2>Unstable modes</h2>",
        f"<p>Friction range mu = {summary['mu_range'][0]:g} .. {summary['mu_range'][1]:g}. "
        f"Trust rule: {html.escape(trust['rule'])}. Each row is one interval of flutter, from its "
        "onset mu_cr to mu_end, where the pair splits again ('-': still merged at the end of the "
        "range); a pair may merge more than once. '&lt;=x': a boundary root finding could not "
        "refine, within one friction step below the grid value x.</p>",
        _table(
            ["modes", "mu_cr", "mu_end", "squeal frequency [Hz]", "phases", "compatible", "in trust band", "converged",
             "mu_cr, contact grid doubled", *[f"{label}: modes, mu_cr, Hz" for _, label, _ in basis_cols]],
            [[f"{r['modes'][0]}/{r['modes'][1]}", onset_text(r, 4), end_text(r, 4), f"{r['frequency_hz']:.1f}",
              " / ".join(r["phases"]), "yes" if r["compatible"] else "no",
              "yes" if r["checks"]["in_trust_band"] else "no",
              "yes" if r["converged"] else "NOT CONVERGED",
              "-" if r["checks"]["contact_mesh_doubled_mu_cr"] is None
              else f"{r['checks']['contact_mesh_doubled_mu_cr']:.4f}",
              *[_check_cell(r, name, modes) for name, _, modes in basis_cols]]
             for r in summary["instabilities"]],
        ),
    ]
    parts += _missing(trust.get("richer_basis_only"),
                      f"With {trust['richer_basis_modes']} modes per component these pairs (in the trust "
                      "band) also merge, which the reported basis misses:")
    parts += _missing(trust.get("full_order_only"),
                      f"The whole FE brake ({trust['full_order_modes']} coupled modes) also has these "
                      "merging pairs in its trust band, which the reported model misses:")
    parts.append("<h2>Figures</h2>")
    for name, rel in summary["figures"].items():
        parts.append(_img(out / rel, name.replace("_", " ")))
    shots = [s for s in summary["squeal_modes"] if s["png"]]
    if shots:
        parts.append("<h2>Squeal mode shapes at onset</h2>")
        parts += [_img(out / s["png"], f"modes {s['modes'][0]}/{s['modes'][1]}") for s in shots]
    if summary.get("renders_skipped"):
        parts.append(f"<p class='warn'>Mode-shape pictures skipped: "
                     f"{html.escape('; '.join(summary['renders_skipped']))}</p>")
    parts.append("<h2>Case</h2>")
    for section, values in summary["case"].items():
        parts.append(f"<h3>[{html.escape(section)}]</h3>")
        parts.append(_table(["key", "value"], [[k, v] for k, v in values.items()]))
    parts.append("</body></html>")
    path = out / "report.html"
    atomic_write_text(path, "\n".join(parts))
    return path
