"""gmsh meshes against the analytic solids: volumes, group areas, Jacobians, round trips."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import CASES, component_mesh, skfem_mesh

from brakefe.fe.components import component as describe
from brakefe.fe.measure import (
    mesh_areas,
    mesh_volumes,
    min_jacobian,
)
from brakefe.fe.component_mesh import ComponentMesh, MeshError
from brakefe.fe.gmsh_io import read_msh, write_mesh
from brakefe.fe.skfem_adapter import to_skfem

COMPONENT_GROUPS = {
    "drum": ({"drum"}, {"clamp", "friction_surface"}),
    "shoe": ({"steel", "lining"}, {"friction_surface"}),
}


@pytest.mark.parametrize("component", ["drum", "shoe"])
def test_volumes_match_analytic_solids(case_name, component):
    exact = describe(component).volumes(CASES[case_name])
    meshed = mesh_volumes(skfem_mesh(case_name, component))
    assert set(meshed) == set(exact)
    for name, volume in exact.items():
        assert meshed[name] == pytest.approx(volume, rel=1e-4), name  # the README: < 1e-4


@pytest.mark.parametrize("component", ["drum", "shoe"])
def test_group_areas_match_analytic_surfaces(case_name, component):
    exact = describe(component).areas(CASES[case_name])
    meshed = mesh_areas(skfem_mesh(case_name, component))
    assert set(meshed) == set(exact) == COMPONENT_GROUPS[component][1]
    for name, area in exact.items():
        assert meshed[name] == pytest.approx(area, rel=1e-4), name


@pytest.mark.parametrize("component", ["drum", "shoe"])
def test_jacobians_positive_everywhere(case_name, component):
    assert min_jacobian(skfem_mesh(case_name, component)) > 0.0


@pytest.mark.parametrize("component", ["drum", "shoe"])
def test_groups_non_empty_and_on_the_right_surfaces(component):
    mesh = component_mesh("nominal", component)
    regions, surfaces = COMPONENT_GROUPS[component]
    assert set(mesh.regions) == regions and set(mesh.surfaces) == surfaces
    assert all(len(v) > 0 for v in mesh.regions.values())
    assert all(len(v) > 0 for v in mesh.surfaces.values())
    # every element is in exactly one region
    ids = np.concatenate(list(mesh.regions.values()))
    assert np.array_equal(np.sort(ids), np.arange(mesh.n_elements))
    # friction-surface nodes (corner and mid-edge) lie on r = r_d
    r_d = CASES["nominal"].drum.inner_radius
    nodes = mesh.nodes[np.unique(mesh.surfaces["friction_surface"])]
    assert np.abs(np.hypot(nodes[:, 0], nodes[:, 1]) - r_d).max() < 1e-9


def test_clamp_nodes_lie_on_the_bolt_hole_walls():
    case = CASES["nominal"]
    d = case.drum
    nodes = component_mesh("nominal", "drum").nodes
    walls = nodes[np.unique(component_mesh("nominal", "drum").surfaces["clamp"])]
    angle = np.radians(d.bolt_hole_phase_deg) + 2 * np.pi * np.arange(d.bolt_hole_count) / d.bolt_hole_count
    centres = d.bolt_hole_pitch_radius * np.column_stack([np.cos(angle), np.sin(angle)])
    dist = np.linalg.norm(walls[:, None, :2] - centres[None], axis=2).min(axis=1)
    assert np.abs(dist - d.bolt_hole_diameter / 2).max() < 1e-9
    assert walls[:, 2].min() >= -d.cap_thickness - 1e-12 and walls[:, 2].max() <= 1e-12


def test_shoe_regions_are_conforming_and_lining_is_on_the_table():
    mesh = component_mesh("nominal", "shoe")
    steel = np.unique(mesh.elements[mesh.regions["steel"]])
    lining = np.unique(mesh.elements[mesh.regions["lining"]])
    shared = mesh.nodes[np.intersect1d(steel, lining)]
    # steel and lining share nodes (one conforming mesh) exactly on the table's outer face
    assert len(shared) > 100
    r = np.hypot(shared[:, 0], shared[:, 1])
    assert np.abs(r - CASES["nominal"].shoe.table_outer_radius).max() < 1e-9


@pytest.mark.parametrize("component", ["drum", "shoe"])
def test_msh_round_trip_keeps_nodes_elements_and_groups(tmp_path, component):
    mesh = component_mesh("nominal", component)
    path = write_mesh(mesh, tmp_path / f"{component}.msh")
    back = read_msh(path, name=component)
    assert back.n_nodes == mesh.n_nodes and back.n_elements == mesh.n_elements
    np.testing.assert_array_equal(back.nodes, mesh.nodes)
    np.testing.assert_array_equal(back.elements, mesh.elements)
    assert back.regions.keys() == mesh.regions.keys()
    assert back.surfaces.keys() == mesh.surfaces.keys()
    for k in mesh.surfaces:
        np.testing.assert_array_equal(back.surfaces[k], mesh.surfaces[k])
    a, b = skfem_mesh("nominal", component), to_skfem(back)
    assert b.doflocs.shape == a.doflocs.shape and b.t.shape == a.t.shape
    for k in a.boundaries:
        np.testing.assert_array_equal(b.boundaries[k], a.boundaries[k])
    for k in a.subdomains:
        np.testing.assert_array_equal(b.subdomains[k], a.subdomains[k])


def test_msh_is_readable_by_meshio_with_named_groups(tmp_path):
    import meshio

    mesh = component_mesh("nominal", "shoe")
    m = meshio.read(write_mesh(mesh, tmp_path / "shoe.msh"))
    assert set(m.field_data) == {"steel", "lining", "friction_surface"}
    assert len(m.cells_dict["tetra10"]) == mesh.n_elements
    assert len(m.cells_dict["triangle6"]) == len(mesh.surfaces["friction_surface"])


def test_vtu_output(tmp_path):
    import meshio

    mesh = component_mesh("nominal", "drum")
    m = meshio.read(write_mesh(mesh, tmp_path / "drum.vtu"))
    assert len(m.points) == mesh.n_nodes and len(m.cells_dict["tetra10"]) == mesh.n_elements


def test_skfem_node_order_matches_gmsh_mid_edge_nodes():
    """The P2 mid-edge dofs of the skfem mesh sit exactly at gmsh's mid-edge nodes."""
    mesh = skfem_mesh("nominal", "shoe")
    from skfem import Basis, ElementTetP2

    basis = Basis(mesh, ElementTetP2(), intorder=1)
    x = mesh.doflocs[:, basis.element_dofs]  # (3, 10, nelems)
    pairs = [(0, 1), (1, 2), (0, 2), (0, 3), (1, 3), (2, 3)]  # skfem edge order
    for k, (i, j) in enumerate(pairs):
        mid = x[:, 4 + k]
        chord = 0.5 * (x[:, i] + x[:, j])
        edge = np.linalg.norm(x[:, i] - x[:, j], axis=0)
        # curved edges bow a little off the chord; a wrong order would be a whole edge off
        assert np.all(np.linalg.norm(mid - chord, axis=0) < 0.1 * edge)


