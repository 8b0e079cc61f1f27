"""End to end: ``brakefe run`` in-process on a coarse case; every output exists and parses, and
``brakefe cea`` on the written reduced model finds the instabilities of summary.json."""

from __future__ import annotations

import json

import meshio
import numpy as np
import pytest

from brakefe.cli import main

#: Every test here is an end-to-end run: the full suite (``python -m pytest -m slow``).
pytestmark = pytest.mark.slow

COARSE_RUN = [
    "--set", "mesh.drum_size=0.03", "--set", "mesh.shoe_size=0.02", "--set", "modal.drum_modes=16",
    "--set", "modal.shoe_modes=16", "--set", "contact.n_theta=24", "--set", "contact.n_z=4",
    "--set", "analysis.mu_steps=201", "--set", "analysis.k_sweep_steps=4",
    "--set", "analysis.sweep_mu_steps=21", "--set", "analysis.basis_check_modes=24",
    "--set", "analysis.full_order_modes=40",
]
#: The default model (whole brake) on the coarse meshes: 120 coupled modes (to ~6.7 kHz) and
#: 40 x 8 contact elements, with which its in-band pairs converge (tests/test_whole_brake.py).
WHOLE_RUN = [*COARSE_RUN, "--set", "contact.n_theta=40", "--set", "contact.n_z=8",
             "--set", "analysis.full_order_modes=120"]
PAPER_RUN = [*COARSE_RUN, "--set", "analysis.basis=paper"]


@pytest.fixture(scope="module")
def module_cache(whole_brake_cache):
    """The session's cache of the coarse whole brake: WHOLE_RUN's reference is WHOLE_BRAKE's."""
    return whole_brake_cache


def _run(tmp_path_factory, cache, argv):
    out = tmp_path_factory.mktemp("run") / "results"
    mp = pytest.MonkeyPatch()
    mp.setenv("BRAKEFE_CACHE_DIR", str(cache))
    try:
        assert main(["run", *argv, "--out", str(out)]) == 0
    finally:
        mp.undo()
    return out


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory, module_cache):
    return _run(tmp_path_factory, module_cache, WHOLE_RUN)


@pytest.fixture(scope="module")
def full_dir(tmp_path_factory, module_cache, run_dir):
    """The same run with --full-output (its model from the cache ``run_dir`` filled)."""
    return _run(tmp_path_factory, module_cache, [*WHOLE_RUN, "--full-output"])


@pytest.fixture(scope="module")
def paper_dir(tmp_path_factory, module_cache):
    return _run(tmp_path_factory, module_cache, [*PAPER_RUN, "--full-output"])


def _all_checks_pass(row):
    """The trust rule recomputed from a row's recorded checks (the README's rule)."""
    c = row["checks"]
    ok = (c["contact_mesh_relative_change"] is not None and c["contact_mesh_relative_change"] <= 0.05
          and c["in_trust_band"] and c["resolved_by_mesh"])
    for name in ("nested_basis", "richer_basis", "full_order"):
        if name in c:
            other = c[name]
            ok = ok and other is not None and (
                abs(other["frequency_hz"] - row["frequency_hz"]) <= 0.05 * row["frequency_hz"]
                and abs(other["mu_cr"] - row["mu_cr"]) <= 0.10 * row["mu_cr"])
    return ok


