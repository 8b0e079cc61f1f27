"""Wedges and meshes that mix element types (brakefe.fe.tetrahedralise): split into tetra10 on
their own geometry, conformingly, their groups carried over.

Independent truths: the thin ring's closed-form bending frequency and the rate of convergence
to it, the ring's exact volume and surface areas, the boundary's face count (a conforming split
has no faces inside), and closed checks on what is refused.
"""

from __future__ import annotations

import math
import warnings

import meshio
import numpy as np
import pytest
from test_hexahedra import B, H, R, STEEL, _ring_closed_form, component_modes

from brakefe.fe.elements import boundary_faces
from brakefe.fe.hexahedra import ring_mesh
from brakefe.fe.imported import ImportedMeshError, MeshSource, read_component_mesh
from brakefe.fe.measure import mesh_areas, mesh_volumes
from brakefe.fe.skfem_adapter import to_skfem

VOLUME = math.pi * ((R + H / 2) ** 2 - (R - H / 2) ** 2) * B
#: Each hexahedron27 of the ring as two wedge15 (VTK's order: corners, then the mid-edge nodes of
#: edges 01, 12, 20, 34, 45, 53, 03, 14, 25), cut on the diagonal plane of corners 0, 2, 6, 4;
#: the diagonals' midpoints are the hexahedron's face-centre nodes (20-25: x-, x+, y-, y+, z-, z+).
_WEDGES = ([0, 1, 2, 4, 5, 6, 8, 9, 24, 12, 13, 25, 16, 17, 18], [0, 2, 3, 4, 6, 7, 24, 10, 11, 25, 14, 15, 16, 18, 19])
#: The linear wedges of a hexahedron (the same cut, corners only).
_LINEAR = ([0, 1, 2, 4, 5, 6], [0, 2, 3, 4, 6, 7])


def _ring_file(path, n_theta, hexes=0, linear=False, **sets):
    """The thin ring (``n_theta`` elements around, one across) as wedges, the first ``hexes``
    hexahedra kept whole (hexahedron20, or hexahedron when ``linear``), written by meshio."""
    from meshio import _mesh

    _mesh.topological_dimension.setdefault("wedge15", 3)  # meshio's missing entry (brakefe.fe.imported)
    ring = ring_mesh("hexahedron27", R - H / 2, R + H / 2, B, n_theta, 1, 1)
    conn = ring.elements
    kept = conn[:hexes, :8] if linear else conn[:hexes, :20]
    cut = [conn[hexes:][:, w] for w in (_LINEAR if linear else _WEDGES)]
    blocks = ([("hexahedron" if linear else "hexahedron20", kept)] if hexes else []) + [
        ("wedge" if linear else "wedge15", np.vstack(cut))]
    used = np.unique(np.concatenate([b.ravel() for _, b in blocks]))
    renumber = np.full(ring.n_nodes, -1)
    renumber[used] = np.arange(used.size)
    nodes = ring.nodes[used]
    mesh = meshio.Mesh(nodes, [(t, renumber[b]) for t, b in blocks])
    r = np.hypot(nodes[:, 0], nodes[:, 1])
    mesh.point_sets = {name: np.flatnonzero(rule(r, nodes[:, 2])) for name, rule in sets.items()}
    mesh.write(path)
    return path


def _read(path, surfaces=None):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        mesh = read_component_mesh("ring", MeshSource(path, "m", None, surfaces or {}))
    return mesh, [str(w.message) for w in caught]


def _in_plane_n2(mesh) -> float:
    modes = component_modes(mesh, STEEL, 10)
    assert modes.n_rigid == 6
    return next(float(modes.frequencies_hz[i]) for i in range(6, modes.n_modes)
                if np.linalg.norm(modes.shapes[2::3, i]) < 0.3 * np.linalg.norm(modes.shapes[:, i]))


def test_a_wedge_ring_converges_to_the_closed_form_at_the_quadratic_rate(tmp_path):
    """The thin ring of quadratic wedges (two per hexahedron of the structured ring; 48, 96, 192
    around), each split into three tetra10 on its geometry (no face inside the split): its n = 2
    in-plane frequency converges at rate 3.2 (measured, pre-asymptotic; O(h^4) in the eigenvalue
    is 4; hexahedron20: 3.8) to within 5e-4 of the closed form (measured +0.54 %, +0.037 %,
    -0.017 %; the converged 3-D ring sits 0.04 % below thin-ring theory), the volume to 1e-7,
    and the reader says what it did, with the counts."""
    f = []
    for n in (48, 96, 192):
        mesh, said = _read(_ring_file(tmp_path / f"ring{n}.vtu", n))
        assert mesh.element.name == "tetra10" and mesh.n_elements == 2 * n * 3
        assert any(f"its {2 * n} elements became {6 * n} tetra10" in s for s in said)
        assert boundary_faces(mesh.elements).shape[0] == 8 * n  # 2 per quadrilateral, 1 per triangle: none inside
        f.append(_in_plane_n2(mesh))
    assert mesh_volumes(to_skfem(mesh))["ring"] == pytest.approx(VOLUME, rel=1e-7)
    rate = math.log2((f[0] - f[1]) / (f[1] - f[2]))
    assert 3.0 < rate < 4.5, (f, rate)
    assert abs(f[2] / _ring_closed_form(2) - 1) < 5e-4, f


