"""Coupling matrices of the reduced model: lining springs with friction (A, B, Eqs. 2-8) and
supports (C, Eq. 9: hydraulic cylinders and backing plate).

All matrices act on the generalised coordinates q = [drum modes, shoe 1 modes, shoe 2 modes, ...].
Rows of the "gap" matrices hold the modal displacements at the contact centroids:
``g_r = phi_d,r - phi_s,r`` (radial) and ``g_t = phi_d,theta - phi_s,theta`` (tangential), so that

* A = sum_n k_n g_r g_r^T                       (normal springs, symmetric PSD)
* B = -s sum_n k_n g_t g_r^T                     (friction, non-symmetric)

with s = +1 for a drum rotating counter-clockwise seen from +z (the sign of the paper's Eq. 3:
friction on the drum along -theta, on the shoe along +theta) and s = -1 for clockwise.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Gaps", "lining_matrices", "spring_matrix"]


@dataclass(frozen=True, eq=False)
class Gaps:
    """Modal radial, tangential and axial relative displacements at the contact centroids.

    Attributes
    ----------
    radial, tangential
        Shape (M, N): drum minus shoe displacement at each centroid per unit q_j [m / (m sqrt kg)].
    stiffness
        k_n [N/m], shape (M,).
    axial
        Shape (M, N): the same along the drum axis (the in-surface direction across the sliding),
        for the friction damping of :mod:`brakefe.rom.damping`; None where not needed.
    """

    radial: np.ndarray
    tangential: np.ndarray
    stiffness: np.ndarray
    axial: np.ndarray | None = None


def lining_matrices(gaps: Gaps, rotation: str = "ccw") -> tuple[np.ndarray, np.ndarray]:
    """A and B of Eqs. 7-8 from the centroid gaps.

    Parameters
    ----------
    gaps
        Relative modal displacements and spring stiffnesses.
    rotation
        Drum rotation seen from +z, ``"ccw"`` (the paper's sign) or ``"cw"`` (mu -> -mu).
    """
    if rotation not in ("ccw", "cw"):
        raise ValueError(f"rotation = {rotation!r}: must be 'ccw' or 'cw'")
    kr = gaps.radial * gaps.stiffness[:, None]
    a = gaps.radial.T @ kr
    b = -(gaps.tangential.T @ kr)
    if rotation == "cw":
        b = -b
    return 0.5 * (a + a.T), b


def spring_matrix(rows: np.ndarray, stiffness: np.ndarray) -> np.ndarray:
    """sum_s k_s g_s g_s^T for springs whose elongation is ``rows[s] @ q`` (rows: (S, N))."""
    rows = np.atleast_2d(rows)
    c = rows.T @ (rows * np.asarray(stiffness, dtype=float)[:, None])
    return 0.5 * (c + c.T)
