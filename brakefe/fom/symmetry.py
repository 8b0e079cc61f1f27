"""Half-turn symmetry of the assembled two-shoe brake: the invariant subspaces of the rotation by
pi on its FE DOFs, in which every matrix of a half-turn symmetric brake is block-diagonal (the
reduced model's blocks: :mod:`brakefe.rom.symmetry`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

__all__ = ["SYMMETRY_TOL", "HalfTurnSplit", "fe_half_turn_split"]

#: Largest relative violation max|P X P - X| / max|X| accepted for an exactly symmetric model
#: (of the FE matrices here, of the reduced model's in :mod:`brakefe.rom.symmetry`).
SYMMETRY_TOL = 1e-9


@dataclass(frozen=True, eq=False)
class HalfTurnSplit:
    """The invariant subspaces of the half-turn rotation R on the FE DOFs of the whole brake.

    R turns the drum by pi about its axis (node i -> node ``image[i]``, u_x, u_y -> -u_x, -u_y)
    and swaps the two shoes (each in its own frame). ``in_phase`` and ``anti_phase`` are sparse
    matrices with orthonormal columns spanning the +1 and -1 eigenspaces of R: any stiffness or
    mass matrix that commutes with R is block-diagonal in them, so the lowest modes of the whole
    brake are those of two half-size problems.
    """

    in_phase: sp.csr_matrix
    anti_phase: sp.csr_matrix

    def blocks(self) -> tuple[tuple[str, sp.csr_matrix], tuple[str, sp.csr_matrix]]:
        """(name, basis) of the two classes, in-phase first."""
        return ("in_phase", self.in_phase), ("anti_phase", self.anti_phase)


def _signed_permutation(image: np.ndarray, sign: np.ndarray) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """Orthonormal bases of the +1 / -1 eigenspaces of R e_a = sign[a] e_image[a] (R^2 = I)."""
    n = image.size
    a = np.arange(n)
    pair = a < image
    fixed = a == image
    cols_p, cols_m = [], []
    rows_p, rows_m, vals_p, vals_m = [], [], [], []
    h = 1.0 / np.sqrt(2.0)
    pa, pb, ps = a[pair], image[pair], sign[pair]
    for rows, cols, vals, s in ((rows_p, cols_p, vals_p, 1.0), (rows_m, cols_m, vals_m, -1.0)):
        k = np.arange(pa.size)
        rows += [pa, pb]
        cols += [k, k]
        vals += [np.full(pa.size, h), s * ps * h]
        own = a[fixed & (sign == s)]
        rows.append(own)
        cols.append(pa.size + np.arange(own.size))
        vals.append(np.ones(own.size))
    out = []
    for rows, cols, vals in ((rows_p, cols_p, vals_p), (rows_m, cols_m, vals_m)):
        r, c, v = (np.concatenate(x) for x in (rows, cols, vals))
        out.append(sp.csr_matrix((v, (r, c)), shape=(n, int(c.max()) + 1 if c.size else 0)))
    return out[0], out[1]


def fe_half_turn_split(drum_nodes: np.ndarray, drum_free: np.ndarray, n_shoe_dofs: int,
                       matrices: tuple[sp.spmatrix, ...], tol: float = SYMMETRY_TOL) -> HalfTurnSplit | None:
    """The half-turn split of a whole-brake system (drum free DOFs, then two shoes), or None.

    Parameters
    ----------
    drum_nodes
        Drum node coordinates [m], shape (n_nodes, 3), axis along z through the origin.
    drum_free
        The drum's free DOFs (3 * node + direction) in system order.
    n_shoe_dofs
        DOFs of one shoe (both shoes have the same mesh, each in its own frame).
    matrices
        Every matrix of the system; each must commute with R to ``tol`` (relative to its largest
        entry), else None is returned (a brake that is not half-turn symmetric).
    """
    from scipy.spatial import cKDTree

    scale = float(np.abs(drum_nodes).max())
    dist, match = cKDTree(drum_nodes).query(drum_nodes * np.array([-1.0, -1.0, 1.0]),
                                            distance_upper_bound=1e-9 * scale)
    if not np.all(np.isfinite(dist)):
        return None
    n_drum = 3 * drum_nodes.shape[0]
    position = np.full(n_drum, -1)
    position[drum_free] = np.arange(drum_free.size)
    dof_image = (3 * match[:, None] + np.arange(3)).ravel()[drum_free]
    if np.any(position[dof_image] < 0):
        return None  # the clamp is not symmetric
    image = np.concatenate([position[dof_image], drum_free.size + n_shoe_dofs + np.arange(n_shoe_dofs),
                            drum_free.size + np.arange(n_shoe_dofs)])
    sign = np.concatenate([np.array([-1.0, -1.0, 1.0])[drum_free % 3], np.ones(2 * n_shoe_dofs)])
    n = image.size
    rot = sp.csr_matrix((sign, (image, np.arange(n))), shape=(n, n))
    for x in matrices:
        x = sp.csr_matrix(x)
        big = abs(x).max()
        if big > 0 and abs(rot @ x @ rot.T - x).max() > tol * big:
            return None
    plus, minus = _signed_permutation(image, sign)
    return HalfTurnSplit(plus, minus)
