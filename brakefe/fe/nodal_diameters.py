"""Nodal diameters of a rotor's mode shape: the share of its motion in each circumferential
order k about the brake axis z (a drum's or a disc's doublet of k nodal diameters has its
motion in order k).

Method: at every node the displacement's cylindrical components (u_r, u_theta, u_z), complex
(the growing squeal mode at onset is); the nodes binned by radius and axial position (a grid of
``bins``, so that parts of a cross-section moving in opposite senses do not cancel); in each bin
and component the discrete Fourier sums c_k = sum_i u_i exp(-i k theta_i) for k = -K..K; the
order k holds |c_k|^2 + |c_-k|^2 of the total. On an unstructured mesh the sums are not exactly
orthogonal (the nodes are not equally spaced on circles): a pure order leaks a few per cent into
the others (``tests/test_nodal_diameters.py`` measures it), far below the dominant share.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

__all__ = ["harmonic_shares", "nodal_diameters", "MAX_ORDER"]

#: Largest circumferential order resolved by default.
MAX_ORDER = 24
#: Nodes per block of the Fourier sums.
_CHUNK = 20000


def harmonic_shares(nodes: np.ndarray, displacement: np.ndarray, max_order: int = MAX_ORDER,
                    bins: tuple[int, int] = (12, 12)) -> np.ndarray:
    """The share of the motion in each order k = 0..``max_order`` (they sum to 1).

    Parameters
    ----------
    nodes
        Node coordinates in a frame whose z axis is the rotor's [m], shape (n, 3).
    displacement
        Real or complex nodal displacement, shape (n, 3).
    max_order
        Largest order K.
    bins
        Bins in radius and in z.

    Returns
    -------
    (K + 1,) shares.
    """
    x = np.asarray(nodes, dtype=float)
    u = np.asarray(displacement)
    theta = np.arctan2(x[:, 1], x[:, 0])
    r = np.hypot(x[:, 0], x[:, 1])
    c, s = np.cos(theta), np.sin(theta)
    cyl = np.column_stack([c * u[:, 0] + s * u[:, 1], -s * u[:, 0] + c * u[:, 1], u[:, 2]])

    def index(v: np.ndarray, n: int) -> np.ndarray:
        span = np.ptp(v)
        if span == 0:
            return np.zeros(v.size, dtype=np.int64)
        # positions rounded to 1e-9 of the span first: nodes of one circle share their bin
        return np.minimum(np.floor(n * np.round((v - v.min()) / span, 9)).astype(np.int64), n - 1)

    cell = index(r, bins[0]) * bins[1] + index(x[:, 2], bins[1])
    orders = np.arange(-max_order, max_order + 1)
    sums = np.zeros((3, bins[0] * bins[1], orders.size), dtype=complex)
    for start in range(0, x.shape[0], _CHUNK):  # bounded memory: (chunk, 2K + 1) phases at a time
        sl = slice(start, start + _CHUNK)
        member = sp.csr_matrix((np.ones(cell[sl].size), (cell[sl], np.arange(cell[sl].size))),
                               shape=(sums.shape[1], cell[sl].size))
        phase = np.exp(-1j * np.outer(theta[sl], orders))
        for comp in range(3):
            sums[comp] += member @ (cyl[sl, comp, None] * phase)
    energy = (np.abs(sums) ** 2).sum(axis=(0, 1))
    if energy.sum() == 0:
        raise ValueError("harmonic_shares: the displacement is zero")
    folded = energy[max_order:].copy()  # k >= 0, with -k added
    folded[1:] += energy[:max_order][::-1]
    return folded / folded.sum()


def nodal_diameters(nodes: np.ndarray, displacement: np.ndarray, max_order: int = MAX_ORDER) -> tuple[int, float]:
    """The dominant order k (the mode's nodal diameters) and its share of the motion."""
    shares = harmonic_shares(nodes, displacement, max_order)
    k = int(np.argmax(shares))
    return k, float(shares[k])
