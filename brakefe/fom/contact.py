"""The virtual contact mesh on the lining/drum interfaces and interpolation of FE fields at it.

Each shoe's interface (arc ``gamma_lin`` x width ``w_lin`` on the cylinder ``r = r_d``) is divided
into ``n_theta x n_z`` two-dimensional contact elements, independent of both FE meshes (paper,
section 2, Fig. 4). A lining spring sits at each element centroid.

Points are located on the triangle6 facets of a component's ``friction_surface`` group by
:func:`brakefe.fe.surface.surface_interpolation` (re-exported here). Every point must be found.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from brakefe.fe.surface import ContactError, cylindrical_rows, surface_interpolation
from brakefe.params import Case

__all__ = [
    "phase_correlation",
    "ContactError",
    "ContactGrid",
    "contact_grid",
    "surface_interpolation",
    "cylindrical_rows",
]


@dataclass(frozen=True, eq=False)
class ContactGrid:
    """Contact elements of all shoes, in the drum frame (z along the drum axis).

    Attributes
    ----------
    shoe
        Index of the shoe of each element, shape (M,).
    theta
        Centroid angle [rad] in the drum frame, shape (M,).
    z
        Centroid axial position [m] in the drum frame, shape (M,).
    local_theta, local_z
        The same centroids in the shoe frame (shoe centred on +x, mid-plane z = 0).
    radius
        Interface radius r_d [m].
    area
        Element areas A_n [m^2], shape (M,).
    modulus
        Lining radial modulus E_lin per element [Pa] (zero = a segmentation slot).
    thickness
        Lining thickness h_lin per element [m].
    """

    shoe: np.ndarray
    theta: np.ndarray
    z: np.ndarray
    local_theta: np.ndarray
    local_z: np.ndarray
    radius: float
    area: np.ndarray
    modulus: np.ndarray
    thickness: np.ndarray

    @property
    def n_elements(self) -> int:
        """Number of contact elements M (all shoes)."""
        return int(self.shoe.size)

    @property
    def stiffness(self) -> np.ndarray:
        """Spring stiffness k_n = E_lin A_n / h_lin [N/m] (Eq. 2), shape (M,)."""
        return self.modulus * self.area / self.thickness

    @property
    def normal(self) -> np.ndarray:
        """Outward radial unit vectors e_r at the centroids (drum frame), shape (M, 3)."""
        return np.column_stack([np.cos(self.theta), np.sin(self.theta), np.zeros_like(self.theta)])

    @property
    def slip(self) -> np.ndarray:
        """Tangential unit vectors e_theta at the centroids (drum frame), shape (M, 3)."""
        return np.column_stack([-np.sin(self.theta), np.cos(self.theta), np.zeros_like(self.theta)])

    def centroids(self) -> np.ndarray:
        """Centroids in the drum frame [m], shape (M, 3)."""
        return np.column_stack(
            [self.radius * np.cos(self.theta), self.radius * np.sin(self.theta), self.z]
        )

    def local_points(self) -> np.ndarray:
        """Centroids in the shoe frame [m], shape (M, 3)."""
        return np.column_stack(
            [self.radius * np.cos(self.local_theta), self.radius * np.sin(self.local_theta),
             self.local_z]
        )


def contact_grid(case: Case) -> ContactGrid:
    """The uniform contact grid of ``case`` (uniform E_lin and h_lin from the lining)."""
    r = case.drum.inner_radius
    arc = np.radians(case.lining.arc_deg)
    nt, nz = case.contact.n_theta, case.contact.n_z
    dt, dz = arc / nt, case.lining.width / nz
    t_local = -arc / 2 + dt * (np.arange(nt) + 0.5)
    z_local = -case.lining.width / 2 + dz * (np.arange(nz) + 0.5)
    tt, zz = np.meshgrid(t_local, z_local, indexing="ij")
    z_mid = case.drum.ring_width / 2 + case.placement.axial_offset
    shoes, theta, z, lt, lz = [], [], [], [], []
    for i, angle in enumerate(case.placement.shoe_angles_deg):
        shoes.append(np.full(tt.size, i))
        theta.append(np.radians(angle) + tt.ravel())
        z.append(z_mid + zz.ravel())
        lt.append(tt.ravel())
        lz.append(zz.ravel())
    m = sum(len(s) for s in shoes)
    return ContactGrid(
        shoe=np.concatenate(shoes),
        theta=np.concatenate(theta),
        z=np.concatenate(z),
        local_theta=np.concatenate(lt),
        local_z=np.concatenate(lz),
        radius=r,
        area=np.full(m, r * dt * dz),
        modulus=np.full(m, case.lining_material.youngs_modulus_r),
        thickness=np.full(m, case.lining.thickness),
    )


def phase_correlation(drum_radial, shoe_radial, shoe_of: np.ndarray, vectors: np.ndarray,
                      threshold: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    """Shoe phase of each column of ``vectors``: do the two shoes, and the drum wall under them,
    move radially in phase (+1) or in anti-phase (-1)?

    Parameters
    ----------
    drum_radial, shoe_radial
        Radial displacement of the drum surface and of the lining face at the contact centroids
        per coordinate, (M, N) dense or sparse (outward positive).
    shoe_of
        Shoe index of each centroid, shape (M,); every shoe has the same centroids in its frame.
    vectors
        Coordinate vectors (N, n), real or complex.
    threshold
        |correlation| below which a mode is "mixed" (0), e.g. when the shoes do not move.

    Returns
    -------
    phase (n,) in {+1, -1, 0} and the correlation (n,) of the two shoes' fields.

    Raises
    ------
    ValueError
        Unless there are exactly two shoes.
    """
    shoes = np.unique(shoe_of)
    if shoes.size != 2:
        raise ValueError(f"shoe phases are defined for two shoes, not {shoes.size}")
    vectors = np.asarray(vectors)
    if np.iscomplexobj(vectors) and not np.any(vectors.imag):
        vectors = vectors.real  # real modes stored as complex: a real product, no complex copies
    a, b = (np.vstack([drum_radial[shoe_of == s] @ vectors, shoe_radial[shoe_of == s] @ vectors])
            for s in shoes)
    num = np.real(np.sum(a * np.conj(b), axis=0))
    den = np.linalg.norm(a, axis=0) * np.linalg.norm(b, axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = np.where(den > 1e-12 * max(den.max(), 1e-300), num / den, 0.0)
    return np.where(corr > threshold, 1, np.where(corr < -threshold, -1, 0)), corr
