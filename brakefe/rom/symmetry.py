"""Half-turn symmetry of a brake: the reduced model splits into two exact blocks.

Where the brake's parts are images of each other under the rotation R by pi about its axis
(the paper's two shoes at 180 degrees: the same shoe modes, turned by pi) and every other part is
its own image (a drum mesh that is itself half-turn symmetric), R maps the brake and the
friction direction onto themselves. In modal coordinates R is the involution

    P q = (p * q_own, q_b, q_a),   p_i = +1 or -1 (mode i of a part that is its own image even or
                                   odd under R; (a, b) each pair of twin parts),

and every part of K (A1, B1, C1, C0, diag(omega2)) commutes with P. In the orthonormal basis of
the +1 and -1 eigenspaces of P, K(mu, k, k_h) is block-diagonal for every parameter value:

* ``in_phase``: even modes of the parts that are their own images and (q_a + q_b) / sqrt 2 --
  both twins (the shoes) move alike in their own frames, so their radial displacements are in
  phase;
* ``anti_phase``: odd modes and (q_a - q_b) / sqrt 2.

Modes of different blocks cannot couple at any mu: they cross instead of merging, which is the
paper's mode-compatibility rule (section 3.1, Fig. 8) as an exact property. Two 75 x 75 eigen-
solves cost about a quarter of one 150 x 150 solve.

The model says which parts are twins by its labels (two parts carrying the same modes); the
parities are read off the lining matrix (the coupling rows to the two twins are equal or
opposite), then the commutation is verified on every matrix: a model that is not symmetric to
``tol`` (other shoe angles, an odd number of bolt holes, a saved model without labels) is
analysed whole. The whole-brake coupled modes carry their class in their labels
(:data:`COUPLED_CLASS_LABELS`, from the assembly's half turn on the FE DOFs).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from brakefe.fom.symmetry import SYMMETRY_TOL
from brakefe.rom.model import ReducedModel

__all__ = ["SymmetryBlock", "half_turn_blocks", "SYMMETRY_TOL", "COUPLED_CLASS_LABELS", "coupled_classes"]


@dataclass(frozen=True, eq=False)
class SymmetryBlock:
    """One invariant subspace of the half-turn rotation.

    Attributes
    ----------
    name
        ``"in_phase"`` or ``"anti_phase"`` (the twin parts' radial motion).
    basis
        Orthonormal columns T, shape (N, n_block): q = T q_block.
    model
        The block's reduced model T^T K T (its omega2 stays diagonal: both shoes share their modes).
    """

    name: str
    basis: np.ndarray
    model: ReducedModel


def _part_coordinates(model: ReducedModel) -> tuple[np.ndarray, list[tuple[np.ndarray, np.ndarray]]] | None:
    """The model's coordinates as the half turn moves them, read from its labels: the
    coordinates of the parts that map onto themselves, and the (a, b) coordinates of each pair
    of twin parts (two parts carrying the same modes: mode numbers and omega^2; a, b in the order
    of their names), which swap.
    None where no part has a twin, or more than two parts share their modes (which of them swap
    is then not in the labels: the model is analysed whole)."""
    parts: dict[str, list[int]] = {}
    for i, (name, _) in enumerate(model.labels):
        parts.setdefault(name, []).append(i)
    num = np.array([i for _, i in model.labels])
    twins: dict[tuple, list[str]] = {}
    for name, idx in parts.items():
        twins.setdefault((tuple(num[idx]), tuple(model.omega2[idx])), []).append(name)
    if any(len(names) > 2 for names in twins.values()):
        return None
    pairs = [tuple(np.array(parts[n]) for n in sorted(names)) for names in twins.values() if len(names) == 2]
    if not pairs:
        return None
    own = np.array(sorted(i for names in twins.values() if len(names) == 1 for i in parts[names[0]]), dtype=int)
    return own, pairs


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


def coupled_classes(model) -> np.ndarray:
    """The half-turn class (+1, -1, 0) of each coordinate of a model on the whole brake's coupled
    modes, read from its labels (:data:`COUPLED_CLASS_LABELS`)."""
    sign = {label: c for c, label in COUPLED_CLASS_LABELS.items()}
    return np.array([sign[c] for c, _ in model.labels], dtype=int)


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
        A reduced model whose labels name each coordinate's part (twin parts carry the same
        modes), or coupled modes labelled by class (:data:`COUPLED_CLASS_LABELS`).
    tol
        Accepted relative commutation error of every matrix with the rotation.
    """
    by_class = _coupled_blocks(model, tol)
    if by_class is not None:
        return by_class
    found = _part_coordinates(model)
    if found is None:
        return None
    own, pairs = found
    a, b = (np.concatenate(side) for side in zip(*pairs))
    coupling = model.a1[np.ix_(own, a)], model.a1[np.ix_(own, b)]
    parity = np.where(np.sum(coupling[0] * coupling[1], axis=1) < 0, -1.0, 1.0)
    p = np.zeros((model.n, model.n))
    p[own, own] = parity
    p[a, b] = p[b, a] = 1.0
    if max(_violation(p, m) for m in _matrices(model)) > tol:
        return None
    pair_names = [f"{model.labels[x[0]][0]}+{model.labels[y[0]][0]}" for x, y in pairs]
    pair_of = np.concatenate([np.full(x.size, k) for k, (x, _) in enumerate(pairs)])
    blocks = []
    for name, sign in (("in_phase", 1.0), ("anti_phase", -1.0)):
        mine = own[parity == sign]
        t = np.zeros((model.n, mine.size + a.size))
        t[mine, np.arange(mine.size)] = 1.0
        cols = mine.size + np.arange(a.size)
        t[a, cols] = 1.0 / np.sqrt(2.0)
        t[b, cols] = sign / np.sqrt(2.0)
        labels = tuple(model.labels[i] for i in mine) + tuple(
            (f"{pair_names[k]}_{name}", model.labels[j][1]) for k, j in zip(pair_of, a))
        sub = ReducedModel(model.operator.transformed(t), labels, model.values,
                           damping=None if model.damping is None else model.damping.transformed(t))
        blocks.append(SymmetryBlock(name, t, sub))
    return blocks[0], blocks[1]
