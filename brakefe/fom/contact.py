"""The virtual contact mesh on the friction interfaces and interpolation of FE fields at it.

Each interface's surface (for a drum lining: arc ``gamma_lin`` x width ``w_lin`` on the cylinder
``r = r_d``) is divided into ``n_theta x n_z`` two-dimensional contact elements, independent of
both FE meshes (paper, section 2, Fig. 4). A lining spring sits at each element centroid.

Points are located on the triangle6 facets of a component's ``friction_surface`` group by
:func:`brakefe.fe.surface.surface_interpolation` (re-exported here). Every point must be found.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from brakefe.fe.surface import ContactError, cylindrical_rows, surface_interpolation
from brakefe.fom.assembly import Assembly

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
    """Contact elements of all interfaces, in the brake frame (z along the brake axis).

    Attributes
    ----------
    interface
        Index of the interface (:attr:`Assembly.interfaces <brakefe.fom.assembly.Assembly>`) of
        each element, shape (M,).
    theta
        Centroid angle [rad] in the brake frame, shape (M,).
    z
        Centroid axial position [m] in the brake frame, shape (M,).
    local_theta, local_z
        The same centroids in the frame of the interface's stator (the part carrying the lining).
    radius
        Interface radius [m].
    area
        Element areas A_n [m^2], shape (M,).
    modulus
        Lining modulus across the interface E_lin per element [Pa] (zero = a segmentation slot).
    thickness
        Lining thickness h_lin per element [m].
    """

    interface: np.ndarray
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
        """Number of contact elements M (all interfaces)."""
        return int(self.interface.size)

    @property
    def stiffness(self) -> np.ndarray:
        """Spring stiffness k_n = E_lin A_n / h_lin [N/m] (Eq. 2), shape (M,)."""
        return self.modulus * self.area / self.thickness

    @property
    def normal(self) -> np.ndarray:
        """Outward radial unit vectors e_r at the centroids (brake frame), shape (M, 3)."""
        return np.column_stack([np.cos(self.theta), np.sin(self.theta), np.zeros_like(self.theta)])

    @property
    def slip(self) -> np.ndarray:
        """Tangential unit vectors e_theta at the centroids (brake frame), shape (M, 3)."""
        return np.column_stack([-np.sin(self.theta), np.cos(self.theta), np.zeros_like(self.theta)])

    def centroids(self) -> np.ndarray:
        """Centroids in the brake frame [m], shape (M, 3)."""
        return np.column_stack(
            [self.radius * np.cos(self.theta), self.radius * np.sin(self.theta), self.z]
        )

    def local_points(self) -> np.ndarray:
        """Centroids in their stator's frame [m], shape (M, 3)."""
        return np.column_stack(
            [self.radius * np.cos(self.local_theta), self.radius * np.sin(self.local_theta),
             self.local_z]
        )


def contact_grid(assembly: Assembly) -> ContactGrid:
    """The contact grid of every interface of ``assembly`` (its lining's modulus, times its
    modulus map, and thickness on every element; no element where a chamfer or a slot takes
    the lining out of contact: :meth:`~brakefe.fom.assembly.CylinderPatch.elements`), interface
    by interface.

    Raises
    ------
    ValueError
        When the interfaces do not lie on one cylinder.
    """
    radii = {i.surface.radius for i in assembly.interfaces}
    if len(radii) != 1:
        raise ValueError(f"contact interfaces on radii {sorted(radii)}: one cylinder is supported")
    index, theta, z, lt, lz, area, modulus, thickness = ([] for _ in range(8))
    for n, face in enumerate(assembly.interfaces):
        stator = assembly.part(face.stator)
        t, zz, a, factor = face.surface.elements()
        index.append(np.full(t.size, n))
        theta.append(stator.angle + t)
        z.append(stator.offset + zz)
        lt.append(t)
        lz.append(zz)
        area.append(a)
        modulus.append(face.modulus * factor)
        thickness.append(np.full(t.size, face.thickness))
    return ContactGrid(*(np.concatenate(x) for x in (index, theta, z, lt, lz)), radius=radii.pop(),
                       area=np.concatenate(area), modulus=np.concatenate(modulus),
                       thickness=np.concatenate(thickness))


def phase_correlation(rotor_radial, stator_radial, interface_of: np.ndarray, vectors: np.ndarray,
                      threshold: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    """Phase of each column of ``vectors`` between two interfaces: do the two stators (the shoes),
    and the rotor under them, move across the interface in phase (+1) or in anti-phase (-1)?

    Parameters
    ----------
    rotor_radial, stator_radial
        Displacement of the rotor surface and of the lining face across the interface (outward
        positive) at the contact centroids per coordinate, (M, N) dense or sparse.
    interface_of
        Interface index of each centroid, shape (M,); both interfaces have the same centroids in
        their stators' frames.
    vectors
        Coordinate vectors (N, n), real or complex.
    threshold
        |correlation| below which a mode is "mixed" (0), e.g. when the stators do not move.

    Returns
    -------
    phase (n,) in {+1, -1, 0} and the correlation (n,) of the two interfaces' fields.

    Raises
    ------
    ValueError
        Unless there are exactly two interfaces.
    """
    faces = np.unique(interface_of)
    if faces.size != 2:
        raise ValueError(f"phases are defined between two friction interfaces, not {faces.size}")
    vectors = np.asarray(vectors)
    if np.iscomplexobj(vectors) and not np.any(vectors.imag):
        vectors = vectors.real  # real modes stored as complex: a real product, no complex copies
    a, b = (np.vstack([rotor_radial[interface_of == f] @ vectors, stator_radial[interface_of == f] @ vectors])
            for f in faces)
    num = np.real(np.sum(a * np.conj(b), axis=0))
    den = np.linalg.norm(a, axis=0) * np.linalg.norm(b, axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = np.where(den > 1e-12 * max(den.max(), 1e-300), num / den, 0.0)
    return np.where(corr > threshold, 1, np.where(corr < -threshold, -1, 0)), corr
