"""The vectorised elasticity kernel against scikit-fem's generic assembly, and the cylindrical
orthotropic rotation against tensor algebra."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import coarse_mesh

from brakefe.fe.skfem_adapter import to_skfem

from brakefe.fe.elasticity import (
    _strain_rotation,
    assemble,
    constitutive_for,
    cylindrical_orthotropic,
    isotropic,
)
from brakefe.fe.elements import element
from brakefe.params import LiningMaterial


def _skfem_matrices(mesh_sk, e, nu, rho):
    from skfem import Basis, BilinearForm, ElementTetP2, ElementVector
    from skfem.helpers import dot
    from skfem.models.elasticity import lame_parameters, linear_elasticity

    basis_k = Basis(mesh_sk, ElementVector(ElementTetP2()), intorder=2)
    basis_m = Basis(mesh_sk, ElementVector(ElementTetP2()), intorder=5)
    k = linear_elasticity(*lame_parameters(e, nu)).assemble(basis_k)

    @BilinearForm
    def mass(u, v, w):
        return rho * dot(u, v)

    return k, mass.assemble(basis_m), basis_k


def test_kernel_reproduces_skfem_assembly():
    mesh = coarse_mesh("shoe")
    sk = to_skfem(mesh)
    e, nu, rho = 2.1e11, 0.29, 7860.0
    mat = isotropic(e, nu, rho)
    k, m = assemble(mesh, {"steel": mat, "lining": mat})
    k_ref, m_ref, basis = _skfem_matrices(sk, e, nu, rho)
    # map skfem DOFs to ours: skfem's P2 nodal DOFs sit at doflocs; ours at mesh.nodes
    locs = basis.doflocs.T  # (ndof, 3), component-major per node
    ours = {tuple(np.round(p, 12)): i for i, p in enumerate(mesh.nodes)}
    node = np.array([ours[tuple(np.round(p, 12))] for p in locs])
    comp = np.zeros(len(locs), dtype=int)
    for c in range(3):
        comp[basis.nodal_dofs[c]] = c
        comp[basis.edge_dofs[c]] = c
    perm = 3 * node + comp
    k_ours = k[perm][:, perm]
    m_ours = m[perm][:, perm]
    assert abs(k_ours - k_ref).max() <= 1e-10 * abs(k_ref).max()
    assert abs(m_ours - m_ref).max() <= 1e-12 * abs(m_ref).max()


def test_shape_functions_partition_of_unity_and_nodal():
    ref = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
    edges = [(0, 1), (1, 2), (0, 2), (0, 3), (2, 3), (1, 3)]
    nodes = np.vstack([ref, [(ref[i] + ref[j]) / 2 for i, j in edges]])
    n, dn = element("tetra10").shape(nodes)
    np.testing.assert_allclose(n, np.eye(10), atol=1e-14)
    x = np.random.default_rng(0).random((7, 3)) / 3
    n, dn = element("tetra10").shape(x)
    np.testing.assert_allclose(n.sum(1), 1, atol=1e-14)
    np.testing.assert_allclose(dn.sum(1), 0, atol=1e-13)


def test_strain_rotation_equals_tensor_rotation():
    rng = np.random.default_rng(1)
    theta = rng.uniform(-np.pi, np.pi, 5)
    for t, th in zip(_strain_rotation(theta), theta):
        eps = rng.normal(size=(3, 3))
        eps = eps + eps.T
        c, s = np.cos(th), np.sin(th)
        q = np.array([[c, s, 0], [-s, c, 0], [0, 0, 1]])  # rows e_r, e_theta, e_z
        local = q @ eps @ q.T

        def voigt(a):
            return np.array([a[0, 0], a[1, 1], a[2, 2], 2 * a[1, 2], 2 * a[0, 2], 2 * a[0, 1]])

        np.testing.assert_allclose(t @ voigt(eps), voigt(local), atol=1e-13)


def test_orthotropic_with_isotropic_constants_equals_isotropic():
    e, nu = 3e9, 0.25
    g = e / (2 * (1 + nu))
    ortho = LiningMaterial(
        youngs_modulus_r=e, youngs_modulus_theta=e, youngs_modulus_z=e, shear_modulus_rtheta=g,
        shear_modulus_rz=g, shear_modulus_thetaz=g, poisson_ratio_rtheta=nu,
        poisson_ratio_rz=nu, poisson_ratio_thetaz=nu,
    )
    np.testing.assert_allclose(
        cylindrical_orthotropic(ortho).stiffness, isotropic(e, nu, 1.0).stiffness, rtol=1e-12
    )
    mesh = coarse_mesh("shoe")
    steel = isotropic(2.1e11, 0.29, 7860.0)
    k1, _ = assemble(mesh, {"steel": steel, "lining": constitutive_for(ortho)})
    k2, _ = assemble(mesh, {"steel": steel, "lining": isotropic(e, nu, 1650.0)})
    assert abs(k1 - k2).max() <= 1e-12 * abs(k2).max()


def test_radial_modulus_acts_radially():
    """A uniform radial strain of the lining only feels E_r (with nu_rt = nu_rz = 0 and a
    stiff-in-plane pad): energy density 1/2 E_r eps^2 for eps_rr = eps, everywhere on the arc."""
    mat = cylindrical_orthotropic(
        LiningMaterial(poisson_ratio_rtheta=0.0, poisson_ratio_rz=0.0)
    )
    rng = np.random.default_rng(2)
    for th in rng.uniform(0, 2 * np.pi, 4):
        t = _strain_rotation(np.array(th))
        er = np.array([np.cos(th), np.sin(th), 0.0])
        eps = 1e-3 * np.outer(er, er)
        v = np.array([eps[0, 0], eps[1, 1], eps[2, 2], 2 * eps[1, 2], 2 * eps[0, 2], 2 * eps[0, 1]])
        d_global = t.T @ mat.stiffness @ t
        assert 0.5 * v @ d_global @ v == pytest.approx(0.5 * 2.1e8 * 1e-6, rel=1e-12)


def test_materials_must_cover_every_region():
    mesh = coarse_mesh("shoe")
    with pytest.raises(ValueError, match="no material for volume group"):
        assemble(mesh, {"steel": isotropic(2e11, 0.3, 7800.0)})
