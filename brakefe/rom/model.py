"""The reduced, friction-coupled modal model of the brake (Eq. 10), its checks and its file.

    q'' + K q = 0,   K(mu, k, k_h, k_bz, k_bt) = diag(omega^2) + k A1 + mu k B1 + k_h C1
                                                 + k_bz C_z + k_bt C_theta

with A1, B1 the lining matrices at the nominal lining stiffness (Eq. 12: k = 1), C1 the hydraulic
springs per unit k_h and C_z, C_theta the backing-plate springs per unit stiffness. K is an
affine operator of named terms (:mod:`brakefe.affine`), so a sweep of any of these
parameters never reassembles anything. How a model is made from FE modes (and mapped back to
them) is its reductor's (:mod:`brakefe.rom.reduction`, :mod:`brakefe.rom.reductors.whole_brake`).
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Mapping

import numpy as np

from brakefe.affine import TERM_FACTORS, AffineOperator, Term, parameter_name
from brakefe.atomic import atomic_savez
from brakefe.errors import BrakefeError
from brakefe.rom.damping import DAMPING_FACTORS

__all__ = [
    "ModelError",
    "ReducedModel",
    "NPZ_KEYS",
    "load_model",
    "lining_terms",
    "support_terms",
]


class ModelError(BrakefeError, ValueError):
    """A reduced model whose matrices are inconsistent or unphysical."""


def _check_matrix(name: str, m: np.ndarray, n: int, symmetric: bool) -> np.ndarray:
    m = np.asarray(m, dtype=float)
    if m.shape != (n, n):
        raise ModelError(f"{name}: shape {m.shape}, expected ({n}, {n}) to match omega2")
    if not np.all(np.isfinite(m)):
        raise ModelError(f"{name}: contains NaN or inf")
    if symmetric:
        scale = max(np.abs(m).max(), 1e-300)
        asym = np.abs(m - m.T).max() / scale
        if asym > 1e-9:
            raise ModelError(f"{name}: must be symmetric (max |M - M^T| / max |M| = {asym:.2e})")
        low = np.linalg.eigvalsh(0.5 * (m + m.T)).min()
        if low < -1e-9 * scale * n:
            raise ModelError(f"{name}: must be positive semi-definite (smallest eigenvalue {low:.3e})")
    return m


#: Allowed nominal values of each parameter.
_POSITIVE, _NON_NEGATIVE = {"k"}, {"k_h", "k_bz", "k_bt"}
#: The documented keys of ``reduced_model.npz`` (see :meth:`ReducedModel.save`).
NPZ_KEYS = ("terms", "term_<name>", "values", "labels", "phases", "band_hz",
            "damping_terms", "dterm_<name>", "D", "D1",
            "omega2", "A", "B", "C", "a1", "b1", "c1", "c0", "k", "k_h")


@dataclass(frozen=True, eq=False)
class ReducedModel:
    """The reduced model q'' + K(p) q = 0 of Eq. 10, K(p) an affine operator in named parameters.

    K(p) = [diag(omega^2) or the projected structure] + k A1 + mu k B1 + k_h C1 + k_bz C_z
    + k_bt C_theta: each a :class:`~brakefe.affine.Term` of ``operator`` (names in
    :data:`TERM_FACTORS`), [rad^2/s^2] per unit of their parameters.

    Attributes
    ----------
    operator
        The terms.
    labels
        (component, 1-based component mode number) of each coordinate.
    values
        Nominal value of every parameter of ``operator`` but mu (k: lining scale of Eq. 12;
        k_h, k_bz, k_bt: support stiffnesses [N/m]).
    phases
        Shoe phase (+1 in phase, -1 anti-phase, 0 mixed) of each statically coupled mode at the
        nominal values, ascending (mode compatibility), or None; dropped by a change of values.
    band_hz
        The trust band [Hz] of the model's analysis, or None.
    damping
        The damping operator D(p) + mu D1 of q'' + (D + mu D1) q' + K q = 0 (terms named in
        :data:`brakefe.rom.damping.DAMPING_FACTORS`, [1/s] per unit of their parameters), or
        None: the paper's undamped model.

    The model is self-contained and small (N x N matrices); what it was reduced from (contact
    shapes, the way back to the FE meshes) is its :class:`~brakefe.rom.reduction.Reduction`'s.
    """

    operator: AffineOperator
    labels: tuple[tuple[str, int], ...]
    values: Mapping[str, float] = field(default_factory=dict)
    phases: np.ndarray | None = field(default=None, repr=False)
    band_hz: tuple[float, float] | None = None
    damping: AffineOperator | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        n = self.operator.n
        for t in self.operator.terms:
            if TERM_FACTORS.get(t.name, t.factors) != t.factors:
                raise ModelError(f"term {t.name!r}: factors {t.factors}, expected {TERM_FACTORS[t.name]}")
            _check_matrix(t.name, t.matrix, n, t.symmetric)
        for t in () if self.damping is None else self.damping.terms:
            if DAMPING_FACTORS.get(t.name) != t.factors:
                raise ModelError(f"damping term {t.name!r}: factors {t.factors}, expected one of "
                                 f"{DAMPING_FACTORS}")
            _check_matrix(f"damping term {t.name}", t.matrix, n, symmetric=False)
            if np.abs(t.matrix - t.matrix.T).max() > 1e-9 * max(np.abs(t.matrix).max(), 1e-300):
                raise ModelError(f"damping term {t.name!r}: must be symmetric")
        if len(self.labels) != n:
            raise ModelError(f"labels: {len(self.labels)} entries for {n} coordinates")
        values = {str(k): float(v) for k, v in self.values.items()}
        missing = [p for p in self._all_parameters() if p != "mu" and p not in values]
        if missing:
            raise ModelError(f"values: no nominal value of {missing}")
        for name, v in values.items():
            if name in _POSITIVE and not (np.isfinite(v) and v > 0):
                raise ModelError(f"{name} = {v!r}: must be > 0")
            if name in _NON_NEGATIVE and not (np.isfinite(v) and v >= 0):
                raise ModelError(f"{name} = {v!r}: must be >= 0")
        object.__setattr__(self, "values", values)
        object.__setattr__(self, "labels", tuple((str(c), int(i)) for c, i in self.labels))
        if self.phases is not None:
            phases = np.asarray(self.phases, dtype=int)
            if phases.shape != (n,) or not set(np.unique(phases)) <= {-1, 0, 1}:
                raise ModelError(f"phases: expected {n} values in (-1, 0, 1), got shape {phases.shape}")
            object.__setattr__(self, "phases", phases)
        if self.band_hz is not None:
            lo, hi = (float(v) for v in self.band_hz)
            if not (np.isfinite(hi) and 0 <= lo < hi):
                raise ModelError(f"band_hz = {self.band_hz!r}: expected 0 <= low < high [Hz]")
            object.__setattr__(self, "band_hz", (lo, hi))

    @classmethod
    def from_matrices(cls, omega2, a1, b1, c1, c0, labels, k: float = 1.0,
                      k_h: float = 0.0) -> "ReducedModel":
        """The paper's model from its matrices: diag(omega2) + k a1 + mu k b1 + k_h c1 + c0
        (c0 a parameter-free support matrix)."""
        omega2 = np.asarray(omega2, dtype=float)
        if omega2.ndim != 1 or omega2.size == 0:
            raise ModelError(f"omega2: expected a non-empty vector, got shape {omega2.shape}")
        if not np.all(np.isfinite(omega2)):
            raise ModelError("omega2: contains NaN or inf")
        if omega2.min() < -1e-9 * max(omega2.max(), 1.0):
            raise ModelError(f"omega2: negative stiffness (min {omega2.min():.3e})")
        n = omega2.size
        mats = {name: _check_matrix(name, m, n, name != "b1")
                for name, m in (("a1", a1), ("b1", b1), ("c1", c1), ("c0", c0))}
        terms = [Term("modal", np.diag(omega2)), Term("lining", mats["a1"], ("k",)),
                 Term("friction", mats["b1"], ("mu", "k"), symmetric=False),
                 Term("hydraulic", mats["c1"], ("k_h",))]
        if np.any(mats["c0"]):
            terms.append(Term("supports", mats["c0"]))
        return cls(AffineOperator(tuple(terms)), labels, {"k": k, "k_h": k_h})

    @property
    def n(self) -> int:
        """Number of generalised coordinates N."""
        return self.operator.n

    def _all_parameters(self) -> tuple[str, ...]:
        extra = () if self.damping is None else self.damping.parameters
        return tuple(dict.fromkeys(self.operator.parameters + extra))

    @property
    def parameters(self) -> tuple[str, ...]:
        """The parameters the model depends on (mu first), stiffness and damping."""
        return ("mu",) + tuple(p for p in self._all_parameters() if p != "mu")

    @property
    def damped(self) -> bool:
        """Whether the model has a damping operator."""
        return self.damping is not None

    def damping_matrix(self, mu: float, **values: float | None) -> np.ndarray:
        """D(p) + mu D1 at the nominal values, overridden by the ones given (zeros if undamped)."""
        if self.damping is None:
            return np.zeros((self.n, self.n))
        at = {**self.values, "mu": float(mu)}
        at.update({parameter_name(k): v for k, v in values.items() if v is not None})
        return self.damping.assemble(at)

    @property
    def k(self) -> float:
        """Nominal lining stiffness scale (Eq. 12)."""
        return self.values.get("k", 1.0)

    @property
    def k_h(self) -> float:
        """Nominal hydraulic stiffness [N/m]."""
        return self.values.get("k_h", 0.0)

    def _matrix(self, name: str) -> np.ndarray:
        return self.operator.term(name).matrix if self.operator.has(name) else np.zeros((self.n, self.n))

    @property
    def a1(self) -> np.ndarray:
        """Normal lining matrix at k = 1."""
        return self._matrix("lining")

    @property
    def b1(self) -> np.ndarray:
        """Friction matrix per unit mu at k = 1."""
        return self._matrix("friction")

    @property
    def c1(self) -> np.ndarray:
        """Hydraulic springs per unit k_h."""
        return self._matrix("hydraulic")

    @property
    def omega2(self) -> np.ndarray:
        """The uncoupled eigenvalues of a component-mode model (zeros for a projected structure)."""
        return np.diag(self._matrix("modal")).copy()

    def stiffness(self, mu: float, k: float | None = None, k_h: float | None = None,
                  **values: float | None) -> np.ndarray:
        """K(mu, p) at the nominal values, overridden by the ones given (None: nominal)."""
        at = {**self.values, "mu": float(mu)}
        at.update({name: v for name, v in (("k", k), ("k_h", k_h), *values.items()) if v is not None})
        return self.operator.assemble(at)

    def with_parameters(self, **values: float | None) -> "ReducedModel":
        """A copy with other nominal values (names as :data:`~brakefe.affine.PARAMETERS`,
        case fields or aliases; None: unchanged).

        Raises
        ------
        ModelError
            For a parameter the model does not have, or mu (not a nominal value).
        """
        new = dict(self.values)
        for text, v in values.items():
            if v is None:
                continue
            try:
                name = parameter_name(text)
            except KeyError as exc:
                raise ModelError(str(exc.args[0])) from None
            if name == "mu" or name not in self._all_parameters():
                raise ModelError(f"{text!r}: the model does not depend on it; its parameters: "
                                 f"{', '.join(self.parameters)}")
            new[name] = float(v)
        return replace(self, values=new, phases=self.phases if new == self.values else None)

    def derivative(self, parameter: str, mu: float) -> np.ndarray:
        """dK/dp at mu and the nominal values."""
        return self.operator.derivative(parameter_name(parameter), {**self.values, "mu": float(mu)})

    def restricted(self, index, labels=None) -> "ReducedModel":
        """The model on the coordinates ``index`` (a selection or slice)."""
        labels = tuple(np.array(self.labels, dtype=object)[index]) if labels is None else labels
        return ReducedModel(self.operator.restricted(index), tuple((c, int(i)) for c, i in labels),
                            self.values, band_hz=self.band_hz,
                            damping=None if self.damping is None else self.damping.restricted(index))

    @property
    def A(self) -> np.ndarray:  # noqa: N802 (the paper's symbol)
        """Normal lining matrix at the nominal k."""
        return self.k * self.a1

    @property
    def B(self) -> np.ndarray:  # noqa: N802
        """Friction matrix (per unit mu) at the nominal k."""
        return self.k * self.b1

    @property
    def C(self) -> np.ndarray:  # noqa: N802
        """Everything but the modal stiffness, lining and friction, at the nominal values."""
        return self.stiffness(0.0, k=0.0) - self._matrix("modal")

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the model as ``.npz`` (atomic).

        Keys (:data:`NPZ_KEYS`): ``terms`` (JSON: name, factors, symmetric of each term),
        ``term_<name>`` (its matrix), ``values`` (JSON: nominal parameter values), ``labels``
        ("component:number"), optionally ``phases`` (shoe phase of each static mode: +1, -1, 0)
        and ``band_hz`` (the trust band); a damped model also ``damping_terms`` and
        ``dterm_<name>`` (its damping operator, as ``terms``), ``D`` (the damping at the nominal
        values without the mu term) and ``D1`` (the damping per unit mu); and for readers of the
        earlier format ``omega2``, ``A``, ``B``, ``C`` (K(mu) = diag(omega2) + A + mu B + C at the
        nominal values), ``a1``, ``b1``, ``c1``, ``c0``, ``k``, ``k_h``.
        """
        meta = _meta(self.operator)
        extra = {} if self.phases is None else {"phases": self.phases}
        if self.band_hz is not None:
            extra["band_hz"] = np.asarray(self.band_hz, dtype=float)
        if self.damping is not None:
            d0 = self.damping_matrix(0.0)
            extra.update(damping_terms=np.array(json.dumps(_meta(self.damping))),
                         D=d0, D1=self.damping_matrix(1.0) - d0,
                         **{f"dterm_{t.name}": t.matrix for t in self.damping.terms})
        c0 = self.C - self.k_h * self.c1
        return atomic_savez(
            path, terms=np.array(json.dumps(meta)), values=np.array(json.dumps(self.values)),
            **{f"term_{t.name}": t.matrix for t in self.operator.terms},
            labels=np.array([f"{c}:{i}" for c, i in self.labels]),
            omega2=self.omega2, A=self.A, B=self.B, C=self.C,
            a1=self.a1, b1=self.b1, c1=self.c1, c0=c0, k=np.array(self.k), k_h=np.array(self.k_h),
            **extra,
        )


