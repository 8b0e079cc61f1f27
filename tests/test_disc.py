"""The disc brake (``brake.kind = "disc"``) against independent truths: its builders against the
analytic solids, the pads' placement and contact grid against the annular sectors they cover, the
gaps against rigid motions, the friction's direction and size against Coulomb's law by hand, the
pads' phase along the disc axis, and the stability analysis against the two-mode discriminant."""

from __future__ import annotations

import functools
import math
from pathlib import Path

import numpy as np
import pytest
from conftest import SHARED_CACHE, shift_invert_covers

from brakefe.fe.measure import disc_areas, disc_volumes, pad_areas, pad_centroid, pad_volumes
from brakefe.fe.measure import mesh_areas, mesh_volumes
from brakefe.fe.mesh import mesh_component
from brakefe.fe.skfem_adapter import to_skfem
from brakefe.fom.brake import brake_assembly
from brakefe.fom.contact import contact_grid, phase_correlation
from brakefe.fom.spring_rows import brake_operators
from brakefe.fom.system import full_order_system
from brakefe.params import CaseError, load_case, with_overrides

GEOMETRY = Path(__file__).resolve().parents[1] / "geometry"

#: The example disc brake on coarse meshes and a coarse contact grid.
DISC = with_overrides(load_case(GEOMETRY / "disc_brake.toml"),
                      ["mesh.disc_size=0.015", "mesh.pad_size=0.01", "contact.n_theta=12", "contact.n_r=4",
                       "analysis.full_order_modes=40"])
MU, DELTA = 0.3, 1e-6


@pytest.fixture
def cache(monkeypatch):
    """The disc brake's cache in the session's (``BRAKEFE_CACHE_DIR`` for the command line too):
    this file's runs share their component modes and coupled models, and a check finds the
    model its run made."""
    folder = SHARED_CACHE / "disc"
    monkeypatch.setenv("BRAKEFE_CACHE_DIR", str(folder))
    return folder


@functools.lru_cache(maxsize=None)
def _meshes(case=DISC):
    return {c: mesh_component(case, c) for c in ("disc", "pad")}


@functools.lru_cache(maxsize=None)
def _system(rotation="ccw"):
    case = with_overrides(DISC, [f"placement.rotation={rotation}"])
    return case, full_order_system(case, _meshes())


@pytest.mark.parametrize("component, volumes, areas", [("disc", disc_volumes, disc_areas),
                                                       ("pad", pad_volumes, pad_areas)])
def test_disc_and_pad_meshes_match_the_analytic_solids(component, volumes, areas):
    sk = to_skfem(_meshes()[component])
    for exact, meshed in ((volumes(DISC), mesh_volumes(sk)), (areas(DISC), mesh_areas(sk))):
        assert set(meshed) == set(exact)
        for name, value in exact.items():
            assert meshed[name] == pytest.approx(value, rel=1e-4), name  # measured <= 2.4e-5 (the bolt holes)


def test_the_pads_sit_on_the_disc_faces_the_inboard_one_turned_over():
    assembly = brake_assembly(DISC)
    assert [(p.name, p.component, p.flip) for p in assembly.parts] == [
        ("disc", "disc", False), ("pad1", "pad", False), ("pad2", "pad", True)]
    pad, half = _meshes()["pad"], DISC.disc.thickness / 2
    face = np.unique(pad.surfaces["friction_surface"])
    for part, side in ((assembly.part("pad1"), 1.0), (assembly.part("pad2"), -1.0)):
        placed = part.placed(pad.nodes)
        np.testing.assert_allclose(placed[face, 2], side * half, atol=1e-12)  # on the disc's face
        assert np.all(side * placed[:, 2] >= half - 1e-12)  # the pad outside the disc
        np.testing.assert_allclose(part.local(placed), pad.nodes, atol=1e-15)
    disc = _meshes()["disc"]
    for group, z in (("friction_outboard", half), ("friction_inboard", -half)):
        np.testing.assert_allclose(disc.nodes[np.unique(disc.surfaces[group]), 2], z, atol=1e-12)


