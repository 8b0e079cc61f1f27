"""3-D linear elasticity: constitutive matrices, stiffness K and consistent mass M.

The element kernel is vectorised numpy over blocks of elements of any of brakefe's solid
elements (:mod:`brakefe.fe.elements`: tetra10, hexahedron, hexahedron20, hexahedron27) with
their quadrature rules; it reproduces scikit-fem's generic assembly of the same elements and
rules to round-off (``tests/test_elasticity.py``, ``tests/test_hexahedra.py``). tetra10's
stiffness rule is 4 points (degree 2, the rule of CalculiX's C3D10), its mass rule 14 points
(degree 5), both exact for straight-edged elements.

DOFs are node-major, ``dof = 3 * node + component`` (x, y, z), in the node numbering of
:class:`~brakefe.fe.mesh.ComponentMesh`. Voigt order is (xx, yy, zz, yz, xz, xy) with engineering
shear strains.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np
import scipy.sparse as sp

from brakefe.fe.component_mesh import ComponentMesh
from brakefe.fe.elements import simplex_rule
from brakefe.params import LiningMaterial, Material

__all__ = [
    "Constitutive",
    "isotropic",
    "cylindrical_orthotropic",
    "constitutive_for",
    "assemble",
]

#: Element x quadrature point x element DOF products per vectorised block (4000 tetra10 with
#: their 14 mass points: bounds the working memory to ~100 MB).
_BLOCK = 4000 * 14 * 30


@dataclass(frozen=True)
class Constitutive:
    """A material for the kernel: density and Voigt stiffness.

    Attributes
    ----------
    density
        Mass density [kg/m^3].
    stiffness
        6x6 Voigt stiffness [Pa], in the global frame if ``cylindrical`` is False, else in the
        local cylindrical frame (r, theta, z) about the z axis, rotated at every quadrature point.
    cylindrical
        Whether ``stiffness`` is given in the cylindrical frame.
    """

    density: float
    stiffness: np.ndarray
    cylindrical: bool = False


def isotropic(youngs_modulus: float, poisson_ratio: float, density: float) -> Constitutive:
    """Isotropic material from E [Pa], nu [-], rho [kg/m^3]."""
    e, nu = youngs_modulus, poisson_ratio
    lam = e * nu / ((1 + nu) * (1 - 2 * nu))
    mu = e / (2 * (1 + nu))
    d = np.zeros((6, 6))
    d[:3, :3] = lam
    d[np.arange(3), np.arange(3)] += 2 * mu
    d[np.arange(3, 6), np.arange(3, 6)] = mu
    return Constitutive(density, d)


def cylindrical_orthotropic(m: LiningMaterial) -> Constitutive:
    """Orthotropic material with axes (r, theta, z) of the drum's cylindrical frame."""
    er, et, ez = m.youngs_modulus_r, m.youngs_modulus_theta, m.youngs_modulus_z
    nrt, nrz, ntz = m.poisson_ratio_rtheta, m.poisson_ratio_rz, m.poisson_ratio_thetaz
    s = np.zeros((6, 6))
    s[0, 0], s[1, 1], s[2, 2] = 1 / er, 1 / et, 1 / ez
    s[0, 1] = s[1, 0] = -nrt / er
    s[0, 2] = s[2, 0] = -nrz / er
    s[1, 2] = s[2, 1] = -ntz / et
    # Voigt (rr, tt, zz, tz, rz, rt)
    s[3, 3], s[4, 4], s[5, 5] = 1 / m.shear_modulus_thetaz, 1 / m.shear_modulus_rz, 1 / m.shear_modulus_rtheta
    return Constitutive(m.density, np.linalg.inv(s), cylindrical=True)


def constitutive_for(material: Material | LiningMaterial) -> Constitutive:
    """The kernel material of a case material section."""
    if isinstance(material, LiningMaterial):
        if material.model == "isotropic":
            return isotropic(material.youngs_modulus_r, material.poisson_ratio_thetaz, material.density)
        return cylindrical_orthotropic(material)
    return isotropic(material.youngs_modulus, material.poisson_ratio, material.density)


def _strain_rotation(theta: np.ndarray) -> np.ndarray:
    """Voigt strain transformation global -> cylindrical for rotations by ``theta`` about z.

    Returns T with shape theta.shape + (6, 6) such that eps_cyl = T @ eps_global (engineering
    shears); the stiffness rotates back as D_global = T^T D_cyl T.
    """
    c, s = np.cos(theta), np.sin(theta)
    t = np.zeros(theta.shape + (6, 6))
    t[..., 0, 0], t[..., 0, 1], t[..., 0, 5] = c * c, s * s, c * s
    t[..., 1, 0], t[..., 1, 1], t[..., 1, 5] = s * s, c * c, -c * s
    t[..., 2, 2] = 1
    t[..., 3, 3], t[..., 3, 4] = c, -s
    t[..., 4, 3], t[..., 4, 4] = s, c
    t[..., 5, 0], t[..., 5, 1], t[..., 5, 5] = -2 * c * s, 2 * c * s, c * c - s * s
    return t


