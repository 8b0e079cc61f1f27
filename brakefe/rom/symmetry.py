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

from brakefe.fom.symmetry import SYMMETRY_TOL
from brakefe.rom.model import ReducedModel

__all__ = ["SymmetryBlock", "half_turn_blocks", "SYMMETRY_TOL", "COUPLED_CLASS_LABELS"]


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


#: Labels of whole-brake coupled modes by their half-turn class (:mod:`brakefe.rom.coupled_modes`).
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