def test_disc_and_pad_meshes_are_their_own_mirror_images():
    """Meshed on y >= 0 and mirrored: the reflection y -> -y maps every node onto a node (so a
    brake symmetric in that plane is so to round-off) and every element is positive."""
    from scipy.spatial import cKDTree

    from brakefe.fe.elements import jacobians

    for mesh in _meshes().values():
        dist, _ = cKDTree(mesh.nodes).query(mesh.nodes * [1.0, -1.0, 1.0])
        assert dist.max() < 1e-12
        points = np.vstack([mesh.element.stiffness_points[0], mesh.element.nodes])
        assert jacobians(mesh.element, mesh.nodes[mesh.elements], points).min() > 0


def test_both_senses_of_rotation_are_mirror_images():
    """A brake symmetric in the plane of the pads' centre line and the axis: turning the other way
    (``placement.rotation = "cw"``, the case's field) is mu -> -mu, and its mirror image. On the FE
    DOFs, K_cw(mu) = K(-mu), Q K(mu) Q^T = K_cw(mu) and Q M Q^T = M to round-off (Q: every node to
    its mirror node, u_y -> -u_y, in each part's own frame): the two senses have one spectrum
    (the slow test runs both)."""
    import scipy.sparse as sp
    from scipy.spatial import cKDTree

    _, system = _system()
    part, node, direction = system.dof_map()
    target = np.empty(system.n_dofs, dtype=np.int64)
    for i, p in enumerate(system.assembly.parts):
        nodes = system.meshes[p.component].nodes
        _, image = cKDTree(nodes).query(nodes * [1.0, -1.0, 1.0])
        mine = np.flatnonzero(part == i)
        where = {(n, d): k for k, n, d in zip(mine, node[mine], direction[mine])}
        target[mine] = [where[image[n], d] for n, d in zip(node[mine], direction[mine])]
    q = sp.csr_matrix((np.where(direction == 1, -1.0, 1.0), (target, np.arange(system.n_dofs))))
    _, cw = _system("cw")
    assert cw.n_dofs == system.n_dofs and np.array_equal(cw.dof_map()[0], part)
    for mu in (0.3, -0.7):
        k = system.stiffness(mu)
        assert sp.linalg.norm(cw.stiffness(mu) - system.stiffness(-mu)) < 1e-12 * sp.linalg.norm(k)
        assert sp.linalg.norm(q @ k @ q.T - cw.stiffness(mu)) < 1e-12 * sp.linalg.norm(k)
        # the senses differ, by friction's share of K, far above round-off (measured 7.3e-5 at mu = 0.3)
        assert sp.linalg.norm(cw.stiffness(mu) - k) > 1e-6 * sp.linalg.norm(k)
    assert sp.linalg.norm(q @ system.mass @ q.T - system.mass) < 1e-12 * sp.linalg.norm(system.mass)


def test_contact_grid_covers_each_pad_face_exactly():
    g, p = contact_grid(brake_assembly(DISC)), DISC.pad
    sector = 0.5 * math.radians(p.arc_deg) * (p.outer_radius ** 2 - p.inner_radius ** 2)
    assert g.n_elements == 2 * DISC.contact.n_theta * DISC.contact.n_r
    for face, normal, sign in ((0, [0, 0, -1.0], -1.0), (1, [0, 0, 1.0], 1.0)):
        mine = g.interface == face
        assert g.area[mine].sum() == pytest.approx(sector, rel=1e-12)
        # the area-weighted centroids: the sector's centroid on the pads' centre line
        centre = (g.area[mine, None] * g.points[mine]).sum(axis=0) / g.area[mine].sum()
        np.testing.assert_allclose(centre[:2], [pad_centroid(p), 0.0], atol=1e-12)
        np.testing.assert_allclose(g.normal[mine], np.tile(normal, (mine.sum(), 1)))
        np.testing.assert_array_equal(g.phase_sign[mine], sign)
    theta = np.arctan2(g.points[:, 1], g.points[:, 0])
    np.testing.assert_allclose(g.slip, np.column_stack([-np.sin(theta), np.cos(theta), 0 * theta]), atol=1e-15)
    np.testing.assert_allclose(np.einsum("ij,ij->i", g.cross, g.normal), 0.0, atol=1e-15)
    k_total = DISC.friction_material.youngs_modulus_z * 2 * sector / p.thickness
    assert g.stiffness.sum() == pytest.approx(k_total, rel=1e-12)