def load_model(path: str | os.PathLike[str]) -> ReducedModel:
    """Read a reduced model ``.npz``: its terms (:meth:`ReducedModel.save`), else the earlier
    affine parts ``a1, b1, c1, c0, k, k_h``, else at least ``omega2``, ``A``, ``B`` and ``C``.

    ``labels``, ``phases`` and ``band_hz`` are optional ("component:number" strings; shoe phase
    per static mode; trust band [Hz]); a file with only ``omega2, A, B, C`` is taken at k = 1,
    k_h = 0 with C as a parameter-free support matrix.
    """
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as data:
            d = {k: data[k] for k in data.files}
    except Exception as exc:
        raise ModelError(f"{path}: unreadable reduced model ({type(exc).__name__}: {exc})") from None
    try:
        if "terms" in d:
            terms = _terms(d, "terms", "term_")
            n = terms[0].matrix.shape[0]
            return replace(ReducedModel(AffineOperator(terms), _labels(d, n), json.loads(str(d["values"]))),
                           **_analysis_data(d))
    except (KeyError, ValueError, TypeError, IndexError) as exc:
        raise ModelError(f"{path}: inconsistent terms ({type(exc).__name__}: {exc})") from None
    missing = [k for k in ("omega2", "A", "B", "C") if k not in d]
    if missing:
        raise ModelError(f"{path}: missing array(s) {missing}; expected omega2, A, B, C")
    n = np.asarray(d["omega2"]).size
    try:
        if "a1" in d:
            model = ReducedModel.from_matrices(d["omega2"], d["a1"], d["b1"], d["c1"], d["c0"], _labels(d, n),
                                               float(d["k"]), float(d["k_h"]))
        else:
            model = ReducedModel.from_matrices(d["omega2"], d["A"], d["B"], np.zeros((n, n)), d["C"],
                                               _labels(d, n))
        return replace(model, **_analysis_data(d))
    except ModelError as exc:
        raise ModelError(f"{path}: {exc}") from None


