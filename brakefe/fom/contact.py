"""The virtual contact mesh on the friction interfaces and interpolation of FE fields at it.

Each interface's surface (for a drum lining: arc ``gamma_lin`` x width ``w_lin`` on the cylinder
``r = r_d``, divided into ``n_theta x n_z``; for a disc pad: its friction face, an annulus sector,
divided into ``n_theta x n_r``) is divided into two-dimensional contact elements, independent of
both FE meshes (paper, section 2, Fig. 4). A lining spring sits at each element centroid.

Points are located on the facets of a component's friction surface group by
:func:`brakefe.fe.surface.surface_interpolation` (re-exported here). Every point must be found.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from brakefe.fe.surface import ContactError, cylindrical_rows, directional_rows, surface_interpolation
from brakefe.fom.assembly import Assembly

__all__ = [
    "phase_correlation",
    "ContactError",
    "ContactGrid",
    "contact_grid",
    "surface_interpolation",
    "cylindrical_rows",
    "directional_rows",
]


@dataclass(frozen=True, eq=False)
class ContactGrid:
    """Contact elements of all interfaces, in the brake frame (z along the brake axis).

    Each element's gaps are measured along three unit vectors at its centroid: the normal (from
    the lining toward the rotor: e_r for a drum lining, -+e_z for a disc pad), the sliding
    direction of the rotor under it (e_theta, the rotation ``ccw`` seen from +z; ``cw`` turns the
    friction's sign) and the direction across the sliding in the surface (e_z for a drum, e_r
    for a disc). The gap rows keep the drum's names: radial = normal, tangential = sliding,
    axial = across.

    Attributes
    ----------
    interface
        Index of the interface (:attr:`Assembly.interfaces <brakefe.fom.assembly.Assembly>`) of
        each element, shape (M,).
    points
        Centroids [m] in the brake frame, shape (M, 3).
    local_points
        The same centroids in the frame of the interface's stator (the part carrying the lining).
    normal, slip, cross
        The three unit vectors in the brake frame, shape (M, 3) each.
    area
        Element areas A_n [m^2], shape (M,).
    modulus
        Lining modulus across the interface E_lin per element [Pa] (zero = a segmentation slot).
    thickness
        Lining thickness h_lin per element [m].
    phase_sign
        +1, or -1 where the stators' phase is measured along the brake axis and the normal points
        down it (the outboard pad of a disc), shape (M,): the normal gap times it is the motion
        the stators' phase compares (:func:`phase_correlation`).
    """

    interface: np.ndarray
    points: np.ndarray
    local_points: np.ndarray
    normal: np.ndarray
    slip: np.ndarray
    cross: np.ndarray
    area: np.ndarray
    modulus: np.ndarray
    thickness: np.ndarray
    phase_sign: np.ndarray

    @property
    def n_elements(self) -> int:
        """Number of contact elements M (all interfaces)."""
        return int(self.interface.size)

    @property
    def stiffness(self) -> np.ndarray:
        """Spring stiffness k_n = E_lin A_n / h_lin [N/m] (Eq. 2), shape (M,)."""
        return self.modulus * self.area / self.thickness

    @property
    def theta(self) -> np.ndarray:
        """Centroid angles about z [rad] in the brake frame, shape (M,)."""
        return np.arctan2(self.points[:, 1], self.points[:, 0])

    @property
    def radius(self) -> np.ndarray:
        """Centroid distances from the brake axis [m], shape (M,)."""
        return np.hypot(self.points[:, 0], self.points[:, 1])

    @property
    def local_theta(self) -> np.ndarray:
        """Centroid angles in their stator's frame [rad], shape (M,)."""
        return np.arctan2(self.local_points[:, 1], self.local_points[:, 0])


def contact_grid(assembly: Assembly) -> ContactGrid:
    """The contact grid of every interface of ``assembly`` (its lining's modulus, times its
    modulus map, and thickness on every element; no element where a chamfer or a slot takes
    the lining out of contact: :meth:`~brakefe.fom.assembly.CylinderPatch.elements`), interface
    by interface: each patch's elements (:meth:`~brakefe.fom.assembly.CylinderPatch.local_grid`)
    placed with their stator, a flipped stator's in their mirror images' order
    (:meth:`~brakefe.fom.assembly.PatchGrid.mirrored`: element k of every interface at one place
    relative to its stator's centre line, seen in the brake frame)."""
    parts: dict[str, list] = {k: [] for k in ("interface", "points", "local", "normal", "cross", "area", "modulus",
                                              "thickness", "sign")}
    for n, face in enumerate(assembly.interfaces):
        stator = assembly.part(face.stator)
        g = face.surface.local_grid()
        g = g.mirrored() if stator.flip else g
        normal = g.normal @ stator.rotation.T
        parts["interface"].append(np.full(g.area.size, n))
        parts["points"].append(stator.placed(g.points))
        parts["local"].append(g.points)
        parts["normal"].append(normal)
        parts["cross"].append(g.cross @ stator.rotation.T)
        parts["area"].append(g.area)
        parts["modulus"].append(face.modulus * g.factor)
        parts["thickness"].append(np.full(g.area.size, face.thickness))
        parts["sign"].append(np.sign(normal[:, 2]) if g.phase == "axial" else np.ones(g.area.size))
    points = np.concatenate(parts["points"])
    theta = np.arctan2(points[:, 1], points[:, 0])
    slip = np.column_stack([-np.sin(theta), np.cos(theta), np.zeros_like(theta)])
    return ContactGrid(np.concatenate(parts["interface"]), points, np.concatenate(parts["local"]),
                       np.concatenate(parts["normal"]), slip, np.concatenate(parts["cross"]),
                       *(np.concatenate(parts[k]) for k in ("area", "modulus", "thickness", "sign")))


def phase_correlation(rotor_radial, stator_radial, grid: ContactGrid, vectors: np.ndarray,
                      threshold: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    """Phase of each column of ``vectors`` between two interfaces: do the two stators (the shoes
    across the interface, the pads along the brake axis: :attr:`ContactGrid.phase_sign`), and the
    rotor under them, move in phase (+1) or in anti-phase (-1)?

    Parameters
    ----------
    rotor_radial, stator_radial
        Displacement of the rotor surface and of the lining face across the interface (outward
        positive) at the contact centroids per coordinate, (M, N) dense or sparse.
    grid
        The contact grid: its interface index of each centroid (element k of both interfaces at
        one place relative to its stator's centre line, seen in the brake frame:
        :func:`contact_grid`) and its phase signs.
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
    interface_of, sign = grid.interface, grid.phase_sign[:, None]
    faces = np.unique(interface_of)
    if faces.size != 2:
        raise ValueError(f"phases are defined between two friction interfaces, not {faces.size}")
    vectors = np.asarray(vectors)
    if np.iscomplexobj(vectors) and not np.any(vectors.imag):
        vectors = vectors.real  # real modes stored as complex: a real product, no complex copies
    a, b = (np.vstack([sign[interface_of == f] * (rotor_radial[interface_of == f] @ vectors),
                       sign[interface_of == f] * (stator_radial[interface_of == f] @ vectors)]) for f in faces)
    num = np.real(np.sum(a * np.conj(b), axis=0))
    den = np.linalg.norm(a, axis=0) * np.linalg.norm(b, axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = np.where(den > 1e-12 * max(den.max(), 1e-300), num / den, 0.0)
    return np.where(corr > threshold, 1, np.where(corr < -threshold, -1, 0)), corr
