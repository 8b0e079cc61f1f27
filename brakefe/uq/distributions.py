"""The inputs a robustness study varies: ``section.key=DIST`` with DIST one of

* ``uniform:LOW:HIGH`` -- uniform on [LOW, HIGH];
* ``normal:MEAN:SD`` -- Gaussian;
* ``lognormal:MEDIAN:SIGMA_LN`` -- log-normal with median MEDIAN and log standard deviation SIGMA_LN.

Each maps a probability u in (0, 1) to a value by its inverse distribution function, so a sample
is its vector of u (:mod:`brakefe.uq.sampling`) and the same u give the same case anywhere.
Any real-valued case field may be varied; the case's own validation judges each sampled value
(a sample outside what a field allows is recorded as failed, naming the field).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from scipy import stats

from brakefe.params import Case, CaseError

__all__ = ["Distribution", "parse_vary", "parse_distribution", "parse_parameter_vary", "KINDS"]

#: The distribution kinds and the meaning of their two numbers.
KINDS = {"uniform": ("LOW", "HIGH"), "normal": ("MEAN", "SD"), "lognormal": ("MEDIAN", "SIGMA_LN")}


@dataclass(frozen=True)
class Distribution:
    """One varied case field.

    Attributes
    ----------
    field
        ``section.key`` of a real-valued case field.
    kind
        ``"uniform"``, ``"normal"`` or ``"lognormal"``.
    a, b
        LOW, HIGH; MEAN, SD; or MEDIAN, SIGMA_LN (in the field's unit; SIGMA_LN dimensionless).
    """

    field: str
    kind: str
    a: float
    b: float

    def value(self, u: np.ndarray | float) -> np.ndarray | float:
        """The field value(s) at probability ``u`` in (0, 1) (the inverse distribution function)."""
        if self.kind == "uniform":
            return self.a + (self.b - self.a) * np.asarray(u)
        if self.kind == "normal":
            return stats.norm.ppf(u, loc=self.a, scale=self.b)
        return self.a * np.exp(self.b * stats.norm.ppf(u))

    @property
    def text(self) -> str:
        """As given on the command line."""
        return f"{self.field}={self.kind}:{self.a!r}:{self.b!r}"


def parse_vary(text: str) -> Distribution:
    """A distribution from ``section.key=KIND:A:B``.

    Raises
    ------
    CaseError
        Naming the field or the part that is wrong and what is allowed.
    """
    target, sep, spec = text.partition("=")
    section, dot, key = target.strip().partition(".")
    if not sep or not dot or not key:
        raise CaseError(f"--vary {text!r}: expected section.key=DIST, e.g. "
                        "lining_material.youngs_modulus_r=normal:2.1e8:1e7")
    case = Case()
    if section not in (f.name for f in dataclasses.fields(case)):
        raise CaseError(f"--vary {text!r}: unknown table [{section}]")
    fields = {f.name: f for f in dataclasses.fields(getattr(case, section))}
    if key not in fields:
        raise CaseError(f"--vary {text!r}: unknown key {section}.{key}")
    if not isinstance(getattr(getattr(case, section), key), float):
        raise CaseError(f"--vary {text!r}: {section}.{key} is not a real-valued field (only those vary)")
    return parse_distribution(f"{section}.{key}", spec, text)


def parse_distribution(target: str, spec: str, text: str) -> Distribution:
    """The distribution ``spec`` (``KIND:A:B``) of ``target`` (as written in ``text``, for the
    message).

    Raises
    ------
    CaseError
        Naming the part that is wrong and what is allowed.
    """
    parts = spec.split(":")
    if len(parts) != 3 or parts[0] not in KINDS:
        allowed = ", ".join(f"{k}:{a}:{b}" for k, (a, b) in KINDS.items())
        raise CaseError(f"--vary {text!r}: DIST must be one of {allowed}")
    kind = parts[0]
    try:
        a, b = float(parts[1]), float(parts[2])
    except ValueError:
        raise CaseError(f"--vary {text!r}: {KINDS[kind][0]} and {KINDS[kind][1]} must be numbers") from None
    if not (math.isfinite(a) and math.isfinite(b)):
        raise CaseError(f"--vary {text!r}: {KINDS[kind][0]} and {KINDS[kind][1]} must be finite")
    if kind == "uniform" and not a < b:
        raise CaseError(f"--vary {text!r}: need LOW < HIGH")
    if kind == "normal" and not b > 0:
        raise CaseError(f"--vary {text!r}: SD must be > 0")
    if kind == "lognormal" and not (a > 0 and b > 0):
        raise CaseError(f"--vary {text!r}: MEDIAN and SIGMA_LN must be > 0")
    return Distribution(target, kind, a, b)


def parse_parameter_vary(text: str) -> Distribution:
    """A distribution of a model file's parameter from ``NAME=KIND:A:B`` (the name is checked
    against the model by the study, :mod:`brakefe.uq.foreign`).

    Raises
    ------
    CaseError
        Naming the part that is wrong and what is allowed.
    """
    name, sep, spec = text.partition("=")
    if not sep or not name.strip() or not name.strip().isidentifier():
        raise CaseError(f"--vary {text!r}: expected NAME=DIST with NAME a parameter of the model file, e.g. "
                        "omega=normal:12.566:0.5")
    return parse_distribution(name.strip(), spec, text)
