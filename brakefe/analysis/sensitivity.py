"""Sensitivities of the reduced model: eigenvalue derivatives and eigenvector sensitivity (Eq. 13),
and the classification of near-approaches of two frequency loci as veering or crossing.

Eigenvalue derivative of K(p) r = s r with left eigenvector l (l^H K = s l^H):
ds/dp = l^H K'(p) r / (l^H r), and for lambda = i sqrt(s): dlambda/dp = i ds/dp / (2 sqrt(s)).
dK/dp comes from the affine operator (:meth:`brakefe.rom.model.ReducedModel.derivative`): with
K = diag(omega^2) + k A1 + mu k B1 + k_h C1 + ..., dK/dmu = k B1, dK/dk = A1 + mu B1, dK/dk_h = C1.

Veering versus crossing (paper, section 3.2): two statically coupled loci (ascending order) that
approach each other either veer (their modes couple; the minimum gap 2|c| is finite and the
eigenvectors rotate continuously across the veering region) or cross (no coupling; the gap closes
and the ascending-order eigenvectors exchange abruptly). The minimum gap is located by golden-
section search to round-off, which a plot of the loci at any resolution cannot do.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
from scipy.optimize import minimize_scalar

from brakefe.rom.model import ReducedModel

__all__ = [
    "eigenvalue_derivatives",
    "eigenvector_sensitivity",
    "onset_derivative",
    "family_onset_derivative",
    "NearApproach",
    "classify_near_approaches",
]

def eigenvalue_derivatives(model: ReducedModel, parameter: str, mu: float,
                           k: float | None = None, k_h: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues s of K and their derivatives ds/dp (analytic, from left and right vectors),
    for any parameter of the model (short name, case field or alias, e.g. ``"mu"``,
    ``"lining_stiffness"``): dK/dp from the affine operator.

    Returns
    -------
    s (N,), ds_dp (N,), complex. The roots lambda = i sqrt(s) have dlambda/dp = i ds_dp / (2 sqrt(s)).
    """
    model = model.with_parameters(k=k, k_h=k_h)
    s, left, right = sla.eig(model.stiffness(mu), left=True, right=True)
    dk = model.derivative(parameter, mu)
    num = np.einsum("ij,ik,kj->j", left.conj(), dk, right)
    den = np.einsum("ij,ij->j", left.conj(), right)
    return s, num / den


def _static_vectors(model: ReducedModel, k: float, k_h: float | None) -> tuple[np.ndarray, np.ndarray]:
    kk = model.stiffness(0.0, k=k, k_h=k_h)
    return sla.eigh(0.5 * (kk + kk.T))