def _geometry(xe: np.ndarray, dn: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Jacobian determinants (e, q) and physical shape-function gradients (e, q, n, 3)."""
    jac = np.einsum("eni,qnj->eqij", xe, dn)
    det = np.linalg.det(jac)
    if np.any(det <= 0):
        bad = int(np.argwhere(det <= 0)[0, 0])
        raise ValueError(f"element with non-positive Jacobian ({det.min():.3e}) in block, index {bad}")
    grad = np.einsum("qnj,eqji->eqni", dn, np.linalg.inv(jac))
    return det, grad


def _stiffness_block(xe: np.ndarray, mat: Constitutive, dn: np.ndarray, w: np.ndarray,
                     xq_n: np.ndarray) -> np.ndarray:
    det, g = _geometry(xe, dn)
    ne, nq = det.shape
    nd = 3 * xe.shape[1]
    b = np.zeros((ne, nq, 6, nd))
    gx, gy, gz = g[..., 0], g[..., 1], g[..., 2]
    b[:, :, 0, 0::3], b[:, :, 1, 1::3], b[:, :, 2, 2::3] = gx, gy, gz
    b[:, :, 3, 1::3], b[:, :, 3, 2::3] = gz, gy
    b[:, :, 4, 0::3], b[:, :, 4, 2::3] = gz, gx
    b[:, :, 5, 0::3], b[:, :, 5, 1::3] = gy, gx
    if mat.cylindrical:
        xq = np.einsum("qn,eni->eqi", xq_n, xe)
        t = _strain_rotation(np.arctan2(xq[..., 1], xq[..., 0]))
        d = np.swapaxes(t, -1, -2) @ mat.stiffness @ t
    else:
        d = mat.stiffness
    # sum_q w_q det_q B_q^T D_q B_q as one batched matmul over (q, Voigt) (5x faster than einsum)
    db = (d @ b).reshape(ne, nq * 6, nd)
    bw = (b * (det * w)[..., None, None]).reshape(ne, nq * 6, nd)
    return np.swapaxes(bw, 1, 2) @ db


def _mass_block(xe: np.ndarray, density: float, n: np.ndarray, dn: np.ndarray,
                w: np.ndarray) -> np.ndarray:
    det, _ = _geometry(xe, dn)
    m = np.swapaxes((density * det * w)[:, :, None] * n, 1, 2) @ n
    nd = 3 * xe.shape[1]
    out = np.zeros((len(xe), nd, nd))
    for i in range(3):
        out[:, i::3, i::3] = m
    return out


def assemble(
    mesh: ComponentMesh, materials: Mapping[str, Constitutive], mass_order: int = 5
) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """Assemble the stiffness K [N/m] and consistent mass M [kg] of ``mesh``.

    Parameters
    ----------
    mesh
        Mesh whose volume groups are keys of ``materials``.
    materials
        Volume group name -> material.
    mass_order
        tetra10 only: polynomial degree of the mass quadrature, 5 (14 points, the default: exact
        for straight-edged P2) or 2 (4 points, CalculiX's C3D10 rule, for like-for-like
        comparisons). The hexahedra's rules are their elements' (:mod:`brakefe.fe.elements`).

    Returns
    -------
    K, M
        Symmetric sparse matrices of size 3 * n_nodes.
    """
    missing = set(mesh.regions) - set(materials)
    if missing:
        raise ValueError(f"{mesh.name}: no material for volume group(s) {sorted(missing)}")
    kind = mesh.element
    xk, wk = kind.stiffness_points
    xm, wm = kind.mass_points if kind.name != "tetra10" or mass_order == 5 else simplex_rule(mass_order)
    nk, dnk = kind.shape(xk)
    nm, dnm = kind.shape(xm)
    ndof = 3 * mesh.n_nodes
    nd = 3 * kind.n_nodes
    block = max(16, _BLOCK // (max(len(wk), len(wm)) * nd))
    rows, cols, vals = [], [], []
    local = np.arange(3)
    for name, ids in mesh.regions.items():
        mat = materials[name]
        for start in range(0, len(ids), block):
            conn = mesh.elements[ids[start:start + block]]
            xe = mesh.nodes[conn]
            dofs = (3 * conn[:, :, None] + local).reshape(len(conn), nd)
            ke = _stiffness_block(xe, mat, dnk, wk, nk)
            # exactly symmetric element matrices make exactly symmetric K and M
            ke = 0.5 * (ke + np.swapaxes(ke, 1, 2))
            # K and M share their sparsity: assemble them as one complex matrix K + iM
            vals.append((ke + 1j * _mass_block(xe, mat.density, nm, dnm, wm)).ravel())
            rows.append(np.repeat(dofs, nd, axis=1).ravel())
            cols.append(np.tile(dofs, (1, nd)).ravel())
    both = sp.csr_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(ndof, ndof)
    )
    k = sp.csr_matrix((both.data.real.copy(), both.indices, both.indptr), shape=both.shape)
    m = sp.csr_matrix((both.data.imag.copy(), both.indices, both.indptr), shape=both.shape)
    return k, m