def _common_outputs(out, s, n_modes):
    for key in ("version", "case", "basis", "components", "coupled", "instabilities", "mu_cr_min",
                "headline", "trust", "timings_s"):
        assert key in s
    assert s["coupled"]["n_modes"] == n_modes and len(s["coupled"]["static_frequencies_hz"]) == n_modes
    for name in ("drum", "shoe"):
        c = s["components"][name]
        assert c["n_dofs"] == 3 * c["n_nodes"] and c["mass_kg"] > 0
        assert meshio.read(out / name / "mesh.msh").points.shape[0] == c["n_nodes"]
    lo, hi = s["trust"]["band_hz"]
    assert lo == 0 and hi == pytest.approx(0.5 * s["trust"]["top_frequency_hz"])
    assert s["instabilities"], "the coarse case has merging pairs in mu <= 0.5"
    for row in s["instabilities"]:
        assert {"modes", "mu_cr", "frequency_hz", "mu_end", "onset_refined", "end_refined", "compatible",
                "converged", "checks"} <= set(row)
        assert row["onset_refined"] and row["end_refined"]
        assert row["mu_end"] is None or row["mu_cr"] < row["mu_end"] <= 0.5
        assert row["checks"]["in_trust_band"] == (row["frequency_hz"] <= hi)
        f0 = s["coupled"]["static_frequencies_hz"]
        gap = abs(f0[row["modes"][1] - 1] - f0[row["modes"][0] - 1])
        assert row["checks"]["static_gap_hz"] == pytest.approx(gap)
        assert row["checks"]["resolved_by_mesh"] == (gap >= 0.0024 * row["frequency_hz"])
        assert row["converged"] == _all_checks_pass(row), row
    # the headline: the smallest mu_cr of the converged pairs, never a flagged one
    converged = [r for r in s["instabilities"] if r["converged"]]
    assert s["mu_cr_min"] == (min(r["mu_cr"] for r in converged) if converged else None)
    assert s["headline"] == (min(converged, key=lambda r: r["mu_cr"]) if converged else None)
    assert s["trust"]["outside_band"] == [r["modes"] for r in s["instabilities"] if r["frequency_hz"] > hi]
    assert s["squeal_propensity"] == pytest.approx(0.0 if s["mu_cr_min"] is None else 1 - s["mu_cr_min"] / 0.5)
    lines = (out / "stability.csv").read_text().splitlines()
    assert lines[1].startswith("mu,f1_hz") and len(lines) == 2 + 201
    from brakefe.output.views import NO_BACKEND

    # pictures are skipped only for want of a renderer (any other error in drawing fails the run)
    assert all(note.startswith(NO_BACKEND) for note in s["renders_skipped"] or ()), s["renders_skipped"]
    drawn = {(tuple(sq["modes"]), sq["mu_cr"]) for sq in s["squeal_modes"] if sq["converged"]}
    assert drawn == {(tuple(r["modes"]), r["mu_cr"]) for r in s["instabilities"] if r["converged"]}
    for sq in s["squeal_modes"]:
        m = meshio.read(out / sq["vtu"])
        assert {"real", "imag"} <= set(m.point_data)
        k, share = sq["nodal_diameters"]["drum"]  # the drum's order in the squeal mode, named in the report
        assert 0 <= k <= 24 and 0 < share <= 1
        assert f"drum {k} nodal diameter" in (out / "report.html").read_text() or not sq["png"]
        assert (sq["png"] is not None) == (sq["converged"] and not s["renders_skipped"])
        if sq["png"]:
            assert (out / sq["png"]).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
            assert (out / sq["gif"]).read_bytes()[:6] == b"GIF89a"  # one period, animated
    for fig in s["figures"].values():
        assert (out / fig).stat().st_size > 10_000
    if not s["renders_skipped"]:
        assert (out / s["brake_picture"]).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    if any(sq["converged"] for sq in s["squeal_modes"]):  # the offline 3-D page, every mode in it
        viewer = (out / s["viewer"]).read_text()
        assert viewer.count("<option") == sum(sq["converged"] for sq in s["squeal_modes"])
        assert "http" not in viewer  # nothing fetched at view time
    design = s["design"]
    assert design["lining_map"]["parameter"] == "analysis.lining_stiffness_scale"
    assert design["lining_map"]["nominal_mu_cr_min"] == pytest.approx(
        s["lining_stiffness_map"]["mu_cr_min"][s["lining_stiffness_map"]["k"].index(design["lining_map"]["nominal"])])
    # the map on the parametric basis (whole brake) or the nominal one (the paper's: exact); on the
    # parametric basis its error estimated at every point, no exact re-solve, the advice quoted
    # with the estimate at its point
    lsm = s["lining_stiffness_map"]
    assert lsm["basis"]["kind"] == ("parametric" if s["basis"] == "whole_brake" else "nominal")
    assert len(lsm["estimated_relative_error"]) == len(lsm["k"])
    if lsm["basis"]["kind"] == "parametric":
        assert not lsm["basis"]["checks"] and lsm["basis"]["within_tolerance"]
        assert max(lsm["estimated_relative_error"]) == lsm["basis"]["max_estimated_relative_error"]
        assert lsm["basis"]["estimate_factor"] * lsm["basis"]["max_estimated_relative_error"] <= 1e-3
        best = lsm["k"].index(design["lining_map"]["best"])
        assert design["lining_map"]["best_estimated_relative_error"] == lsm["estimated_relative_error"][best]
        assert "x the residual estimate" in (out / "report.html").read_text()
    else:
        assert lsm["estimated_relative_error"] == [0.0] * len(lsm["k"])
    steps = design["steps"]
    assert (steps == []) == (s["headline"] is None)
    assert {x["basis"] for x in steps if x["parameter"] == "analysis.lining_stiffness_scale"} <= (
        {"parametric"} if s["basis"] == "whole_brake" else {"nominal"})
    assert [x["mu_cr_change"] for x in steps] == sorted((x["mu_cr_change"] for x in steps), reverse=True)
    assert all(x["beyond_range"] == (s["headline"]["mu_cr"] + x["mu_cr_change"] > s["mu_range"][1]) for x in steps)
    html = (out / "report.html").read_text()
    assert html.startswith("<!DOCTYPE html>") and html.count("data:image/png;base64,") >= 2
    assert html.index("id='verdict'") < html.index("The case at a glance") < html.index("<h2>Figures")
    assert not list(out.rglob(".*.tmp")) and not list(out.rglob(".*.*.*"))
    return html


