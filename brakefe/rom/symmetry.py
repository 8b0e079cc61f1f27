"""Half-turn symmetry of a two-shoe brake: the reduced model splits into two exact blocks.

With the two shoes at 180 degrees to each other (the same shoe modes, turned by pi) and a drum
mesh that is itself half-turn symmetric, the rotation R by pi about the drum axis maps the brake
onto itself and the friction direction onto itself. In modal coordinates R is the involution

    P q = (p * q_drum, q_shoe2, q_shoe1),   p_i = +1 or -1 (drum mode i even or odd under R),

and every part of K (A1, B1, C1, C0, diag(omega2)) commutes with P. In the orthonormal basis of
the +1 and -1 eigenspaces of P, K(mu, k, k_h) is block-diagonal for every parameter value:

* ``in_phase``: even drum modes and (q_shoe1 + q_shoe2) / sqrt 2 -- both shoes move alike in their
  own frames, so their radial displacements are in phase;
* ``anti_phase``: odd drum modes and (q_shoe1 - q_shoe2) / sqrt 2.

Modes of different blocks cannot couple at any mu: they cross instead of merging, which is the
paper's mode-compatibility rule (section 3.1, Fig. 8) as an exact property. Two 75 x 75 eigen-
solves cost about a quarter of one 150 x 150 solve.

The drum parities are read off the lining matrix (drum-shoe coupling rows of the two shoes are
equal or opposite), then the commutation is verified on every matrix; a model that is not
symmetric to ``tol`` (other shoe angles, an odd number of bolt holes, a saved model without
labels) is analysed whole.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from brakefe.rom.model import ReducedModel

__all__ = ["SymmetryBlock", "half_turn_blocks", "SYMMETRY_TOL", "COUPLED_CLASS_LABELS", "HalfTurnSplit",
           "fe_half_turn_split"]

#: Largest relative violation max|P X P - X| / max|X| accepted for an exactly symmetric model.
SYMMETRY_TOL = 1e-9


@dataclass(frozen=True, eq=False)
class SymmetryBlock:
    """One invariant subspace of the half-turn rotation.

    Attributes
    ----------
    name
        ``"in_phase"`` or ``"anti_phase"`` (the shoes' radial motion).
    basis
        Orthonormal columns T, shape (N, n_block): q = T q_block.
    model
        The block's reduced model T^T K T (its omega2 stays diagonal: both shoes share their modes).
    """

    name: str
    basis: np.ndarray
    model: ReducedModel


def _shoe_slices(model: ReducedModel) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    comp = np.array([c for c, _ in model.labels])
    drum, s1, s2 = (np.flatnonzero(comp == c) for c in ("drum", "shoe1", "shoe2"))
    if s1.size == 0 or s1.size != s2.size or drum.size + 2 * s1.size != model.n:
        return None
    num = np.array([i for _, i in model.labels])
    if not np.array_equal(num[s1], num[s2]) or not np.array_equal(model.omega2[s1], model.omega2[s2]):
        return None
    return drum, s1, s2


def _matrices(model: ReducedModel):
    """Every stiffness and damping matrix of ``model`` (each must commute with the rotation)."""
    yield from model.operator.matrices()
    if model.damping is not None:
        yield from model.damping.matrices()


def _violation(p: np.ndarray, x: np.ndarray) -> float:
    scale = np.abs(x).max()
    return 0.0 if scale == 0 else float(np.abs(p @ x @ p.T - x).max() / scale)


#: Labels of whole-brake coupled modes by their half-turn class (:mod:`brakefe.rom.full_order`).
COUPLED_CLASS_LABELS = {1: "coupled_in_phase", -1: "coupled_anti_phase", 0: "coupled"}


def _coupled_blocks(model: ReducedModel, tol: float) -> tuple[SymmetryBlock, SymmetryBlock] | None:
    """Blocks of a coupled-mode model whose modes carry their class (each mode is in one class,
    so a block is a selection of coordinates); None for any other model."""
    comp = np.array([c for c, _ in model.labels])
    names = (COUPLED_CLASS_LABELS[1], COUPLED_CLASS_LABELS[-1])
    if not np.all(np.isin(comp, names)) or not all(np.any(comp == c) for c in names):
        return None
    p = np.diag(np.where(comp == names[0], 1.0, -1.0))
    if max(_violation(p, m) for m in _matrices(model)) > tol:
        return None
    blocks = []
    for name, label in zip(("in_phase", "anti_phase"), names):
        own = np.flatnonzero(comp == label)
        t = np.zeros((model.n, own.size))
        t[own, np.arange(own.size)] = 1.0
        sub = ReducedModel(model.operator.restricted(own), tuple(model.labels[i] for i in own), model.values,
                           damping=None if model.damping is None else model.damping.restricted(own))
        blocks.append(SymmetryBlock(name, t, sub))
    return blocks[0], blocks[1]


def half_turn_blocks(model: ReducedModel, tol: float = SYMMETRY_TOL) -> tuple[SymmetryBlock, SymmetryBlock] | None:
    """The in-phase and anti-phase blocks of a half-turn symmetric model, or None.

    Parameters
    ----------
    model
        A reduced model whose labels name ``drum``, ``shoe1`` and ``shoe2`` coordinates, or
        coupled modes labelled by class (:data:`COUPLED_CLASS_LABELS`).
    tol
        Accepted relative commutation error of every matrix with the rotation.
    """
    by_class = _coupled_blocks(model, tol)
    if by_class is not None:
        return by_class
    parts = _shoe_slices(model)
    if parts is None:
        return None
    drum, s1, s2 = parts
    coupling = model.a1[np.ix_(drum, s1)], model.a1[np.ix_(drum, s2)]
    parity = np.where(np.sum(coupling[0] * coupling[1], axis=1) < 0, -1.0, 1.0)
    p = np.zeros((model.n, model.n))
    p[drum, drum] = parity
    p[s1, s2] = p[s2, s1] = 1.0
    if max(_violation(p, m) for m in _matrices(model)) > tol:
        return None
    blocks = []
    for name, sign in (("in_phase", 1.0), ("anti_phase", -1.0)):
        own = drum[parity == sign]
        t = np.zeros((model.n, own.size + s1.size))
        t[own, np.arange(own.size)] = 1.0
        cols = own.size + np.arange(s1.size)
        t[s1, cols] = 1.0 / np.sqrt(2.0)
        t[s2, cols] = sign / np.sqrt(2.0)
        labels = tuple(model.labels[i] for i in own) + tuple(
            (f"shoes_{name}", i) for _, i in (model.labels[j] for j in s1))
        sub = ReducedModel(model.operator.transformed(t), labels, model.values,
                           damping=None if model.damping is None else model.damping.transformed(t))
        blocks.append(SymmetryBlock(name, t, sub))
    return blocks[0], blocks[1]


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
