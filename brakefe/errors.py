"""The base of every error a user can cause with an input: its message names the offending field,
file or option and what is allowed, and the CLI prints it as ``brakefe: error: ...`` (exit 2)."""

from __future__ import annotations

__all__ = ["BrakefeError"]


class BrakefeError(Exception):
    """An input brakefe cannot use; the message says which and why."""
