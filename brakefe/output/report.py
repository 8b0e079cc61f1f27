"""``report.html``: one self-contained page (figures embedded) of a ``brakefe run``."""

from __future__ import annotations

import base64
import html
from pathlib import Path

from brakefe.io import atomic_write_text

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
            _table(["modes", "mu_cr", "frequency [Hz]"],
                   [[f"{x['modes'][0]}/{x['modes'][1]}", f"{x['mu_cr']:.4f}", f"{x['frequency_hz']:.1f}"]
                    for x in pairs])]


def write_report(summary: dict, out: Path) -> Path:
    """Write ``out/report.html`` from the run summary and the figures in ``out``."""
    comp = summary["components"]
    parts = [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
        "<title>brakefe squeal report</title><style>",
        "body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}",
        "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:3px 8px;"
        "text-align:right}th{background:#eee}img{max-width:100%}figure{margin:1em 0}",
        ".warn{color:#a40}</style></head><body>",
        f"<h1>Drum brake squeal report</h1><p>brakefe {html.escape(summary['version'])}: "
        "reduced friction-coupled model of Huang, Krousgrill &amp; Bajaj (2006).</p>",
        "<h2>Components</h2>",
        _table(
            ["component", "nodes", "DOFs", "mass [kg]", "modes", "first elastic [Hz]", "highest [Hz]"],
            [[name, c["n_nodes"], c["n_dofs"], f"{c['mass_kg']:.3f}", len(c["frequencies_hz"]),
              f"{c['frequencies_hz'][c.get('n_rigid_body_modes', 0)]:.1f}",
              f"{c['frequencies_hz'][-1]:.1f}"] for name, c in comp.items()],
        ),
        "<h2>Unstable modes</h2>",
        f"<p>Friction range mu = {summary['mu_range'][0]:g} .. {summary['mu_range'][1]:g}; "
        f"mu_cr,min = {'none (stable)' if summary['mu_cr_min'] is None else format(summary['mu_cr_min'], '.4f')}. "
        f"Trust rule: {html.escape(summary['trust']['rule'])}.</p>",
        _table(
            ["modes", "mu_cr", "squeal frequency [Hz]", "phases", "compatible", "converged",
             "mu_cr, contact grid doubled", "richer basis: modes, mu_cr, Hz",
             "whole FE brake: modes, mu_cr, Hz"],
            [[f"{r['modes'][0]}/{r['modes'][1]}", f"{r['mu_cr']:.4f}", f"{r['frequency_hz']:.1f}",
              " / ".join(r["phases"]), "yes" if r["compatible"] else "no",
              "yes" if r["converged"] else "NOT CONVERGED",
              "-" if r["checks"]["contact_mesh_doubled_mu_cr"] is None
              else f"{r['checks']['contact_mesh_doubled_mu_cr']:.4f}",
              _other(r["checks"]["richer_basis"], summary["trust"]["richer_basis_modes"]),
              _other(r["checks"]["full_order"], summary["trust"]["full_order_modes"])]
             for r in summary["instabilities"]],
        ),
    ]
    trust = summary["trust"]
    parts += _missing(trust.get("richer_basis_only"),
                      f"With {trust['richer_basis_modes']} modes per component these pairs (below half "
                      "the cut-off) also merge, which the reported basis misses:")
    parts += _missing(trust.get("full_order_only"),
                      f"The whole FE brake ({trust['full_order_modes']} coupled modes) also has these "
                      "merging pairs below half the cut-off, which the reported model misses:")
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