def test_default_run_is_the_converged_whole_brake_model(run_dir):
    s = json.loads((run_dir / "summary.json").read_text())
    html = _common_outputs(run_dir, s, 120)
    assert s["basis"] == "whole_brake" and "coupled modes" in s["trust"]["model"]
    assert "frequencies_hz" not in s["components"]["drum"]  # no component modes are computed
    # the default folder is small: squeal modes of the converged pairs only, in float32
    assert {sq["converged"] for sq in s["squeal_modes"]} == {True}
    assert meshio.read(run_dir / s["squeal_modes"][0]["vtu"]).point_data["real"].dtype == np.float32
    assert not (run_dir / "drum" / "modes.vtu").exists()
    assert s["trust"]["nested_basis_modes"] == 90
    assert all("nested_basis" in row["checks"] for row in s["instabilities"])
    # every interval of flutter of this coarse case, pinned (measured 2026-12-17, 2-core x86_64,
    # gmsh 4.15.2, drum 25,878 and shoe 9,687 DOFs): (modes, shoe phase, mu_cr, squeal Hz, converged). All stay merged
    # to mu = 0.5. 31/33 is the only converged one: in the band (0-3337 Hz), 0.16 % apart at
    # mu = 0, mu_cr changes 1.6 % with the contact grid doubled and not at all on the nested
    # 90-mode basis; 40/41 is in the band but moves 35 % with the doubled grid; the others lie
    # above the band. Onsets are refined to 1e-12 and the coupled modes to 1e-10 in frequency:
    # on the same mesh the pins hold to 1e-6 (the margin is for other BLAS code paths); another
    # gmsh meshes otherwise, and only the structure (pairs, phases, flags) is compared then.
    pinned = [([66, 67], "anti-phase", 0.05844583928, 4206.341001, False),
              ([58, 59], "in-phase", 0.1043087867726, 3922.159558, False),
              ([40, 41], "in-phase", 0.1079828678314, 3137.901329, False),
              ([104, 105], "anti-phase", 0.1396934734799, 5944.886677, False),
              ([60, 61], "anti-phase", 0.1788028548674, 3985.005193, False),
              ([31, 33], "anti-phase", 0.2036132120990, 2435.833372, True),
              ([88, 89], "anti-phase", 0.2977421807229, 5354.520858, False)]
    import gmsh

    same_mesh = gmsh.__version__ == "4.15.2" and (s["components"]["drum"]["n_dofs"],
                                                  s["components"]["shoe"]["n_dofs"]) == (25_878, 9_687)
    assert len(s["instabilities"]) == len(pinned)
    for row, (modes, phase, mu_cr, f, converged) in zip(s["instabilities"], pinned):
        assert row["modes"] == modes and row["phases"] == [phase, phase]
        assert row["converged"] == converged and row["mu_end"] is None
        if same_mesh:
            assert row["mu_cr"] == pytest.approx(mu_cr, rel=1e-6) and row["frequency_hz"] == pytest.approx(f, rel=1e-6)
    top = s["headline"]
    assert top is not None and top["phases"] == ["anti-phase", "anti-phase"] and top["modes"] == [31, 33]
    verdict = f"from mu = {top['mu_cr']:.4f} (modes {top['modes'][0]}/{top['modes'][1]})"
    assert html.index(verdict) < html.index("The case at a glance") < html.index("<h2>Components</h2>")