def eigenvector_sensitivity(model: ReducedModel, ks: np.ndarray, r: int, s: int,
                            k_h: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """S_rr and S_rs of Eq. 13 between adjacent lining stiffnesses, at mu = 0.

    ``S_rs[i] = |phi_r(k_{i+1}) . phi_s(k_i)|`` with unit eigenvectors (1-based mode numbers in
    ascending static order). Returns arrays of length len(ks) - 1.
    """
    vecs = [_static_vectors(model, float(kv), k_h)[1] for kv in ks]
    srr = np.array([abs(vecs[i + 1][:, r - 1] @ vecs[i][:, r - 1]) for i in range(len(ks) - 1)])
    srs = np.array([abs(vecs[i + 1][:, r - 1] @ vecs[i][:, s - 1]) for i in range(len(ks) - 1)])
    return srr, srs


@dataclass(frozen=True)
class NearApproach:
    """A local minimum of the gap between static loci r and r + 1 (1-based) versus k.

    Attributes
    ----------
    modes
        (r, r + 1).
    k
        Lining stiffness scale at the minimum gap.
    gap_hz
        Minimum frequency gap [Hz].
    coupling
        |phi_{r+1}^T dK/dk phi_r| / (s_{r+1} - s_r) at the minimum: the eigenvector rotation rate
        d(theta)/dk [rad per unit k] (0 for a crossing).
    kind
        ``"veering"`` or ``"crossing"``.
    """

    modes: tuple[int, int]
    k: float
    gap_hz: float
    coupling: float
    kind: str


def classify_near_approaches(model: ReducedModel, ks: np.ndarray, modes: range | None = None,
                             k_h: float | None = None, gap_tol: float = 1e-6) -> list[NearApproach]:
    """Every interior local minimum of the static gaps over ``ks``, classified.

    A near-approach is a crossing when its refined minimum gap in s = omega^2 is below
    ``gap_tol`` times the mean of the pair's s (the loci touch to round-off), else a veering.
    """
    ks = np.asarray(ks, dtype=float)
    vals = np.array([_static_vectors(model, float(kv), k_h)[0] for kv in ks])
    n = vals.shape[1]
    modes = range(1, n) if modes is None else modes
    out = []
    for r in modes:
        gap = vals[:, r] - vals[:, r - 1]
        for i in range(1, len(ks) - 1):
            if not (gap[i] <= gap[i - 1] and gap[i] < gap[i + 1]):
                continue
            # the loci must really approach: the gap rises to >= 3x its minimum on both sides
            lo, hi = i, i
            while lo > 0 and gap[lo - 1] >= gap[lo]:
                lo -= 1
            while hi < len(ks) - 1 and gap[hi + 1] >= gap[hi]:
                hi += 1

            def g(kv: float, r: int = r) -> float:
                w = _static_vectors(model, kv, k_h)[0]
                return float(w[r] - w[r - 1])

            res = minimize_scalar(g, bracket=(ks[i - 1], ks[i], ks[i + 1]), method="golden",
                                  tol=1e-10)
            kv = float(res.x)
            w, v = _static_vectors(model, kv, k_h)
            gap_s = w[r] - w[r - 1]
            if min(gap[lo], gap[hi]) < 3 * gap_s:
                continue  # nearly parallel loci: no near-approach
            mean = 0.5 * (w[r] + w[r - 1])
            gap_hz = (np.sqrt(max(w[r], 0)) - np.sqrt(max(w[r - 1], 0))) / (2 * np.pi)
            kind = "crossing" if gap_s < gap_tol * mean else "veering"
            dk = model.with_parameters(k=kv, k_h=k_h).derivative("k", 0.0)
            coupling = abs(v[:, r] @ dk @ v[:, r - 1]) / gap_s if kind == "veering" else 0.0
            out.append(NearApproach((r, r + 1), kv, float(gap_hz), float(coupling), kind))
    return out


def onset_derivative(model: ReducedModel, mu_cr: float, frequency_hz: float, parameter: str,
                     offset: float = 1e-4) -> float:
    """d mu_cr / d p of the pair that merges at ``mu_cr`` with squeal frequency ``frequency_hz``
    [Hz], for any parameter p of the model but mu (analytic, from left and right eigenvectors).

    At the merging point the two eigenvalues s1, s2 of K coalesce; g = (s1 - s2)^2 is smooth in
    (mu, p) there and vanishes on the stability boundary, so along it
    d mu_cr / d p = -(dg/dp) / (dg/dmu), with dg/dq = 2 (s1 - s2)(ds1/dq - ds2/dq) from
    :func:`eigenvalue_derivatives` (each ds/dq grows as 1 / (s1 - s2) near the coalescence;
    their product does not). Evaluated just below the onset, at mu_cr (1 - ``offset``), where the
    pair is still real and distinct: the error is O(offset).

    Returns
    -------
    d mu_cr / d p in 1 / [unit of p] (k: per unit lining scale; stiffnesses: per N/m); NaN where
    there is no linear estimate: a pair merged at mu_cr = 0 (unstable without friction, no
    boundary below to move) or one whose g does not change with mu there.
    """
    if mu_cr <= 0:
        return float("nan")
    mu = mu_cr * (1.0 - offset)
    s, ds_mu = eigenvalue_derivatives(model, "mu", mu)
    _, ds_p = eigenvalue_derivatives(model, parameter, mu)
    i, j = np.argsort(np.abs(s - (2 * np.pi * frequency_hz) ** 2))[:2]
    d = s[i] - s[j]
    den = d * (ds_mu[i] - ds_mu[j])
    return float(np.real(-(d * (ds_p[i] - ds_p[j])) / den)) if den != 0 else float("nan")


def family_onset_derivative(model: ReducedModel, at, mu_cr: float, frequency_hz: float, nominal: float,
                            step: float, offset: float = 1e-4) -> float:
    """d mu_cr / d p along a family of models whose basis itself depends on p (the whole brake's
    coupled modes: a separate run at p + h projects on its own modes), by the rule of
    :func:`onset_derivative` with dg/dp a finite difference of g = (s1 - s2)^2 over the family:
    ``at(value)`` is the model at p = value (``nominal``: the value of ``model``). Central with
    h = 1e-4 ``step`` where p - h is allowed (``nominal`` > h), else second-order forward
    (a stiffness that is zero today). dg/dmu is analytic (no basis depends on mu).

    Returns d mu_cr / d p [1 / unit of p], NaN where :func:`onset_derivative` has none.
    """
    if mu_cr <= 0:
        return float("nan")
    mu = mu_cr * (1.0 - offset)
    target = (2 * np.pi * frequency_hz) ** 2
    s, ds_mu = eigenvalue_derivatives(model, "mu", mu)
    i, j = np.argsort(np.abs(s - target))[:2]
    d = s[i] - s[j]
    den = d * (ds_mu[i] - ds_mu[j])

    def g(m: ReducedModel) -> complex:
        e = sla.eigvals(m.stiffness(mu))
        a, b = e[np.argsort(np.abs(e - target))[:2]]
        return (a - b) ** 2

    h = 1e-4 * abs(step)
    if nominal > h:
        dg = (g(at(nominal + h)) - g(at(nominal - h))) / (2 * h)
    else:
        dg = (-3 * g(model) + 4 * g(at(nominal + h)) - g(at(nominal + 2 * h))) / (2 * h)
    return float(np.real(-0.5 * dg / den)) if den != 0 else float("nan")
