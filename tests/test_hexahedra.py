"""Hexahedral elements (8, 20, 27 nodes): the reference elements, the kernel against
scikit-fem's assembly of the same elements, a thin ring against the closed form with the
convergence rates, hexahedral files read back, subdivided tetra10 meshes, contact rows on quads."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from brakefe.fe.elasticity import assemble, isotropic
from brakefe.fe.elements import FACES, SOLIDS, element, jacobians
from brakefe.fe.hexahedra import ring_mesh, subdivide
from brakefe.fe.imported import ImportedMeshError, MeshSource, read_component_mesh, write_component_mesh
from brakefe.fe.modal import component_modes
from brakefe.fe.surface import surface_interpolation

HEXES = ("hexahedron", "hexahedron20", "hexahedron27")
E, NU, RHO = 2.1e11, 0.3, 7800.0
#: The thin ring: mean radius R, radial thickness h, axial width b [m].
R, H, B = 0.1, 0.004, 0.01
STEEL = {"ring": isotropic(E, NU, RHO)}


def _ring_closed_form(n: int) -> float:
    """In-plane bending frequency [Hz] of a free thin ring, n nodal diameters (Hoppe 1871; e.g.
    Blevins, Formulas for natural frequency and mode shape, table 9-1):
    omega^2 = E I / (rho A R^4) n^2 (n^2 - 1)^2 / (n^2 + 1), I = b h^3 / 12 about the axial axis."""
    i, a = B * H ** 3 / 12, B * H
    return math.sqrt(E * i / (RHO * a * R ** 4) * n ** 2 * (n ** 2 - 1) ** 2 / (n ** 2 + 1)) / (2 * math.pi)


def _in_plane_n2(kind: str, n_theta: int, n_r: int, n_z: int) -> float:
    """The ring's lowest in-plane flexible frequency [Hz] (axial share of the shape < 0.3)."""
    mesh = ring_mesh(kind, R - H / 2, R + H / 2, B, n_theta, n_r, n_z)
    modes = component_modes(mesh, STEEL, 10)
    assert modes.n_rigid == 6
    for i in range(6, modes.n_modes):
        shape = modes.shapes[:, i]
        if np.linalg.norm(shape[2::3]) < 0.3 * np.linalg.norm(shape):
            return float(modes.frequencies_hz[i])
    raise AssertionError("no in-plane mode among the first ten")


@pytest.mark.parametrize("name", SOLIDS + FACES)
def test_reference_elements_interpolate(name):
    """Kronecker delta at the nodes, partition of unity, gradients summing to zero, and the
    quadrature integrating the element's mass integrand exactly on the reference cell."""
    el = element(name)
    n, _ = el.shape(el.nodes)
    np.testing.assert_allclose(n, np.eye(el.n_nodes), atol=1e-13)
    x = np.random.default_rng(3).uniform(0.05, 0.3, (9, el.dim))
    n, dn = el.shape(x)
    np.testing.assert_allclose(n.sum(axis=1), 1.0, atol=1e-13)
    np.testing.assert_allclose(dn.sum(axis=1), 0.0, atol=1e-12)
    if el.dim == 3:
        points, weights = el.mass_points
        n, _ = el.shape(points)
        mass = (n * weights[:, None]).T @ n
        dense, dw = el.mass_points if el.name == "tetra10" else _tensor_gauss(6)
        nd, _ = el.shape(dense)
        np.testing.assert_allclose(mass, (nd * dw[:, None]).T @ nd, atol=1e-14 * abs(mass).max())


def _tensor_gauss(n: int):
    x, w = np.polynomial.legendre.leggauss(n)
    g = np.stack(np.meshgrid(x, x, x, indexing="ij"), axis=-1).reshape(-1, 3)
    return g, np.einsum("i,j,k->ijk", w, w, w).ravel()


@pytest.mark.parametrize("name", SOLIDS)
def test_mirror_turns_the_element_inside_out(name):
    el = element(name)
    x = el.nodes @ np.diag([1.0, 2.0, 3.0])
    points = el.stiffness_points[0]
    assert np.all(jacobians(el, x[None], points) > 0)
    assert np.all(jacobians(el, x[el.mirror()][None], points) < 0)