def _meta(operator: AffineOperator) -> list[dict]:
    return [{"name": t.name, "factors": list(t.factors), "symmetric": t.symmetric} for t in operator.terms]


def _terms(d: dict, meta_key: str, prefix: str) -> tuple[Term, ...]:
    return tuple(Term(m["name"], d[f"{prefix}{m['name']}"], tuple(m["factors"]), bool(m["symmetric"]))
                 for m in json.loads(str(d[meta_key])))


def _analysis_data(d: dict) -> dict:
    """The phases, trust band and damping stored with a model, if any (the damping as its terms,
    else as ``D`` and ``D1``)."""
    if "damping_terms" in d:
        damping = AffineOperator(tuple(
            # before the friction law was mu phi(v), the slope term had the absolute slope alone
            Term("velocity_slope_absolute", t.matrix, t.factors) if t.factors == ("dmu_dv",) else t
            for t in _terms(d, "damping_terms", "dterm_")))
    elif "D" in d or "D1" in d:
        n = np.asarray(d["omega2"]).size
        damping = AffineOperator((Term("damping", np.asarray(d.get("D", np.zeros((n, n))), float)),
                                  Term("slip", np.asarray(d.get("D1", np.zeros((n, n))), float), ("mu",))))
    else:
        damping = None
    return {"phases": d.get("phases"), "band_hz": None if "band_hz" not in d else tuple(d["band_hz"]),
            "damping": damping}


def _labels(d: dict, n: int) -> tuple[tuple[str, int], ...]:
    if "labels" not in d:
        return tuple(("q", i + 1) for i in range(n))
    return tuple((s.rsplit(":", 1)[0], int(s.rsplit(":", 1)[1])) for s in map(str, d["labels"]))


def lining_terms(a1: np.ndarray, b1: np.ndarray) -> tuple[Term, Term]:
    """The lining (k A1) and friction (mu k B1) terms."""
    return Term("lining", a1, ("k",)), Term("friction", b1, ("mu", "k"), symmetric=False)


def support_terms(supports: Mapping[str, np.ndarray]) -> tuple[Term, ...]:
    """The support terms from matrices per unit stiffness by name (``hydraulic``,
    ``backing_z``, ``backing_theta``; :meth:`CouplingOperators.project`)."""
    return tuple(Term(name, m, TERM_FACTORS[name]) for name, m in supports.items())
