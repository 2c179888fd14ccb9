"""Argument validation shared by the whole package.

Every check raises ``ValueError`` naming the argument, the allowed range
(with its SI unit where it has one) and the value it got, and returns the
value converted (float, int or a float array).
"""
import math

import numpy as np


def shown(value) -> str:
    """``repr(value)``, shortened to 80 characters for messages."""
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def positive(name: str, value, unit: str, allow_zero: bool = False) -> float:
    """``value`` as a finite float > 0 (>= 0 with ``allow_zero``) [unit]."""
    if isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be a real number [{unit}], got {shown(value)}")
    try:
        x = float(value)
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f"{name} must be a real number [{unit}], got {shown(value)}") from None
    if not (math.isfinite(x) and (x >= 0.0 if allow_zero else x > 0.0)):
        bound = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{name} must be finite and {bound} [{unit}], got {shown(value)}")
    return x


def count(name: str, value, low: int, high=None, high_label=None) -> int:
    """``value`` as an int >= ``low`` (and <= ``high`` if given); bools are refused.

    ``high_label`` spells ``high`` in the message (e.g. ``"2**63 - 1"``).
    """
    ok = not isinstance(value, (bool, np.bool_)) and isinstance(value, (int, np.integer)) \
        and value >= low and (high is None or value <= high)
    if not ok:
        top = high if high_label is None else high_label
        what = f">= {low}" if high is None else f"in [{low}, {top}]"
        raise ValueError(f"{name} must be an integer {what}, got {shown(value)}")
    return int(value)


def vector(name: str, value, dim: int, nonzero: bool = False) -> np.ndarray:
    """``value`` as ``dim`` finite floats (not all zero with ``nonzero``)."""
    try:
        v = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a sequence of {dim} numbers, got {shown(value)}") from None
    if v.shape != (dim,) or not np.all(np.isfinite(v)):
        raise ValueError(f"{name} must be {dim} finite numbers, got {shown(value)}")
    if nonzero and not np.any(v != 0.0):
        raise ValueError(f"{name} must be a non-zero vector, got {shown(value)}")
    return v


def finite_array(name: str, value, size: int) -> np.ndarray:
    """``value`` as a new finite float array of shape (size,)."""
    try:
        x = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a finite array of shape ({size},)") from None
    if x.shape != (size,) or not np.all(np.isfinite(x)):
        raise ValueError(f"{name} must be a finite array of shape ({size},), "
                         f"got shape {x.shape}")
    return x
