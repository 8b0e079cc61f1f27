"""Public names of a package, imported on first use (PEP 562), so ``import brakefe.<package>``
stays light and the flat namespace creates no import circle."""

from __future__ import annotations

import importlib
import sys
from typing import Callable


def lazy_exports(package: str, names: dict[str, str]) -> tuple[Callable[[str], object], Callable[[], list[str]]]:
    """``__getattr__`` and ``__dir__`` for ``package`` that import each public name of
    ``names`` (name -> module, relative to ``package``) when first used."""

    def getattr_(name: str) -> object:
        if name in names:
            return getattr(importlib.import_module(f"{package}.{names[name]}"), name)
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def dir_() -> list[str]:
        return sorted(set(names) | set(vars(sys.modules[package])))

    return getattr_, dir_