@pytest.mark.parametrize("kind,skfem_element", [("hexahedron", "ElementHex1"), ("hexahedron20", "ElementHexS2"),
                                                 ("hexahedron27", "ElementHex2")])
def test_kernel_reproduces_skfem_on_hexahedra(kind, skfem_element):
    """K and M of a ring of straight-edged hexahedra (mid nodes on the corners' map) against
    scikit-fem's assembly of the same element on the trilinear mesh, with the same Gauss rule."""
    import meshio
    import skfem
    from skfem.helpers import dot
    from skfem.io.meshio import from_meshio
    from skfem.models.elasticity import lame_parameters, linear_elasticity

    mesh = ring_mesh(kind, 0.09, 0.11, 0.01, 6, 1, 2)
    el = mesh.element
    straight = np.einsum("nc,eci->eni", el.corners.shape(el.nodes)[0], mesh.nodes[mesh.elements[:, :8]])
    nodes = mesh.nodes.copy()
    nodes[mesh.elements.ravel()] = straight.reshape(-1, 3)
    mesh = type(mesh)(mesh.name, nodes, mesh.elements, mesh.regions)
    k, m = assemble(mesh, STEEL)
    corners = np.unique(mesh.elements[:, :8])
    index = np.full(mesh.n_nodes, -1)
    index[corners] = np.arange(corners.size)
    sk_mesh = from_meshio(meshio.Mesh(nodes[corners], [("hexahedron", index[mesh.elements[:, :8]])]))
    points, weights = el.stiffness_points
    rule = (0.5 * (points.T + 1), weights / 8)  # scikit-fem's reference cell is [0, 1]^3
    basis = skfem.Basis(sk_mesh, skfem.ElementVector(getattr(skfem, skfem_element)()), quadrature=rule)
    k_ref = linear_elasticity(*lame_parameters(E, NU)).assemble(basis)

    @skfem.BilinearForm
    def mass(u, v, w):
        return RHO * dot(u, v)

    m_ref = mass.assemble(basis)
    ours = {tuple(np.round(p, 12)): i for i, p in enumerate(nodes)}
    locs = basis.doflocs.T
    node = np.array([ours[tuple(np.round(p, 12))] for p in locs])
    component = np.zeros(len(locs), dtype=int)
    for c in range(3):
        for dofs in (basis.nodal_dofs, basis.edge_dofs, basis.facet_dofs, basis.interior_dofs):
            if dofs.size:
                component[dofs[c]] = c
    perm = 3 * node + component
    assert abs(k[perm][:, perm] - k_ref).max() <= 1e-10 * abs(k_ref).max()
    assert abs(m[perm][:, perm] - m_ref).max() <= 1e-12 * abs(m_ref).max()


def test_thin_ring_against_the_closed_form_with_the_convergence_rates():
    """The free ring's in-plane n = 2 frequency (closed form 255.87 Hz; thin-ring theory holds to
    about (h/R)^2 / 10 here). Second-order hexahedra refined around the ring (one element across
    the 4 x 10 mm section: quadratic through it, membrane locking along it at long elements):
    48 -> 96 -> 192 elements converge at rate 3.8 (eigenvalue errors O(h^4)), the finest within
    4e-4 of the closed form. Trilinear hexahedra lock (shear) and converge at rate 2 under
    uniform refinement: 51 %, 15 %, 4 % high (measured; README and the reader's warning)."""
    exact = _ring_closed_form(2)
    assert exact == pytest.approx(255.869, rel=1e-5)
    for kind in ("hexahedron20", "hexahedron27"):
        f = [_in_plane_n2(kind, n, 1, 1) for n in (48, 96, 192)]
        rate = math.log2((f[0] - f[1]) / (f[1] - f[2]))
        assert 3.5 < rate < 4.5, (kind, f, rate)
        assert abs(f[2] / exact - 1) < 5e-4, (kind, f)
    f = [_in_plane_n2("hexahedron", 96 * 2 ** k, 2 ** k, 2 ** k) for k in range(3)]
    errors = [x / exact - 1 for x in f]
    rates = [math.log2(errors[i] / errors[i + 1]) for i in range(2)]
    assert errors[0] > errors[1] > errors[2] > 0.02, errors
    assert 1.6 < rates[0] < rates[1] < 2.2, (errors, rates)


