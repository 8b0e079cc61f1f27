"""Half-turn symmetry of an assembled brake: the invariant subspaces of the rotation by pi about
its axis on its FE DOFs (for the drum brake: the drum turned, the two shoes swapped), in which
every matrix of a half-turn symmetric brake is block-diagonal (the reduced model's blocks:
:mod:`brakefe.rom.symmetry`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from brakefe.fom.assembly import Assembly

__all__ = ["SYMMETRY_TOL", "HalfTurnSplit", "fe_half_turn_split"]

#: Largest relative violation max|P X P - X| / max|X| accepted for an exactly symmetric model
#: (of the FE matrices here, of the reduced model's in :mod:`brakefe.rom.symmetry`).
SYMMETRY_TOL = 1e-9


@dataclass(frozen=True, eq=False)
class HalfTurnSplit:
    """The invariant subspaces of the half-turn rotation R on the FE DOFs of the whole brake.

    R turns a part that is its own image by pi about the axis (node i -> node ``image[i]``,
    u_x, u_y -> -u_x, -u_y) and swaps parts half a turn apart (each in its own frame).
    ``in_phase`` and ``anti_phase`` are sparse matrices with orthonormal columns spanning the +1 and -1 eigenspaces of R: any stiffness or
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


def fe_half_turn_split(assembly: Assembly, meshes: dict, part_free: tuple,
                       matrices: tuple[sp.spmatrix, ...], tol: float = SYMMETRY_TOL) -> HalfTurnSplit | None:
    """The half-turn split of a whole-brake system, or None.

    Parameters
    ----------
    assembly
        The brake; the rotation by pi maps each part onto its image
        (:meth:`~brakefe.fom.assembly.Assembly.half_turn`): a part of the same component half a
        turn away (the same DOF in its own frame), else the part itself (its node at the
        position turned by pi, u_x, u_y -> -u_x, -u_y).
    meshes
        The mesh of each component (by component name), axis along z through the origin.
    part_free
        Each part's free DOFs (3 * node + direction), in system order.
    matrices
        Every matrix of the system; each must commute with R to ``tol`` (relative to its largest
        entry), else None is returned (a brake that is not half-turn symmetric).
    """
    from scipy.spatial import cKDTree

    parts = assembly.half_turn()
    if parts is None:
        return None
    edges = np.cumsum([0] + [f.size for f in part_free])
    image, sign = [], []
    for i, j in enumerate(parts):
        free = part_free[i]
        if j != i:
            if not np.array_equal(free, part_free[j]):
                return None
            image.append(edges[j] + np.arange(free.size))
            sign.append(np.ones(free.size))
            continue
        nodes = meshes[assembly.parts[i].component].nodes
        scale = float(np.abs(nodes).max())
        dist, match = cKDTree(nodes).query(nodes * np.array([-1.0, -1.0, 1.0]), distance_upper_bound=1e-9 * scale)
        if not np.all(np.isfinite(dist)):
            return None
        position = np.full(3 * nodes.shape[0], -1)
        position[free] = np.arange(free.size)
        dof_image = (3 * match[:, None] + np.arange(3)).ravel()[free]
        if np.any(position[dof_image] < 0):
            return None  # the clamp is not symmetric
        image.append(edges[i] + position[dof_image])
        sign.append(np.array([-1.0, -1.0, 1.0])[free % 3])
    image, sign = np.concatenate(image), np.concatenate(sign)
    n = image.size
    rot = sp.csr_matrix((sign, (image, np.arange(n))), shape=(n, n))
    for x in matrices:
        x = sp.csr_matrix(x)
        big = abs(x).max()
        if big > 0 and abs(rot @ x @ rot.T - x).max() > tol * big:
            return None
    plus, minus = _signed_permutation(image, sign)
    return HalfTurnSplit(plus, minus)
