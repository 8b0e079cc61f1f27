"""Squeal models from other FE codes: M q'' + C(p) q' + K(p) q = 0 from matrix files.

A model file (TOML) names its parameters with their nominal values (SI) and the matrix terms of
the mass, the damping and the stiffness; each of C(p) and K(p) is a sum of a coefficient times a
matrix::

    [parameters]
    omega = 12.566370614359172
    [mass]
    M = "mass.mtx"
    [damping]
    D1 = "d1.mat"
    DG = { file = "dg.mat", coefficient = "omega" }
    [stiffness]
    K1 = "k1.mat"
    KG = { file = "kg.mat", variable = "KG", coefficient = "omega**2 - 1" }

A term is a file (coefficient 1) or a table with ``file``, optional ``variable`` (for a MATLAB
file with several) and ``coefficient``, an expression in the parameters: numbers, ``+ - * / **``,
parentheses, ``pi``, ``sqrt``, ``exp`` (parsed, never evaluated as Python:
:class:`brakefe.expressions.Expression`, here ``Coefficient``).
Relative paths resolve against the model file.

Formats, by extension: MatrixMarket ``.mtx`` (:func:`scipy.io.mmread`) or, detected by its
lines, the Abaqus matrix output in its ``row node, row DOF, column node, column DOF, value``
form (a lower or upper triangle is mirrored, as Abaqus defines a symmetric matrix; ``symmetric
= false`` in the term's table takes it as written); MATLAB ``.mat`` v5/v7
(:func:`scipy.io.loadmat`); Harwell-Boeing ``.rb``/``.hb`` (:func:`scipy.io.hb_read`); scipy
``.npz`` (a :func:`scipy.sparse.save_npz` file, or one dense array). The Abaqus files of a model
share one DOF numbering: the (node, DOF) pairs of all of them, in ascending order.

Matrices are taken as they are, of any symmetry (gyroscopic skew-symmetric damping, the friction
stiffness). Any input that cannot be used -- a missing file or parameter, a matrix that is not
square, sizes that disagree, NaN or infinite entries, a bad expression -- is a
:class:`ForeignModelError` naming the term and the file.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.io as sio
import scipy.sparse as sp

from brakefe.errors import BrakefeError
from brakefe.expressions import Expression as Coefficient

__all__ = ["ForeignModelError", "Coefficient", "MatrixTerm", "ForeignModel", "load_foreign_model", "read_matrix",
           "is_model_file", "SECTIONS"]

#: The model file's matrix sections.
SECTIONS = ("mass", "damping", "stiffness")
class ForeignModelError(BrakefeError, ValueError):
    """A model file, or a matrix it names, that cannot be used; the message names which."""


@dataclass(frozen=True, eq=False)
class MatrixTerm:
    """One term of a foreign model: coefficient(p) times a sparse matrix.

    Attributes
    ----------
    name
        Its name in the model file.
    matrix
        (n, n) CSR matrix [SI units of its section].
    coefficient
        The coefficient expression.
    source
        The file it was read from.
    """

    name: str
    matrix: sp.csr_matrix
    coefficient: Coefficient
    source: Path


@dataclass(frozen=True, eq=False)
class ForeignModel:
    """M q'' + C(p) q' + K(p) q = 0 from another FE code's matrices.

    Attributes
    ----------
    parameters
        Nominal value of every parameter (SI).
    mass, damping, stiffness
        The terms of each section (mass: one or more terms summed, coefficient 1 or an
        expression like any other).
    path
        The model file.
    """

    parameters: dict
    mass: tuple[MatrixTerm, ...]
    damping: tuple[MatrixTerm, ...]
    stiffness: tuple[MatrixTerm, ...]
    path: Path

    @property
    def n(self) -> int:
        """The number of DOFs."""
        return int(self.mass[0].matrix.shape[0])

    def values(self, **changes: float) -> dict[str, float]:
        """The nominal parameter values with ``changes``."""
        unknown = sorted(set(changes) - set(self.parameters))
        if unknown:
            raise ForeignModelError(f"{self.path}: no parameter {unknown}; the model's are {sorted(self.parameters)}")
        return {**self.parameters, **{k: float(v) for k, v in changes.items()}}

    def matrix(self, section: str, values: dict[str, float] | None = None,
               derivative: str | None = None) -> sp.csr_matrix:
        """The sum of ``section``'s terms at ``values`` (default: the nominal ones), or with
        ``derivative`` its derivative with respect to that parameter (per unit of it)."""
        at = self.parameters if values is None else values
        out = sp.csr_matrix((self.n, self.n))
        for t in getattr(self, section):
            if derivative is None:
                out = out + t.coefficient(at) * t.matrix
            elif derivative in t.coefficient.parameters:
                out = out + t.coefficient.derivative(at, derivative) * t.matrix
        return sp.csr_matrix(out)


def _abaqus(path: Path) -> list[tuple[int, int, int, int, float]] | None:
    """The entries of an Abaqus matrix-output file, or None if it is not one."""
    rows = []
    with open(path, encoding="utf-8", errors="replace") as f:
        for line in f:
            text = line.strip()
            if not text or text.startswith("**"):
                continue
            if text.startswith("%"):
                return None  # MatrixMarket
            fields = [v for v in text.replace(",", " ").split() if v]
            if len(fields) != 5:
                return None
            try:
                rows.append((int(fields[0]), int(fields[1]), int(fields[2]), int(fields[3]), float(fields[4])))
            except ValueError:
                return None
    return rows or None


def _from_abaqus(rows, index: dict, symmetric: bool) -> sp.csr_matrix:
    i = np.array([index[(r[0], r[1])] for r in rows])
    j = np.array([index[(r[2], r[3])] for r in rows])
    v = np.array([r[4] for r in rows])
    n = len(index)
    a = sp.coo_matrix((v, (i, j)), shape=(n, n)).tocsr()
    if symmetric and (np.all(i >= j) or np.all(i <= j)):  # one triangle: Abaqus' symmetric form
        a = a + sp.triu(a, 1).T + sp.tril(a, -1).T
    return sp.csr_matrix(a)


def read_matrix(path: Path, variable: str | None = None) -> sp.csr_matrix:
    """A matrix file in any of the module's formats but the Abaqus one (which needs its
    model's DOF numbering: :func:`load_foreign_model`), as CSR.

    Raises
    ------
    ValueError
        The file holds no matrix this reader can use (the message says why).
    """
    suffix = path.suffix.lower()
    if suffix == ".mtx":
        return sp.csr_matrix(sio.mmread(str(path)))
    if suffix == ".mat":
        data = {k: v for k, v in sio.loadmat(str(path)).items() if not k.startswith("__")}
        if variable is None:
            if len(data) != 1:
                raise ValueError(f"holds {sorted(data)}: name one as variable = \"...\"")
            variable = next(iter(data))
        if variable not in data:
            raise ValueError(f"has no variable {variable!r} (it holds {sorted(data)})")
        return sp.csr_matrix(data[variable])
    if suffix in (".rb", ".hb"):
        return sp.csr_matrix(sio.hb_read(str(path)))
    if suffix == ".npz":
        try:
            return sp.csr_matrix(sp.load_npz(str(path)))
        except (ValueError, KeyError):
            with np.load(str(path)) as d:
                if len(d.files) != 1:
                    raise ValueError(f"holds {d.files}: expected a scipy.sparse.save_npz file or one array") from None
                return sp.csr_matrix(d[d.files[0]])
    raise ValueError(f"extension {path.suffix!r}: expected .mtx, .mat, .rb, .hb or .npz")


def _term_spec(section: str, name: str, spec, base: Path) -> tuple[Path, str | None, str, bool]:
    where = f"[{section}] {name}"
    if isinstance(spec, str):
        return base / spec, None, "1", True
    if not isinstance(spec, dict) or "file" not in spec:
        raise ForeignModelError(f"{where}: expected a file name or a table with file = \"...\"")
    extra = sorted(set(spec) - {"file", "variable", "coefficient", "symmetric"})
    if extra:
        raise ForeignModelError(f"{where}: unknown keys {extra} (allowed: file, variable, coefficient, symmetric)")
    return (base / str(spec["file"]), spec.get("variable"), str(spec.get("coefficient", "1")),
            bool(spec.get("symmetric", True)))


def is_model_file(path: str | Path) -> bool:
    """Whether ``path`` is a model file (a TOML with a ``[mass]`` table) rather than a case file."""
    path = Path(path)
    if path.suffix.lower() != ".toml":
        return False
    try:
        return isinstance(tomllib.loads(path.read_text(encoding="utf-8")).get("mass"), dict)
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return False


def load_foreign_model(path: str | Path) -> ForeignModel:
    """Read a model file (module docstring) and every matrix it names.

    Raises
    ------
    ForeignModelError
        Naming the term and the file of what cannot be used.
    """
    path = Path(path)
    try:
        doc = tomllib.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise ForeignModelError(f"{path}: not a readable model file ({exc})") from None
    unknown = sorted(set(doc) - {"parameters", *SECTIONS})
    if unknown:
        raise ForeignModelError(f"{path}: unknown sections {unknown} (allowed: parameters, {', '.join(SECTIONS)})")
    parameters = {}
    for name, value in doc.get("parameters", {}).items():
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ForeignModelError(f"{path}: [parameters] {name} = {value!r}: must be a finite number")
        parameters[str(name)] = float(value)
    if not doc.get("mass"):
        raise ForeignModelError(f"{path}: no [mass] term: a model needs its mass matrix")
    base = path.parent
    specs = {s: {n: _term_spec(s, n, v, base) for n, v in doc.get(s, {}).items()} for s in SECTIONS}
    abaqus = {}
    for s in SECTIONS:
        for n, (file, _, _, _) in specs[s].items():
            if not file.is_file():
                raise ForeignModelError(f"[{s}] {n}: {file}: no such file")
            if file.suffix.lower() == ".mtx":
                rows = _abaqus(file)
                if rows is not None:
                    abaqus[(s, n)] = rows
    index = {dof: k for k, dof in enumerate(sorted({(r[a], r[a + 1]) for rows in abaqus.values()
                                                    for r in rows for a in (0, 2)}))}
    sections, size = {}, None
    for s in SECTIONS:
        terms = []
        for n, (file, variable, text, symmetric) in specs[s].items():
            where = f"[{s}] {n} ({file})"
            try:
                coefficient = Coefficient(text)
            except ValueError as exc:
                raise ForeignModelError(f"[{s}] {n}: coefficient {exc}") from None
            missing = [p for p in coefficient.parameters if p not in parameters]
            if missing:
                raise ForeignModelError(f"[{s}] {n}: coefficient {text!r} uses {missing}, not in [parameters]")
            try:
                a = (_from_abaqus(abaqus[(s, n)], index, symmetric) if (s, n) in abaqus
                     else read_matrix(file, variable))
            except (ValueError, OSError) as exc:
                raise ForeignModelError(f"{where}: {exc}") from None
            if a.shape[0] != a.shape[1]:
                raise ForeignModelError(f"{where}: not square ({a.shape[0]} x {a.shape[1]})")
            if size is not None and a.shape[0] != size[0]:
                raise ForeignModelError(f"{where}: {a.shape[0]} x {a.shape[1]}, but {size[1]} is "
                                        f"{size[0]} x {size[0]}")
            size = size or (a.shape[0], f"[{s}] {n}")
            if not np.all(np.isfinite(a.data)):
                raise ForeignModelError(f"{where}: NaN or infinite entries")
            terms.append(MatrixTerm(n, a, coefficient, file))
        sections[s] = tuple(terms)
    return ForeignModel(parameters, sections["mass"], sections["damping"], sections["stiffness"], path)