def test_full_output_adds_every_in_band_squeal_mode_in_float64(run_dir, full_dir):
    small = json.loads((run_dir / "summary.json").read_text())
    s = json.loads((full_dir / "summary.json").read_text())
    assert s["instabilities"] == small["instabilities"]
    in_band = [r for r in s["instabilities"] if r["checks"]["in_trust_band"]]
    assert len(in_band) > len([r for r in in_band if r["converged"]])  # unconverged ones too
    assert [(sq["modes"], sq["mu_cr"]) for sq in s["squeal_modes"]] == [
        (r["modes"], r["mu_cr"]) for r in in_band]
    for sq in s["squeal_modes"]:
        assert meshio.read(full_dir / sq["vtu"]).point_data["real"].dtype == np.float64
    size = {d: sum(f.stat().st_size for f in d.rglob("*") if f.is_file()) for d in (run_dir, full_dir)}
    assert size[run_dir] < size[full_dir]


def test_paper_basis_is_kept_and_checked_against_the_whole_brake(paper_dir):
    s = json.loads((paper_dir / "summary.json").read_text())
    _common_outputs(paper_dir, s, 48)
    assert s["basis"] == "paper"
    for name in ("drum", "shoe"):
        c = s["components"][name]
        assert len(c["frequencies_hz"]) == 16
        assert meshio.read(paper_dir / name / "modes.vtu").points.shape[0] == c["n_nodes"]
        with np.load(paper_dir / name / "modes.npz") as d:
            assert d["shapes"].shape == (c["n_nodes"], 3, 16)
    assert s["components"]["shoe"]["n_rigid_body_modes"] == 6
    assert s["trust"]["richer_basis_modes"] == 24 and s["trust"]["full_order_modes"] == 40
    assert s["trust"]["full_order_instabilities"]
    assert all({"richer_basis", "full_order"} <= set(row["checks"]) for row in s["instabilities"])
    # what only the checks found: instabilities of theirs, in their band, that match none of the run's
    from brakefe.analysis.matching import FREQ_TOL
    from brakefe.study.trust import CUTOFF_RULE

    full, t = s["trust"]["full_order_instabilities"], s["trust"]
    for name, f_max in (("full_order_only", CUTOFF_RULE * t["full_order_top_frequency_hz"]),
                        ("richer_basis_only", t["band_hz"][1])):
        for x in t[name]:
            assert x["frequency_hz"] <= f_max and {"modes", "mu_cr", "phases"} <= set(x)
            assert not any(abs(x["frequency_hz"] - r["frequency_hz"]) <= FREQ_TOL * r["frequency_hz"]
                           and x["phases"] == r["phases"] for r in s["instabilities"])
    for x in t["full_order_only"]:
        assert any(x["modes"] == y["modes"] and x["mu_cr"] == y["mu_cr"] for y in full)
    assert "whole_brake_frequency_and_growth_vs_mu" in s["figures"]
    whole = (paper_dir / "whole_brake_stability.csv").read_text().splitlines()
    assert len(whole) == 2 + 201 and whole[1].count("_hz") == 40