@pytest.mark.parametrize("kind,suffixes", [("hexahedron", (".inp", ".bdf", ".vtu", ".msh")),
                                           ("hexahedron20", (".inp", ".bdf", ".vtu", ".msh")),
                                           ("hexahedron27", (".vtu", ".msh"))])
def test_hexahedral_files_read_back(tmp_path, kind, suffixes):
    """A hexahedral ring written in each format meshio writes it in, read back: the same
    elements (Nastran's 11 digits: 5e-12 m), groups and modes (1e-9)."""
    mesh = ring_mesh(kind, 0.09, 0.11, 0.01, 12, 1, 2)
    reference = component_modes(mesh, STEEL, 12, clamp="bottom").frequencies_hz
    for suffix in suffixes:
        path = write_component_mesh(mesh, tmp_path / f"ring{suffix}")
        names = ({"friction_surface": "inner", "clamp": "bottom"} if suffix in (".inp", ".msh")
                 else {"friction_surface": "2", "clamp": "4"})  # property IDs / cell tags
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            back = read_component_mesh("ring", MeshSource(path, "m", None, names))
        assert (kind == "hexahedron") == any("first-order hexahedra" in str(w.message) for w in caught)
        assert back.elements.shape == mesh.elements.shape
        assert abs(back.nodes[back.elements] - mesh.nodes[mesh.elements]).max() < 5e-12
        for role, group in (("friction_surface", "inner"), ("clamp", "bottom")):
            ours = np.sort(mesh.nodes[mesh.surfaces[group]].reshape(-1, 3), axis=0)
            assert abs(np.sort(back.nodes[back.surfaces[role]].reshape(-1, 3), axis=0) - ours).max() < 5e-12
        back = type(back)("ring", back.nodes, back.elements, {"ring": back.regions["ring"]}, back.surfaces)
        f = component_modes(back, STEEL, 12, clamp="clamp").frequencies_hz
        np.testing.assert_allclose(f, reference, rtol=1e-9)


def test_inverted_and_mixed_hexahedra_are_refused(tmp_path):
    import meshio

    mesh = ring_mesh("hexahedron20", 0.09, 0.11, 0.01, 12, 1, 2)
    mirrored = mesh.elements[:, mesh.element.mirror()]
    path = tmp_path / "turned.vtu"
    meshio.write(str(path), meshio.Mesh(mesh.nodes, [("hexahedron20", mirrored)]))
    back = read_component_mesh("ring", MeshSource(path, "m", None, {}))  # all turned: the other convention
    assert np.all(jacobians(back.element, back.nodes[back.elements], back.element.stiffness_points[0]) > 0)
    mixed = mesh.elements.copy()
    mixed[:3] = mirrored[:3]
    meshio.write(str(tmp_path / "mixed.vtu"), meshio.Mesh(mesh.nodes, [("hexahedron20", mixed)]))
    with pytest.raises(ImportedMeshError, match="3 of 24 elements are inverted"):
        read_component_mesh("ring", MeshSource(tmp_path / "mixed.vtu", "m", None, {}))
    both = meshio.Mesh(mesh.nodes, [("hexahedron20", mesh.elements[1:]), ("hexahedron", mesh.elements[:1, :8])])
    meshio.write(str(tmp_path / "both.vtu"), both)  # types may mix (tests/test_wedges.py), orders not
    with pytest.raises(ImportedMeshError, match=r"mixes first- and second-order elements \(hexahedron, hexahedron20\)"):
        read_component_mesh("ring", MeshSource(tmp_path / "both.vtu", "m", None, {}))
    with pytest.raises(ImportedMeshError, match="27-node"):
        write_component_mesh(ring_mesh("hexahedron27", 0.09, 0.11, 0.01, 12, 1, 1), tmp_path / "ring.inp")


