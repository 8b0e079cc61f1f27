"""Arithmetic expressions in named variables, as a case or a model file writes them: numbers,
``+ - * / **``, parentheses, ``pi``, ``sqrt``, ``exp`` -- parsed by :mod:`ast` and evaluated by
walking the tree, never run as Python.

Used for a foreign model's coefficients (:mod:`brakefe.fom.foreign`: functions of its
parameters) and a lining's modulus map (:class:`brakefe.params.LiningGeometry`: a function of
the position on the lining). Values may be numbers or numpy arrays (evaluated elementwise).
"""

from __future__ import annotations

import ast
import cmath
import math
import operator
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Expression"]

#: Names an expression may use besides its variables.
_CONSTANTS = {"pi": math.pi}
_FUNCTIONS = {"sqrt": math.sqrt, "exp": math.exp}
_ARRAY_FUNCTIONS = {"sqrt": np.sqrt, "exp": np.exp}
_COMPLEX_FUNCTIONS = {"sqrt": cmath.sqrt, "exp": cmath.exp}
_BINARY = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Div: operator.truediv,
           ast.Pow: operator.pow}
_UNARY = {ast.UAdd: operator.pos, ast.USub: operator.neg}


@dataclass(frozen=True)
class Expression:
    """An arithmetic expression in named variables.

    Attributes
    ----------
    text
        The expression as written (``"omega**2 - 1"``; ``"1"`` for a constant).
    parameters
        The variable names it uses, sorted.

    Raises
    ------
    ValueError
        On construction, for text that is not such an expression (the message says why).
    """

    text: str
    parameters: tuple[str, ...] = field(init=False)
    _tree_: ast.expr = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        tree = self._tree()
        names = sorted({n.id for n in ast.walk(tree) if isinstance(n, ast.Name)} - set(_CONSTANTS) - set(_FUNCTIONS))
        object.__setattr__(self, "parameters", tuple(names))
        object.__setattr__(self, "_tree_", tree)  # checked once, evaluated at every call

    def _tree(self) -> ast.expr:
        try:
            tree = ast.parse(self.text, mode="eval").body
        except SyntaxError as exc:
            raise ValueError(f"{self.text!r}: not an expression ({exc.msg})") from None
        for node in ast.walk(tree):
            ok = isinstance(node, (ast.BinOp, ast.UnaryOp, ast.Name, ast.Load, *_BINARY, *_UNARY)) or (
                isinstance(node, ast.Constant) and isinstance(node.value, (int, float))
                and not isinstance(node.value, bool)) or (
                isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in _FUNCTIONS
                and len(node.args) == 1 and not node.keywords)
            if not ok:
                raise ValueError(f"{self.text!r}: only numbers, parameters, + - * / **, parentheses, pi, sqrt "
                                 f"and exp are allowed ({ast.dump(node)[:40]}...)")
        return tree

    def _value(self, values: dict, functions: dict):
        """The expression at ``values`` (numbers or arrays, real or complex)."""

        def ev(node: ast.expr):
            if isinstance(node, ast.Constant):
                return float(node.value)
            if isinstance(node, ast.Name):
                return _CONSTANTS[node.id] if node.id in _CONSTANTS else values[node.id]
            if isinstance(node, ast.BinOp):
                return _BINARY[type(node.op)](ev(node.left), ev(node.right))
            if isinstance(node, ast.UnaryOp):
                return _UNARY[type(node.op)](ev(node.operand))
            return functions[node.func.id](ev(node.args[0]))  # an ast.Call, checked in _tree

        return ev(self._tree_)

    def __call__(self, values: dict[str, float]) -> float:
        """The expression at the variables' ``values`` (numbers)."""
        return float(self._value({k: float(v) for k, v in values.items()}, _FUNCTIONS))

    def array(self, values: dict[str, np.ndarray], shape: tuple[int, ...]) -> np.ndarray:
        """The expression at arrays of ``values``, elementwise, broadcast to ``shape``."""
        with np.errstate(all="ignore"):
            out = self._value({k: np.asarray(v, dtype=float) for k, v in values.items()}, _ARRAY_FUNCTIONS)
        return np.broadcast_to(np.asarray(out, dtype=float), shape).copy()

    def derivative(self, values: dict[str, float], name: str) -> float:
        """d expression / d ``name`` at ``values``, by the complex step (Squire & Trapp 1998,
        SIAM Rev. 40): Im c(p + i h) / h with h = 1e-30 max(1, |p|), exact to round-off for these
        analytic expressions (no difference is taken); 0 for a variable it does not use."""
        if name not in self.parameters:
            return 0.0
        h = 1e-30 * max(1.0, abs(float(values[name])))
        at = {k: complex(v) for k, v in values.items()}
        at[name] += 1j * h
        return float(complex(self._value(at, _COMPLEX_FUNCTIONS)).imag / h)