def test_reduced_model_reanalysed_by_cea_gives_the_same_instabilities(run_dir, capsys):
    s = json.loads((run_dir / "summary.json").read_text())
    out = run_dir / "cea"
    assert main(["cea", str(run_dir / "reduced_model.npz"), "--mu", "0:0.5:201", "--out", str(out)]) == 0
    again = json.loads((out / "stability.json").read_text())
    assert [r["modes"] for r in again["instabilities"]] == [r["modes"] for r in s["instabilities"]]
    np.testing.assert_allclose([r["mu_cr"] for r in again["instabilities"]],
                               [r["mu_cr"] for r in s["instabilities"]], rtol=1e-9)
    # cea reports every pair; the run's headline is the smallest converged one
    assert again["mu_cr_min"] == pytest.approx(min(r["mu_cr"] for r in s["instabilities"]), rel=1e-9)
    # the saved model carries the shoe phase of each mode: compatibility exactly as the run's
    assert [(r["phases"], r["compatible"]) for r in again["instabilities"]] == [
        (r["phases"], r["compatible"]) for r in s["instabilities"]]
    assert "shoes" in capsys.readouterr().out
    with np.load(run_dir / "reduced_model.npz") as d:
        assert list(d["band_hz"]) == s["trust"]["band_hz"]
        assert {"terms", "values", "omega2", "A", "B", "C"} <= set(d.files)


@pytest.mark.parametrize("param, values", [("mu", "0:0.5:101"), ("lining_stiffness", "0.8:1.2:5"),
                                           ("hydraulic_stiffness", "0:1e7:3")])
def test_sweep_command(run_dir, tmp_path, monkeypatch, capsys, param, values):
    monkeypatch.setenv("BRAKEFE_CACHE_DIR", str(tmp_path / "cache"))
    out = tmp_path / "sweep"
    assert main(["sweep", *COARSE_RUN, "--param", param, "--values", values, "--out", str(out)]) == 0
    data = json.loads((out / f"sweep_{param}.json").read_text())
    assert (out / f"sweep_{param}.png").stat().st_size > 10_000
    lines = (out / f"sweep_{param}.csv").read_text().splitlines()
    if param == "mu":
        assert "instabilities" in data and len(lines) == 2 + 101
    else:
        assert len(data["mu_cr_min"]) == len(lines) - 2 == int(values.split(":")[2])
    if param == "lining_stiffness":
        assert all(n["kind"] in ("veering", "crossing") for n in data["near_approaches"])


