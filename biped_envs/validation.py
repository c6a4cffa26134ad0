"""Argument checks that fail at construction with the parameter, the value and what is allowed."""

from __future__ import annotations

import math
from typing import Any, Iterable

import numpy as np


def check_choice(name: str, value: Any, allowed: Iterable[Any]) -> Any:
    """Return ``value`` if it is one of ``allowed``, else raise ``ValueError`` naming all three."""
    allowed = tuple(allowed)
    if value not in allowed:
        raise ValueError(f"{name}={value!r} is not allowed; choose one of {', '.join(map(repr, allowed))}")
    return value


def check_real(name: str, value: Any, *, low: float | None = None, high: float | None = None,
               low_open: bool = False) -> float:
    """Return ``value`` as a finite float within [low, high] (``low_open``: low excluded)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise TypeError(f"{name}={value!r} must be a real number, got {type(value).__name__}")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name}={value!r} must be finite")
    if low is not None and (value <= low if low_open else value < low):
        bound = ">" if low_open else ">="
        raise ValueError(f"{name}={value!r} must be {bound} {low}")
    if high is not None and value > high:
        raise ValueError(f"{name}={value!r} must be <= {high}")
    return value


def check_positive(name: str, value: Any) -> float:
    """A finite real number strictly greater than zero (masses, lengths, time steps)."""
    return check_real(name, value, low=0.0, low_open=True)


def check_int(name: str, value: Any, *, low: int | None = None) -> int:
    """An integer (Python or NumPy, not a bool) of at least ``low``, returned as a Python int."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name}={value!r} must be an integer, got {type(value).__name__}")
    value = int(value)
    if low is not None and value < low:
        raise ValueError(f"{name}={value!r} must be >= {low}")
    return value


def check_bool(name: str, value: Any) -> bool:
    if not isinstance(value, bool):
        raise TypeError(f"{name}={value!r} must be a bool, got {type(value).__name__}")
    return value


def check_kwargs(owner: str, given: Iterable[str], allowed: Iterable[str]) -> None:
    """Reject unknown keyword arguments naming them and listing the allowed ones."""
    allowed = sorted(allowed)
    unknown = sorted(set(given) - set(allowed))
    if unknown:
        raise TypeError(f"{owner}: unknown argument(s) {', '.join(unknown)}; allowed: {', '.join(allowed)}")