def test_bad_mesh_inputs_fail_clearly(tmp_path):
    mesh = component_mesh("nominal", "drum")
    with pytest.raises(ValueError, match=r"extension must be \.msh or \.vtu"):
        write_mesh(mesh, tmp_path / "drum.stl")
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(MeshError, match="tetra10"):
        ComponentMesh("x", np.zeros((4, 3)), np.zeros((1, 4), dtype=int))
    with pytest.raises(FileNotFoundError):
        read_msh(tmp_path / "missing.msh")


def test_interrupted_write_leaves_nothing(tmp_path, monkeypatch):
    import brakefe.fe.gmsh_io as gmsh_io

    def boom(mesh, path):
        path.write_text("partial")
        raise KeyboardInterrupt

    monkeypatch.setattr(gmsh_io, "_write_msh", boom)
    with pytest.raises(KeyboardInterrupt):
        write_mesh(component_mesh("nominal", "drum"), tmp_path / "drum.msh")
    assert list(tmp_path.iterdir()) == []


def test_mesh_size_controls_resolution():
    from brakefe.fe.builders import build_shoe_mesh

    case = CASES["nominal"]
    coarse = build_shoe_mesh(case.shoe, case.lining, 0.012)
    fine = component_mesh("nominal", "shoe")
    assert coarse.n_elements < fine.n_elements / 2


def test_drum_mesh_is_half_turn_symmetric_for_even_hole_counts():
    from scipy.spatial import cKDTree

    for case_name in ("nominal", "perturbed_a"):  # 6 and 4 holes
        mesh = component_mesh(case_name, "drum")
        dist, _ = cKDTree(mesh.nodes).query(mesh.nodes * [-1.0, -1.0, 1.0])
        assert dist.max() < 1e-12
        for faces in mesh.surfaces.values():
            centres = mesh.nodes[faces].mean(axis=1)
            dist, _ = cKDTree(centres).query(centres * [-1.0, -1.0, 1.0])
            assert dist.max() < 1e-12