def test_the_split_is_conforming_and_positive_whatever_the_node_numbers(tmp_path):
    """The wedge ring with its nodes numbered at random (so every diagonal rule and every turn of
    the wedges occurs, their smallest node on either triangle): one conforming mesh still (no
    face inside), every tetrahedron positive, the volume to 1e-7, the bending frequency within
    1e-3 of the ring numbered in order (the diagonals differ: another mesh of the same solid)."""
    ordered, _ = _read(_ring_file(tmp_path / "ordered.vtu", 96))
    ring = meshio.read(tmp_path / "ordered.vtu")
    new = np.random.default_rng(7).permutation(len(ring.points))
    old = np.argsort(new)  # node i of the file is node new[i] of the shuffled one
    meshio.Mesh(ring.points[old], [("wedge15", new[ring.cells[0].data])]).write(tmp_path / "shuffled.vtu")
    shuffled, _ = _read(tmp_path / "shuffled.vtu")
    assert boundary_faces(shuffled.elements).shape[0] == 8 * 96
    c = shuffled.nodes[shuffled.elements[:, :4]]
    assert np.all(np.einsum("ei,ei->e", np.cross(c[:, 1] - c[:, 0], c[:, 2] - c[:, 0]), c[:, 3] - c[:, 0]) > 0)
    assert mesh_volumes(to_skfem(shuffled))["ring"] == pytest.approx(VOLUME, rel=1e-7)
    assert _in_plane_n2(shuffled) == pytest.approx(_in_plane_n2(ordered), rel=1e-3)


def test_hexahedra_beside_wedges_are_one_conforming_tetrahedral_mesh(tmp_path):
    """Half the ring hexahedron20, half wedge15, in one Abaqus file (C3D20 and C3D15), its inner
    cylinder a node set: split into one tetra10 mesh with no face inside it (the boundary's faces
    are the ring's: 4 per quadrilateral, 1 per triangle), its volume and the inner cylinder's
    area exact to 1e-7 (the node set took the new nodes on it), its bending doublet within 5e-4
    of the closed form and split by less than 1e-6."""
    inner = R - H / 2
    path = _ring_file(tmp_path / "mixed.inp", 96, hexes=48, INNER=lambda r, z: r < inner + 1e-9)
    mesh, said = _read(path, {"inner": "INNER"})
    assert any("hexahedron20, wedge15: a component is one element type" in s for s in said)
    assert mesh.n_elements == 48 * 24 + 96 * 14
    faces = boundary_faces(mesh.elements)
    assert faces.shape[0] == 2 * 96 * 4 + 2 * 48 * 4 + 2 * 96  # inner, outer; bottom, top: hexahedra, wedges
    sk = to_skfem(mesh)
    assert mesh_volumes(sk)["ring"] == pytest.approx(VOLUME, rel=1e-7)
    assert mesh_areas(sk)["inner"] == pytest.approx(2 * math.pi * inner * B, rel=1e-7)
    modes = component_modes(mesh, STEEL, 10)
    pair = modes.frequencies_hz[6:8]
    assert abs(pair[0] / _ring_closed_form(2) - 1) < 5e-4 and abs(pair[1] / pair[0] - 1) < 1e-6


def test_first_order_wedges_are_made_quadratic_on_their_straight_edges(tmp_path):
    """Linear wedges (C3D6) with linear hexahedra: split and given mid-edge nodes on their straight
    edges; the volume is the faceted ring's, the polygon prism's (to 1e-12)."""
    mesh, said = _read(_ring_file(tmp_path / "linear.inp", 24, hexes=12, linear=True))
    assert mesh.element.name == "tetra10" and any("hexahedron, wedge" in s for s in said)
    n = 24
    polygon = 0.5 * n * math.sin(2 * math.pi / n) * ((R + H / 2) ** 2 - (R - H / 2) ** 2) * B
    assert mesh_volumes(to_skfem(mesh))["ring"] == pytest.approx(polygon, rel=1e-12)


def test_what_the_split_cannot_join_is_refused_naming_the_types(tmp_path):
    """First- and second-order elements together, 27-node hexahedra beside wedges, pyramids:
    each refused, naming the types and the file."""
    from meshio import _mesh

    _mesh.topological_dimension.setdefault("wedge15", 3)
    ring = meshio.read(_ring_file(tmp_path / "w.vtu", 12))
    wedges = ring.cells[0].data
    pts = ring.points
    cases = {"orders.vtu": [("wedge15", wedges), ("tetra", np.array([[0, 1, 2, 3]]))],
             "hex27.vtu": [("wedge15", wedges), ("hexahedron27", np.arange(27)[None])],
             "pyramid.vtu": [("wedge15", wedges), ("pyramid", np.array([[0, 1, 2, 3, 4]]))]}
    words = {"orders.vtu": r"mixes first- and second-order elements \(tetra, wedge15\)",
             "hex27.vtu": r"27-node hexahedra beside other element types",
             "pyramid.vtu": r"element types \['pyramid'\] are not read"}
    for name, cells in cases.items():
        meshio.Mesh(pts, cells).write(tmp_path / name)
        with pytest.raises(ImportedMeshError, match=words[name]):
            read_component_mesh("ring", MeshSource(tmp_path / name, "m", None, {}))