def test_subdivided_tetrahedra_keep_the_solid_and_its_groups():
    """A tetra10 ring (gmsh, 284 elements) as hexahedra: the same volume (hexahedron27 to
    round-off: it reproduces the P2 map's volume), three quadrilaterals per triangle of each
    group, and the first six flexible modes near the tetrahedra's: the subdivided second-order
    mesh is finer, 0.7-1.8 % lower (measured; 0.8-1.7 % at 390 elements), the trilinear one
    8-11 % higher (locking)."""
    from brakefe.fe.builders import build_ring_mesh

    tet = build_ring_mesh(0.09, 0.11, 0.02, 0.03)
    materials = {g: isotropic(E, NU, RHO) for g in tet.regions}
    _, m = assemble(tet, materials)
    one = np.zeros(m.shape[0])
    one[0::3] = 1.0
    volume = one @ (m @ one) / RHO
    f_tet = component_modes(tet, materials, 12).frequencies_hz[6:]
    for kind in HEXES:
        hexes = subdivide(tet, kind)
        assert set(hexes.surfaces) == set(tet.surfaces) and set(hexes.regions) == set(tet.regions)
        for group, faces in tet.surfaces.items():
            assert len(hexes.surfaces[group]) == 3 * len(faces)
        _, m = assemble(hexes, materials)
        one = np.zeros(m.shape[0])
        one[0::3] = 1.0
        assert one @ (m @ one) / RHO == pytest.approx(volume, rel=1e-12 if kind == "hexahedron27" else 1e-3)
        if kind == "hexahedron27":  # its modes: as hexahedron20's, at twice the cost
            continue
        ratio = component_modes(hexes, materials, 12).frequencies_hz[6:] / f_tet[:6]
        assert np.all((ratio > 1.05) & (ratio < 1.15) if kind == "hexahedron" else (ratio > 0.975) & (ratio < 1)), ratio


@pytest.mark.parametrize("kind", HEXES)
def test_contact_rows_on_quadrilateral_faces(kind):
    """Points on the ring's inner cylinder located on its quadrilateral faces: a field linear in
    x, y and quadratic in z interpolated exactly (quadratic faces) or to the trilinear error."""
    mesh = ring_mesh(kind, 0.09, 0.11, 0.02, 24, 1, 2)
    rng = np.random.default_rng(5)
    theta, z = rng.uniform(0, 2 * np.pi, 200), rng.uniform(0.001, 0.019, 200)
    radius = 0.09
    points = np.column_stack([radius * np.cos(theta), radius * np.sin(theta), z])
    t = surface_interpolation(mesh, "inner", points, tol=1e-6)

    def field(x):
        return np.column_stack([1e-3 * x[:, 0] + 2e-3 * x[:, 1], 3e-3 * x[:, 2] ** 2, -1e-3 * x[:, 0] + x[:, 2]])

    got = (t @ field(mesh.nodes).ravel()).reshape(-1, 3)
    # the facets sag from the cylinder (quadratic arcs: ~1e-7 m here; chords for hexahedron)
    sag = radius * (1 - math.cos(math.pi / 24)) if kind == "hexahedron" else 2e-7
    assert abs(got - field(points)).max() < 2 * sag


def test_brakefe_mesh_writes_the_built_shoe_as_hexahedra(tmp_path, capsys):
    """``brakefe mesh --element hexahedron20 --out shoe.vtu``: the coarse shoe's tetrahedra
    subdivided, read back as a shoe of hexahedron20 with its three roles and the analytic
    volumes of its steel and lining (the subdivision keeps the P2 solid: 1e-3)."""
    from brakefe.cli import main
    from brakefe.fe.components import component
    from brakefe.params import Case, with_overrides

    args = ["--set", "mesh.shoe_size=0.02"]
    assert main(["mesh", "--component", "shoe", *args, "--element", "hexahedron20",
                 "--out", str(tmp_path / "shoe.vtu")]) == 0
    assert "hexahedron20 elements" in capsys.readouterr().out
    back = read_component_mesh("shoe", MeshSource(tmp_path / "shoe.vtu", "m", {"steel": "1", "lining": "2"},
                                                  {"friction_surface": "3"}))  # volume groups, then surfaces
    assert back.element.name == "hexahedron20" and len(back.surfaces["friction_surface"]) > 0
    exact = component("shoe").volumes(with_overrides(Case(), args[1:]))
    for group, volume in exact.items():
        _, m = assemble(type(back)("shoe", back.nodes, back.elements, {group: back.regions[group]}),
                        {group: isotropic(E, NU, 1.0)})
        one = np.zeros(m.shape[0])
        one[0::3] = 1.0
        assert one @ (m @ one) == pytest.approx(volume, rel=1e-3), group