def test_one_description_per_component_drives_meshing_materials_and_the_cache_key():
    """Every component is one description (brakefe.fe.components): its FE inputs are exactly its
    sections, mesh size, mode count and boundary condition, and a description with another
    mesh-size field changes only that field."""
    from brakefe.fe.components import COMPONENTS, case_components, component
    from brakefe.fe.modal import component_materials
    from brakefe.fe.store import modal_inputs

    case = CASES["nominal"]
    assert set(COMPONENTS) == {"drum", "shoe", "shoe1", "shoe2", "disc", "pad"}
    drum_brake = [component(n) for n in case_components(case)]
    assert [c.name for c in drum_brake] == ["drum", "shoe"]
    for c in drum_brake:
        inputs = modal_inputs(case, c.name)
        assert set(c.sections) | {"mesh_size", "n_modes", "boundary"} <= set(inputs)
        assert inputs["mesh_size"] == c.size(case) and inputs["n_modes"] == c.n_modes(case)
        assert set(component_materials(case, c.name)) == set(c.materials)
        assert set(component_mesh("nominal", c.name).regions) == set(c.materials)
        finer = c.sized(case, 0.5 * c.size(case))
        assert c.size(finer) == 0.5 * c.size(case)
        others = [o for o in drum_brake if o is not c]
        assert all(o.size(finer) == o.size(case) for o in others)
    assert component("drum").clamp == "clamp" and component("shoe").clamp is None
    assert component("shoe1").in_place and component("shoe2").materials == component("shoe").materials
    with pytest.raises(ValueError, match="must be one of drum, shoe, shoe1, shoe2, disc, pad"):
        component("caliper")


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="reads the signal mask from /proc")
def test_a_gmsh_session_leaves_sigpipe_ignored():
    """gmsh.initialize resets SIGPIPE to its default action at the OS level; the session puts
    Python's handler (ignore) back, so a dead pool worker's pipe raises instead of killing us."""
    from brakefe.fe.gmsh_io import gmsh_session

    def ignored() -> bool:
        line = next(x for x in Path("/proc/self/status").read_text().splitlines() if x.startswith("SigIgn"))
        return bool(int(line.split()[1], 16) >> 12 & 1)  # SIGPIPE = 13

    assert ignored()
    with gmsh_session("probe"):
        assert ignored()
    assert ignored()


def _mesh_in_daemon(conn) -> None:
    from brakefe.fe.mesh import mesh_component
    from brakefe.parallel import in_process_only

    try:
        mesh = mesh_component(CASES["nominal"], "shoe")
        conn.send((in_process_only(), mesh.nodes, mesh.elements))
    except Exception as exc:  # sent back: the assertion below shows it
        conn.send(exc)


def test_a_daemonic_process_meshes_in_process():
    """A default Dask worker is a daemonic process, which may not have children: meshing there
    runs in the process itself and gives the same mesh as a child process would."""
    import multiprocessing

    ctx = multiprocessing.get_context("fork")
    receive, send = ctx.Pipe(duplex=False)
    daemon = ctx.Process(target=_mesh_in_daemon, args=(send,), daemon=True)
    daemon.start()
    got = receive.recv()
    daemon.join()
    assert not isinstance(got, Exception), got
    in_process, nodes, elements = got
    assert in_process and daemon.exitcode == 0
    mesh = component_mesh("nominal", "shoe")  # meshed in a child process
    np.testing.assert_array_equal(nodes, mesh.nodes)
    np.testing.assert_array_equal(elements, mesh.elements)


def test_gmsh_sessions_of_two_threads_take_turns():
    """Tasks of a Dask worker with several threads mesh in-process at once: gmsh's state is one
    per process, so the sessions are serialised instead of failing as nested."""
    from concurrent.futures import ThreadPoolExecutor

    from brakefe.fe.mesh import mesh_component
    from brakefe.parallel import in_process

    def build(_):
        with in_process():
            return mesh_component(CASES["nominal"], "shoe")

    with ThreadPoolExecutor(2) as pool:
        a, b = pool.map(build, range(2))
    np.testing.assert_array_equal(a.nodes, b.nodes)
    np.testing.assert_array_equal(a.elements, component_mesh("nominal", "shoe").elements)