def test_pad_chamfers_take_their_strips_out_of_the_mesh_and_the_contact():
    """A chamfer of width L at each end: the strip of the face closer than L to the end's radial
    edge leaves the contact. The mesh's volume and face against their closed forms, the contact
    grid's area and first moment against the integrals over the radii, int 2 r (a/2 -
    asin(L/r)) dr and int 2 r^2 sin(a/2 - asin(L/r)) dr (scipy's quad)."""
    from scipy.integrate import quad

    chamfered = with_overrides(DISC, ["pad.chamfer_length=0.008", "pad.chamfer_angle_deg=30"])
    sk = to_skfem(mesh_component(chamfered, "pad"))
    plain = pad_volumes(DISC)["lining"]
    for exact, meshed in ((pad_volumes(chamfered), mesh_volumes(sk)), (pad_areas(chamfered), mesh_areas(sk))):
        for name, value in exact.items():
            assert meshed[name] == pytest.approx(value, rel=1e-6), name  # measured <= 4e-8 at 10 mm, 1e-9 at 4 mm
    cut = plain - pad_volumes(chamfered)["lining"]  # the chamfers' own volume, 4 % of the lining's
    assert plain - mesh_volumes(sk)["lining"] == pytest.approx(cut, rel=1e-4)
    p, length = chamfered.pad, 0.008
    half = math.radians(p.arc_deg) / 2
    area = quad(lambda r: 2 * r * (half - math.asin(length / r)), p.inner_radius, p.outer_radius,
                epsabs=0, epsrel=1e-13)[0]
    moment = quad(lambda r: 2 * r * r * math.sin(half - math.asin(length / r)), p.inner_radius, p.outer_radius,
                  epsabs=0, epsrel=1e-13)[0]
    assert area == pytest.approx(pad_areas(chamfered)["friction_surface"], rel=1e-12)
    g = contact_grid(brake_assembly(chamfered))
    for face in (0, 1):
        mine = g.interface == face
        assert g.area[mine].sum() == pytest.approx(area, rel=1e-12)
        np.testing.assert_allclose((g.area[mine, None] * g.points[mine, :2]).sum(axis=0), [moment, 0.0],
                                   rtol=1e-12, atol=1e-12 * moment)
    plain = contact_grid(brake_assembly(DISC))
    assert g.n_elements < plain.n_elements  # the elements wholly in a chamfer left out
    # element by element: area and first moment of its part in contact, by quad over its radii
    n_r, n_theta = DISC.contact.n_r, DISC.contact.n_theta
    r, t = np.linspace(p.inner_radius, p.outer_radius, n_r + 1), np.linspace(-half, half, n_theta + 1)
    mine = g.interface == 0
    for i in (0, 1, n_theta // 2):  # the end column (partly out), its neighbour, a middle one
        for j in (0, n_r - 1):
            def covered(rho, k=None):
                edge = half - math.asin(length / rho)
                t0, t1 = max(t[i], -edge), min(t[i + 1], edge)
                if t1 <= t0:
                    return 0.0
                if k is None:
                    return rho * (t1 - t0)
                return rho * rho * (math.sin(t1) - math.sin(t0) if k == "x" else math.cos(t0) - math.cos(t1))
            a, mx, my = (quad(lambda rho: covered(rho, k), r[j], r[j + 1], epsabs=0, epsrel=1e-12, limit=200)[0]
                         for k in (None, "x", "y"))
            if a == 0:
                continue
            found = mine & np.isclose(g.area, a, rtol=1e-9, atol=0)
            found &= np.all(np.isclose(g.points[:, :2], [mx / a, my / a], rtol=1e-9, atol=1e-12), axis=1)
            assert found.sum() == 1, (i, j)  # the element with this area and centroid



def _field(assembly, meshes, motion):
    """Stacked FE displacements (each part in its own frame) of ``motion(part name, brake-frame
    points) -> brake-frame displacements``."""
    return np.concatenate([(motion(p.name, p.placed(meshes[p.component].nodes)) @ p.rotation).ravel()
                           for p in assembly.parts])


def test_gaps_vanish_under_rigid_motions_and_measure_relative_ones():
    assembly, meshes = brake_assembly(DISC), _meshes()
    ops, g = brake_operators(DISC, meshes), contact_grid(assembly)
    rows = (ops.radial, ops.tangential, ops.axial)
    for axis in range(3):
        e = np.eye(3)[axis]
        for motion in (lambda name, x: np.tile(e, (len(x), 1)), lambda name, x: np.cross(e, x)):
            u = _field(assembly, meshes, motion)
            for r in rows:
                assert np.abs(r @ u).max() < 1e-12
    # the outboard pad lifted off the disc by DELTA: its normal gap opens by DELTA, the other stays
    u = _field(assembly, meshes, lambda name, x: np.tile([0, 0, DELTA * (name == "pad1")], (len(x), 1)))
    np.testing.assert_allclose(ops.radial @ u, np.where(g.interface == 0, DELTA, 0.0), atol=1e-18)
    # the disc turned by DELTA rad: both pads see it slide by DELTA r, along e_theta
    u = _field(assembly, meshes, lambda name, x: (name == "disc") * DELTA * np.cross([0, 0, 1.0], x))
    np.testing.assert_allclose(ops.tangential @ u, DELTA * g.radius, rtol=1e-9)
    np.testing.assert_allclose(ops.radial @ u, 0.0, atol=1e-18)


def _moments(system, pushed: str):
    """Friction moments about z [N m] on the pad ``pushed`` into the disc by DELTA and on the
    disc, from the FE operator, and the hand-derived moment mu sum k_n DELTA r_n on the pad."""
    assembly = system.assembly
    part, node, direction = system.dof_map()
    index = assembly.index(pushed)
    u = np.zeros(system.n_dofs)
    into = assembly.part(pushed).rotation.T @ [0.0, 0.0, -np.sign(assembly.part(pushed).offset) * DELTA]
    for d in range(3):
        u[(part == index) & (direction == d)] = into[d]
    force = -((system.stiffness(MU) - system.stiffness(0.0)) @ u)  # -mu k B1 u [N]

    def moment(i):
        p = assembly.parts[i]
        f = np.zeros((system.meshes[p.component].n_nodes, 3))
        pick = part == i
        f[node[pick], direction[pick]] = force[pick]
        x, fb = p.placed(system.meshes[p.component].nodes), f @ p.rotation.T
        return float(np.sum(x[:, 0] * fb[:, 1] - x[:, 1] * fb[:, 0]))

    g = system.grid
    mine = g.interface == index - 1
    expected = MU * system.k * np.sum(g.stiffness[mine] * DELTA * g.radius[mine])
    return moment(index), moment(0), expected


@pytest.mark.parametrize("rotation, sign", [("ccw", 1.0), ("cw", -1.0)])
@pytest.mark.parametrize("pad", ["pad1", "pad2"])
def test_friction_drags_each_pad_with_the_disc(rotation, sign, pad):
    _, system = _system(rotation)
    on_pad, on_disc, expected = _moments(system, pad)
    assert expected > 0
    # the facets of a plane are flat and the shape functions reproduce x: exact to round-off
    assert on_pad == pytest.approx(sign * expected, rel=1e-9)
    assert on_disc == pytest.approx(-on_pad, rel=1e-9)  # action and reaction


def test_pad_phase_is_their_motion_along_the_disc_axis():
    case, system = _system()
    assembly = system.assembly
    part, node, direction = system.dof_map()
    vectors = np.zeros((system.n_dofs, 4))
    # both pads +z; pad1 +z and pad2 -z (a squeeze); both rocking the same way along the arc (u_z = y
    # in the brake frame: in phase, though the inboard pad's mesh is the outboard's turned over);
    # rocking opposite ways
    motions = [(1.0, 1.0, False), (1.0, -1.0, False), (1.0, 1.0, True), (1.0, -1.0, True)]
    for i, (p, q, rocking) in enumerate(motions):
        for name, along in (("pad1", p), ("pad2", q)):
            rotation = assembly.part(name).rotation
            nodes = assembly.part(name).placed(system.meshes["pad"].nodes)
            lift = along * DELTA * (nodes[:, 1] / 0.05 if rocking else np.ones(len(nodes)))
            local = np.column_stack([0 * lift, 0 * lift, lift]) @ rotation  # brake -> own frame
            mine = part == assembly.index(name)
            vectors[mine, i] = local[node[mine], direction[mine]]
    phase, corr = phase_correlation(system.rotor_radial, system.stator_radial, system.grid, vectors)
    assert phase.tolist() == [1, -1, 1, -1]
    np.testing.assert_allclose(np.abs(corr), 1.0, rtol=1e-9)


def test_two_mode_model_merges_where_the_discriminant_vanishes(cache):
    """Of the disc brake's component-mode model (the paper's basis), each pair of coordinates
    alone: K(mu) = K0 + mu K1, its discriminant ((K11 - K22)/2)^2 + K12 K21 quadratic in mu; the
    stability analysis of the pair with the smallest positive root where the discriminant turns
    negative finds its onset there, at sqrt((K11 + K22)/2). (A double root where it only touches
    zero, two uncoupled modes crossing, is no onset: picking one made the test pass or fail with
    the eigensolver's round-off.)"""
    from brakefe.analysis.stability import stability_analysis
    from brakefe.fe.store import get_modes
    from brakefe.rom.reductors.component_modes import reduce_components

    case = with_overrides(DISC, ["modal.disc_modes=12", "modal.pad_modes=10"])
    model = reduce_components(case, {c: get_modes(case, c, directory=cache) for c in ("disc", "pad")}).model
    k0, k1 = model.stiffness(0.0), model.stiffness(1.0) - model.stiffness(0.0)
    best = None
    for i in range(model.n):
        for j in range(i + 1, model.n):
            if min(k0[i, i], k0[j, j]) < (2 * np.pi * 100) ** 2:
                continue  # the pads' rigid-body coordinates
            a0, a1 = (k0[i, i] - k0[j, j]) / 2, (k1[i, i] - k1[j, j]) / 2
            d = np.poly1d([a1 ** 2 + k1[i, j] * k1[j, i], 2 * a0 * a1 + k0[i, j] * k1[j, i] + k1[i, j] * k0[j, i],
                           a0 ** 2 + k0[i, j] * k0[j, i]])
            # an onset: a root where the discriminant turns negative (the two modes merge); a double
            # root where it only touches zero is two uncoupled modes crossing, no instability
            onsets = [r.real for r in d.roots if abs(r.imag) < 1e-12 * abs(r) and r.real > 0
                      and d(r.real * (1 - 1e-4)) > 0 > d(r.real * (1 + 1e-4))]
            if onsets and (best is None or min(onsets) < best[0]):
                best = (min(onsets), [i, j])
    assert best is not None and best[0] < 5.0
    mu_star, pair_index = best
    pair = model.restricted(pair_index)
    result = stability_analysis(pair, np.linspace(0.0, 1.5 * mu_star, 61))
    onset = result.instabilities[0]
    assert onset.mu_cr == pytest.approx(mu_star, rel=1e-8)
    kk = pair.stiffness(mu_star)
    assert onset.frequency_hz == pytest.approx(math.sqrt((kk[0, 0] + kk[1, 1]) / 2) / (2 * math.pi), rel=1e-8)


@pytest.mark.parametrize("overrides, message", [
    (["pad.outer_radius=0.15"], r"pad\.outer_radius = 0\.15 \[m\]: the pad overhangs the disc"),
    (["pad.inner_radius=0.08"], r"pad\.inner_radius = 0\.08 \[m\]: the outboard pad meets the hat"),
    (["pad.backing_arc_deg=40"], r"pad\.backing_arc_deg = 40\.0 \[deg\]: must not be smaller than pad\.arc_deg"),
    (["disc.hat_top_thickness=0.05"], r"disc\.hat_top_thickness = 0\.05 \[m\]: must be smaller than disc\.hat_height"),
    (["disc.bolt_hole_pitch_radius=0.078"], r"disc\.bolt_hole_pitch_radius = 0\.078 .*the holes leave the hat's top"),
    (["disc.hat_radius=0.2"], r"disc\.bore_radius < disc\.hat_radius - disc\.hat_wall < disc\.hat_radius < "
                              r"disc\.outer_radius must hold"),
    (["modal.residual_theta_order=2"], r"modal\.residual_theta_order = 2: residual-flexibility vectors are built "
                                       r"for drum linings only"),
    (["brake.kind=rim"], r"brake\.kind = 'rim'"),
    (["disc.vane_count=36", "disc.vent_height=0.012"], r"disc\.vent_height = 0\.012 \[m\]: leaves no cheeks"),
    (["disc.vane_count=60", "disc.vane_width=0.01"], r"disc\.vane_count = 60: vanes 0\.01 m wide overlap"),
    (["pad.chamfer_length=0.05"], r"pad\.chamfer_length = 0\.05 \[m\]: the two chamfers meet on the friction face"),
    (["pad.chamfer_length=0.02", "pad.chamfer_angle_deg=40"], r"pad\.chamfer_angle_deg = 40\.0: the chamfer .* cuts "
                                                              r"through the friction material"),
])
def test_bad_disc_brakes_are_refused_naming_the_field(overrides, message):
    with pytest.raises(CaseError, match=message):
        with_overrides(DISC, overrides)


def test_a_component_of_the_other_kind_of_brake_is_refused(tmp_path, capsys):
    from brakefe.cli import main

    assert main(["mesh", str(GEOMETRY / "disc_brake.toml"), "--component", "shoe",
                 "--out", str(tmp_path / "x.msh")]) == 2
    assert "--component 'shoe': not a component of this disc brake (brake.kind); its components: disc, pad" \
        in capsys.readouterr().err
    assert not (tmp_path / "x.msh").exists()


#: The example disc brake as the end-to-end test runs it (one converged instability, measured:
#: modes 21/22, mu_cr 0.3423, 2899 Hz, pads anti-phase; 60 s on 2 cores).
RUN = ["--set", "mesh.disc_size=0.012", "--set", "mesh.pad_size=0.008", "--set", "contact.n_theta=24",
       "--set", "contact.n_r=8", "--set", "analysis.full_order_modes=80", "--set", "analysis.k_sweep_steps=5"]


def _growing(s: np.ndarray) -> np.ndarray:
    """The growing roots of s = -lambda^2 (of a merged pair, the one with Im s < 0)."""
    return s[s.imag < -1e-6 * np.abs(s)]


def _in_band(s: np.ndarray, band_hz: float) -> np.ndarray:
    return s[np.sqrt(s).real / (2 * np.pi) <= band_hz]


@pytest.mark.slow
def test_brakefe_run_on_the_disc_brake_gives_the_trusted_report_and_the_direct_solves_instabilities(tmp_path,
                                                                                                    cache):
    """``brakefe run geometry/disc_brake.toml``: the trusted report of a disc brake (pads' phases,
    the disc's nodal diameters, the squeal mode's pictures). In either sense of rotation (a run
    with ``placement.rotation = "cw"`` beside the default ccw: the mirror image, so the same
    instabilities), the whole FE brake solved directly (sparse shift-invert of M^-1 K(mu), 55k
    DOFs) agrees with the run's model both ways, to the modal truncation error: every instability
    in the trusted band is a merged pair of the whole brake inside its interval, and at the middle
    of each interval and at the top of the mu range, with the whole band searched, every growing
    root of the whole brake in the band is one of the model's and every one of the model's is
    one of the whole brake's."""
    import json

    import scipy.linalg as sla

    from brakefe.cli import main
    from brakefe.fom.system import full_order_eigenvalues
    from brakefe.rom.reductors.whole_brake import reference_model

    runs = {}
    for rotation in ("ccw", "cw"):
        out = tmp_path / rotation
        assert main(["run", str(GEOMETRY / "disc_brake.toml"), *RUN, "--set", f"placement.rotation={rotation}",
                     "--out", str(out)]) == 0
        runs[rotation] = json.loads((out / "summary.json").read_text())
    summary, out = runs["ccw"], tmp_path / "ccw"
    assert summary["case"]["brake"]["kind"] == "disc" and summary["interface"]["kind"] == "annulus"
    assert set(summary["components"]) == {"disc", "pad"}
    top = summary["headline"]
    assert top is not None and top["converged"]
    report = (out / "report.html").read_text()
    assert "Squeal predicted" in report and "pad phase" in report
    assert "shoes" not in report and "[shoe]" not in report  # the disc's words and sections, not the drum's
    squeal = [s for s in summary["squeal_modes"] if s["modes"] == top["modes"]]
    assert squeal and squeal[0]["png"] and set(squeal[0]["nodal_diameters"]) == {"disc"}
    assert (out / squeal[0]["png"]).stat().st_size > 0
    # the mirror image: the same instabilities (its own coupled modes and onsets: measured 1.1e-6 in
    # mu, 1e-8 in frequency)
    assert runs["cw"]["case"]["placement"]["rotation"] == "cw"
    assert [x["modes"] for x in runs["cw"]["instabilities"]] == [x["modes"] for x in summary["instabilities"]]
    for x, y in zip(runs["cw"]["instabilities"], summary["instabilities"]):
        assert x["mu_cr"] == pytest.approx(y["mu_cr"], rel=1e-5)
        assert (x["mu_end"] is None) == (y["mu_end"] is None)
        assert x["mu_end"] is None or x["mu_end"] == pytest.approx(y["mu_end"], rel=1e-5)
        assert x["frequency_hz"] == pytest.approx(y["frequency_hz"], rel=1e-6)
        assert x["checks"]["in_trust_band"] == y["checks"]["in_trust_band"]

    base = with_overrides(load_case(GEOMETRY / "disc_brake.toml"), [a for a in RUN if a != "--set"])
    meshes = {c: mesh_component(base, c) for c in ("disc", "pad")}
    # normwise in s = omega^2, the modal truncation error of 80 coupled modes (measured 1.5e-4,
    # 7e-5 in frequency; the drum's: 7e-5 at 80 modes)
    tol = 3e-4
    for rotation, summary in runs.items():
        case = with_overrides(base, [f"placement.rotation={rotation}"])
        model = reference_model(case, directory=cache).reduction.model  # the run's (found in its cache)
        system = full_order_system(case, meshes)
        band_hz = summary["trust"]["band_hz"][1]
        rows = [r for r in summary["instabilities"] if r["checks"]["in_trust_band"]]
        assert rows
        mus = []
        for row in rows:  # model -> FE: each instability a merged pair of the whole brake
            end = row["mu_end"] if row["mu_end"] is not None else summary["mu_range"][1]
            mus.append(0.5 * (row["mu_cr"] + end))
            merged = _growing(full_order_eigenvalues(system, mus[-1], row["frequency_hz"], n=10))
            assert merged.size == 1, rotation  # the pair, merged, nearest its squeal frequency
            near = _growing(sla.eigvals(model.stiffness(mus[-1])))
            assert np.abs(near - merged[0]).min() < tol * np.abs(merged[0]), rotation
        for mu in [*mus, summary["mu_range"][1]]:  # both ways over the whole band
            # the 40 nearest 0.72 x the band's top reach past both its ends (measured: the farthest
            # 1.33 sigma away; the brake has no rigid mode), for roots growing at up to 5 % of the
            # top's angular frequency (measured: 7e-5 of their own)
            s = full_order_eigenvalues(system, mu, 0.72 * band_hz, n=40)
            assert shift_invert_covers(s, 0.72 * band_hz, band_hz, growth=0.05 * 2 * np.pi * band_hz), (rotation, mu)
            fe, mine = _growing(s), _growing(sla.eigvals(model.stiffness(mu)))
            assert _in_band(fe, band_hz).size >= (mu in mus)  # measured: 21/22 mid-interval, none at 0.5
            for found, among in ((_in_band(fe, band_hz), mine), (_in_band(mine, band_hz), fe)):
                for r in found:
                    assert among.size and np.abs(among - r).min() < tol * np.abs(r), (rotation, mu, r)


@pytest.mark.parametrize("component, volumes", [("disc", disc_volumes), ("pad", pad_volumes)])
def test_brakefe_mesh_writes_the_disc_and_the_pad_as_step(tmp_path, component, volumes):
    """``brakefe mesh --out x.step`` of the disc brake's components: the solids read back by
    OpenCASCADE have the analytic volumes (the chamfered pad's too)."""
    from brakefe.cli import main
    from brakefe.fe.gmsh_io import gmsh_session

    out = tmp_path / f"{component}.step"
    assert main(["mesh", str(GEOMETRY / "disc_brake.toml"), "--component", component,
                 "--set", "pad.chamfer_length=0.006", "--out", str(out)]) == 0
    with gmsh_session("read") as gmsh:
        gmsh.option.setString("Geometry.OCCTargetUnit", "M")
        shapes = gmsh.model.occ.importShapes(str(out))
        gmsh.model.occ.synchronize()
        total = sum(gmsh.model.occ.getMass(3, t) for d, t in shapes if d == 3)
    exact = sum(volumes(with_overrides(DISC, ["pad.chamfer_length=0.006"])).values())
    assert total == pytest.approx(exact, rel=1e-6)


@pytest.mark.slow
def test_a_sweep_of_the_caliper_runs_on_the_parametric_basis_within_its_stated_error(tmp_path, cache):
    """``brakefe sweep --param caliper.abutment_stiffness`` on the end-to-end test's disc brake:
    on the parametric basis (the caliper's stiffnesses are spring fields), its residual estimate
    of the error of mu_cr,min at every point confirmed by exact re-solves (``--verify``: the ends
    and the middle): the true error within ESTIMATE_FACTOR x the estimate and within the
    tolerance (measured before the estimate: 3.1e-4 in mu_cr; 53 s)."""
    import json

    from brakefe.cli import main
    from brakefe.study.verified import ESTIMATE_FACTOR

    out = tmp_path / "sweep"
    assert main(["sweep", str(GEOMETRY / "disc_brake.toml"), *RUN, "--param", "caliper.abutment_stiffness",
                 "--values", "1e7:4e7:3", "--verify", "--out", str(out)]) == 0
    data = json.loads((out / "sweep_caliper.abutment_stiffness.json").read_text())
    basis = data["basis"]
    assert basis["kind"] == "parametric" and basis["within_tolerance"] and len(basis["estimates"]) == 3
    assert len(basis["checks"]) == 3
    for c in basis["checks"]:
        assert c["mu_cr_min_relative_difference"] <= ESTIMATE_FACTOR * c["estimated_relative_error"] + 1e-7, c
        assert c["mu_cr_min_relative_difference"] <= basis["tolerance"]
    assert all(m is not None for m in data["mu_cr_min"])


@pytest.mark.slow
def test_a_ventilated_disc_brake_runs_end_to_end(tmp_path, cache):
    """``geometry/disc_brake_vented.toml`` (two cheeks, 36 radial vanes) on coarse meshes: the
    disc's volume and faces against the analytic solid, a mirror-symmetric mesh, and ``brakefe
    run`` gives its report."""
    import json

    from scipy.spatial import cKDTree

    from brakefe.cli import main

    vented = with_overrides(load_case(GEOMETRY / "disc_brake_vented.toml"), ["mesh.disc_size=0.01"])
    mesh = mesh_component(vented, "disc")
    sk = to_skfem(mesh)
    for exact, meshed in ((disc_volumes(vented), mesh_volumes(sk)), (disc_areas(vented), mesh_areas(sk))):
        for name, value in exact.items():
            assert meshed[name] == pytest.approx(value, rel=1e-4), name  # measured 4e-7, the holes 2.4e-5
    assert cKDTree(mesh.nodes).query(mesh.nodes * [1.0, -1.0, 1.0])[0].max() < 1e-12
    out = tmp_path / "vented"
    assert main(["run", str(GEOMETRY / "disc_brake_vented.toml"), "--set", "mesh.disc_size=0.01",
                 "--set", "mesh.pad_size=0.008", "--set", "contact.n_theta=24", "--set", "contact.n_r=8",
                 "--set", "analysis.full_order_modes=60", "--set", "analysis.k_sweep_steps=3", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["case"]["disc"]["vane_count"] == 36 and summary["components"]["disc"]["n_nodes"] == mesh.n_nodes
    assert (out / "report.html").exists()


@pytest.mark.slow
def test_the_disc_brake_damped_and_its_robustness_study(tmp_path, cache):
    """The end-to-end test's disc brake with modal damping (zeta on the disc, the rotor component,
    and on the pads) gives its damped report beside the undamped one (checked alike: the undamped
    headline is the undamped run's), and ``brakefe uq`` over the abutments' stiffness and the pad's
    modulus evaluates every sample (separate runs)."""
    import json

    from brakefe.cli import main

    out = tmp_path / "damped"
    assert main(["run", str(GEOMETRY / "disc_brake.toml"), *RUN, "--set", "damping.drum_modal_ratio=0.0005",
                 "--set", "damping.shoe_modal_ratio=0.002", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert "0.0005 disc, 0.002 pads" in summary["trust"]["model"]
    plain = summary["without_damping"]["headline"]
    assert plain["modes"] == [21, 22] and plain["mu_cr"] == pytest.approx(0.3423, abs=5e-4)  # the undamped run's
    uq = tmp_path / "uq"
    assert main(["uq", str(GEOMETRY / "disc_brake.toml"), *RUN, "--vary", "caliper.abutment_stiffness=uniform:1e7:4e7",
                 "--vary", "friction_material.youngs_modulus_z=uniform:4e8:6e8", "--samples", "3", "--workers", "2",
                 "--out", str(uq)]) == 0
    result = json.loads((uq / "uq.json").read_text())
    assert result["n_evaluated"] == 3 and result["n_failed"] == 0 and result["n_invalid"] == 0
    rows = (uq / "samples.csv").read_text().splitlines()[1:]
    assert len(rows) == 3 and all(r.endswith(",ok") for r in rows)
