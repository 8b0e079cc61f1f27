"""Smooth load patterns on a lining/drum interface, for residual-flexibility vectors.

The modes of a component, computed free of the lining springs, cannot represent how the stiff
lining layer deforms the surface under the contact: a truncated free-interface basis is too stiff
there (the reduced static frequencies converged only as 28 / 19 / 7.4 % errors with 24 / 48 / 96
modes against the full-order model). The classical remedy is to add the static responses to the
interface loads (residual flexibility, or "modal-truncation augmentation").

The loads here are tractions on each shoe's interface footprint (arc ``gamma_lin`` x width
``w_lin`` on r = r_d), radial and tangential, with the shape P_m(xi) P_n(eta) of Legendre
polynomials in the footprint coordinates xi = 2 theta_local / gamma_lin, eta = 2 z_local / w_lin,
for m < ``residual_theta_order`` and n < ``residual_z_order``. They are integrated by tensor
Gauss-Legendre points (2 order + 4 per direction) through the P2 trace of the mesh, so they do not
depend on the virtual contact grid. The drum sees the loads of every footprint; for two shoes half
a turn apart they are grouped into even (F_1 + F_2) and odd (F_1 - F_2) loads, the two classes of
the half-turn symmetry.
"""

from __future__ import annotations

import numpy as np
from numpy.polynomial import legendre

from brakefe.fe.component_mesh import ComponentMesh
from brakefe.fe.friction_geometry import Lining, friction_geometry
from brakefe.fe.surface import cylindrical_rows, surface_interpolation
from brakefe.params import Case

__all__ = ["interface_loads", "footprint_patterns"]


def footprint_patterns(case: Case, lining: Lining,
                       radius: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Quadrature points and pattern weights on the footprint of ``lining`` on the cylinder of
    ``radius`` [m], about its centre.

    Returns
    -------
    theta, z
        Angle [rad] and axial position [m] of the points from the footprint's centre, shape (P,).
    weights
        Pattern values times quadrature weight times area [m^2], shape (P, n_patterns).
    """
    m_t, m_z = case.modal.residual_theta_order, case.modal.residual_z_order
    arc, width = lining.arc, lining.width
    xt, wt = legendre.leggauss(2 * m_t + 4)
    xz, wz = legendre.leggauss(2 * m_z + 4)
    tt, zz = np.meshgrid(xt, xz, indexing="ij")
    area = np.outer(wt, wz).ravel() * (radius * arc / 2) * (width / 2)
    pt = legendre.legvander(tt.ravel(), m_t - 1)  # (P, m_t)
    pz = legendre.legvander(zz.ravel(), m_z - 1)
    weights = (pt[:, :, None] * pz[:, None, :]).reshape(tt.size, -1) * area[:, None]
    return tt.ravel() * arc / 2, zz.ravel() * width / 2, weights


def _footprint_loads(mesh: ComponentMesh, theta: np.ndarray, z: np.ndarray, radius: float,
                     weights: np.ndarray) -> np.ndarray:
    points = np.column_stack([radius * np.cos(theta), radius * np.sin(theta), z])
    dr, dt, _ = cylindrical_rows(surface_interpolation(mesh, "friction_surface", points), theta)
    return np.hstack([(dr.T @ weights), (dt.T @ weights)])


def interface_loads(case: Case, component: str, mesh: ComponentMesh) -> list[np.ndarray]:
    """Groups of interface load matrices (3 n_nodes x n) for ``component`` (empty if the case
    asks for no residual vectors): radial and tangential patterns on each lining footprint of
    its description (:attr:`brakefe.fe.components.Component.footprints`). One footprint (a shoe
    in its own frame) or several: one group; two alike half a turn apart (the drum under two
    shoes): two groups, even and odd.
    """
    from brakefe.fe.components import component as describe

    if case.modal.residual_theta_order == 0 or case.modal.residual_z_order == 0:
        return []
    g = friction_geometry(case)
    places = describe(component).footprints(case, g)
    each = []
    for lining in places:
        theta, z, weights = footprint_patterns(case, lining, g.radius)
        each.append(_footprint_loads(mesh, lining.angle + theta, lining.offset + z, g.radius, weights))
    if (len(places) == 2 and np.isclose(np.mod(places[1].angle - places[0].angle, 2 * np.pi), np.pi)
            and places[0].at_origin() == places[1].at_origin()):
        return [each[0] + each[1], each[0] - each[1]]
    return [np.hstack(each)]