def test_map_command(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("BRAKEFE_CACHE_DIR", str(tmp_path / "cache"))
    out = tmp_path / "map"
    assert main(["map", *COARSE_RUN, "--k", "0.8:1.2:3", "--k-h", "0:4e6:3", "--out", str(out)]) == 0
    data = json.loads((out / "stability_map.json").read_text())
    assert np.array(data["pairs"]).shape == (3, 3, 2)
    assert (out / "stability_map.png").stat().st_size > 10_000
    lines = (out / "stability_map.csv").read_text().splitlines()
    assert len(lines) == 2 + 9
    finite = [m for row in data["mu_cr_min"] for m in row if m is not None]
    assert finite and data["most_stable"]["mu_cr_min"] in (None, max(finite))
    assert "most stable" in capsys.readouterr().out
    assert main(["map", *COARSE_RUN, "--k", "0:1:3", "--k-h", "0:1:2", "--out", str(out)]) == 2


def test_studies_on_either_basis(tmp_path, monkeypatch, capsys):
    """Studies run on the default whole-brake model (cached once, reused) or, with --basis
    component, on the paper's."""
    monkeypatch.setenv("BRAKEFE_CACHE_DIR", str(tmp_path / "cache"))
    whole = [*COARSE_RUN, "--set", "analysis.full_order_modes=30"]
    out = tmp_path / "sweep"
    assert main(["sweep", *whole, "--param", "lining_stiffness", "--values", "0.9:1.1:3",
                 "--out", str(out)]) == 0
    assert len(json.loads((out / "sweep_lining_stiffness.json").read_text())["mu_cr_min"]) == 3
    capsys.readouterr()
    out = tmp_path / "map"  # a results folder belongs to one command
    assert main(["map", *whole, "--basis", "whole-brake", "--k", "0.9:1.1:2", "--k-h", "0:1e6:2",
                 "--out", str(out)]) == 0
    assert "reference: 30 coupled modes of the whole brake from cache" in capsys.readouterr().err
    assert main(["map", *COARSE_RUN, "--set", "analysis.full_order_modes=0", "--k", "0.9:1.1:2",
                 "--k-h", "0:1e6:2", "--out", str(out)]) == 2
    assert "analysis.full_order_modes = 0: must be >= 8" in capsys.readouterr().err
    assert main(["map", *COARSE_RUN, "--basis", "component", "--k", "0.9:1.1:2", "--k-h", "0:1e6:2",
                 "--out", str(out)]) == 0


def test_check_models_on_every_fifth_friction_value_give_the_checks_of_the_full_grid(
        run_dir, module_cache, tmp_path_factory, monkeypatch):
    """CHECK_STRIDE: the check models' onsets are refined by root finding, so tracking them on a
    5x coarser friction grid must give the same flags and the same mu_cr (to the root finder's
    1e-12, bound 1e-9) as on the run's own grid."""
    import brakefe.study.trust as trust

    monkeypatch.setattr(trust, "CHECK_STRIDE", 1)
    full = json.loads((_run(tmp_path_factory, module_cache, WHOLE_RUN) / "summary.json").read_text())
    coarse = json.loads((run_dir / "summary.json").read_text())
    assert [r["converged"] for r in full["instabilities"]] == [r["converged"] for r in coarse["instabilities"]]
    def checked_mu(row):
        c = row["checks"]
        return (c["contact_mesh_doubled_mu_cr"], None if c["nested_basis"] is None else c["nested_basis"]["mu_cr"])

    for a, b in zip(full["instabilities"], coarse["instabilities"]):
        for x, y in zip(checked_mu(a), checked_mu(b)):
            assert (x is None) == (y is None)
            assert x is None or y == pytest.approx(x, rel=1e-9)


def test_the_report_reads_in_chromium_as_a_person_sees_it(run_dir, tmp_path, chromium, report_checker):
    """Rendered in headless Chromium: every picture and animation loads and is laid out, the
    console stays clean, the verdict box shows the numbers of summary.json; and a screenshot."""
    result = report_checker.check(run_dir / "report.html", run_dir / "summary.json", tmp_path / "report.png",
                                  chromium)
    assert result.ok, result.problems
    s = json.loads((run_dir / "summary.json").read_text())
    pictures = 1 + len(s["figures"]) + sum(2 for sq in s["squeal_modes"] if sq["png"])
    assert result.images == pictures >= 3
    assert (tmp_path / "report.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def _close(a, b, rel: float = 1e-6) -> bool:
    """Equal records, their real numbers to ``rel`` (check statistics that differ at round-off)."""
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_close(a[k], b[k], rel) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_close(x, y, rel) for x, y in zip(a, b))
    if isinstance(a, float) and isinstance(b, float):
        return a == pytest.approx(b, rel=rel, abs=1e-12)
    return a == b


def test_a_brake_of_imported_meshes_gives_the_built_runs_results(run_dir, tmp_path, monkeypatch):
    """The run's own meshes written as an Abaqus drum (named sets, mm) and a Nastran shoe
    (property IDs, mm, 11 significant digits) and named in a case file: ``brakefe run`` on it
    (its own cache: the imported components' keys are their files' content) gives the built
    run's coupled frequencies (1e-9) and instabilities -- pairs, shoe phases, convergence, every
    check (its numbers to 1e-6) -- with mu_cr and the squeal frequencies to 1e-6 (the margin of
    the pinned run: the coupled modes are converged to 1e-10 in frequency, which moves an onset
    between close modes by ~1e-8; measured 1.1e-8), the same headline, and the report says which
    geometry fields the meshes decided."""
    from brakefe.fe.imported import write_component_mesh
    from brakefe.fe.mesh import mesh_component
    from brakefe.params import Case, dumps_case, with_overrides

    overrides = [a for a in WHOLE_RUN if a != "--set"]
    case = with_overrides(Case(), overrides)
    write_component_mesh(mesh_component(case, "drum"), tmp_path / "drum.inp", units="mm")
    write_component_mesh(mesh_component(case, "shoe"), tmp_path / "shoe.bdf", units="mm")
    from conftest import with_fields

    text = dumps_case(Case())
    for section, file, groups in (("drum", "drum.inp", '{ clamp = "clamp", friction_surface = "friction_surface" }'),
                                  ("shoe", "shoe.bdf", '{ steel = "1", lining = "2", friction_surface = "3" }')):
        text = with_fields(text, section, {"mesh": f'"{file}"', "units": '"mm"', "groups": groups})
    (tmp_path / "brake.toml").write_text(text)
    monkeypatch.setenv("BRAKEFE_CACHE_DIR", str(tmp_path / "cache"))
    assert main(["run", str(tmp_path / "brake.toml"), *WHOLE_RUN, "--out", str(tmp_path / "out")]) == 0
    built = json.loads((run_dir / "summary.json").read_text())
    imported = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert len(imported["instabilities"]) == len(built["instabilities"])
    for a, b in zip(imported["instabilities"], built["instabilities"]):
        assert (a["modes"], a["phases"], a["converged"], a["mu_end"]) == (b["modes"], b["phases"], b["converged"],
                                                                          b["mu_end"])
        assert _close(a["checks"], b["checks"]), (a["checks"], b["checks"])
        assert a["mu_cr"] == pytest.approx(b["mu_cr"], rel=1e-6)
        assert a["frequency_hz"] == pytest.approx(b["frequency_hz"], rel=1e-6)
    np.testing.assert_allclose(imported["coupled"]["static_frequencies_hz"][6:],
                               built["coupled"]["static_frequencies_hz"][6:], rtol=1e-9)
    assert imported["headline"]["modes"] == built["headline"]["modes"]
    assert imported["headline"]["mu_cr"] == pytest.approx(built["headline"]["mu_cr"], rel=1e-6)
    page = (tmp_path / "out" / "report.html").read_text()
    assert "shoe.bdf" in page and "drum.inp" in page and "not used" in page


def test_a_brake_with_a_hexahedral_drum(run_dir, tmp_path, monkeypatch):
    """The run's tetra10 drum subdivided into hexahedron20 (four per tetrahedron: 2.9 times the
    DOFs, a finer mesh of the same solid), written as Abaqus C3D20 in mm and run with the built
    shoes: the trusted report of a brick drum. Its coupled frequencies lie below the built run's
    by the coarse tetrahedra's discretisation error (0-7 %: hexahedron20 of the 30 mm tetrahedra
    is within 0.1-1.9 % of 15 mm tetrahedra, which are 0.2-4.4 % below 30 mm;
    benchmarks/hexahedra.py), and its headline is the built run's instability to that error:
    the anti-phase pair near 2.4 kHz, converged (measured 2420.0 vs 2435.8 Hz, mu_cr 0.2100 vs
    0.2036)."""
    from brakefe.fe.hexahedra import subdivide
    from brakefe.fe.imported import write_component_mesh
    from brakefe.fe.mesh import mesh_component
    from brakefe.params import Case, dumps_case, with_overrides
    from conftest import with_fields

    case = with_overrides(Case(), [a for a in WHOLE_RUN if a != "--set"])
    write_component_mesh(subdivide(mesh_component(case, "drum"), "hexahedron20"), tmp_path / "drum.inp", units="mm")
    text = with_fields(dumps_case(Case()), "drum", {"mesh": '"drum.inp"', "units": '"mm"',
                                                    "groups": '{ clamp = "clamp", friction_surface = "friction_surface" }'})
    (tmp_path / "brake.toml").write_text(text)
    monkeypatch.setenv("BRAKEFE_CACHE_DIR", str(tmp_path / "cache"))
    assert main(["run", str(tmp_path / "brake.toml"), *WHOLE_RUN, "--out", str(tmp_path / "out")]) == 0
    built = json.loads((run_dir / "summary.json").read_text())
    bricks = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert bricks["components"]["drum"]["element"] == "hexahedron20"
    coupled = (np.array(bricks["coupled"]["static_frequencies_hz"][6:60])
               / np.array(built["coupled"]["static_frequencies_hz"][6:60]))
    assert np.all((coupled > 0.93) & (coupled < 1.001)), coupled
    ours, theirs = bricks["headline"], built["headline"]
    assert ours["frequency_hz"] == pytest.approx(theirs["frequency_hz"], rel=0.02)
    assert ours["mu_cr"] == pytest.approx(theirs["mu_cr"], rel=0.1)
    assert ours["phases"] == theirs["phases"] and ours["converged"]
    page = (tmp_path / "out" / "report.html").read_text()
    assert "hexahedron20" in page and "drum.inp" in page
