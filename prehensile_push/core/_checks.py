"""Input validation shared by the core modules.

Every public entry point of the core rejects NaN/inf and out-of-range inputs with a
``ValueError`` that names the parameter and its unit, so that a bad sample never propagates
into a controller state.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np


def finite(name: str, value: float, unit: str = "") -> float:
    """Return ``value`` as a float; raise ``ValueError`` if it is NaN, infinite or not a number."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number{_u(unit)}, got {value!r}") from None
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite{_u(unit)}, got {v}")
    return v


def positive(name: str, value: float, unit: str = "") -> float:
    v = finite(name, value, unit)
    if v <= 0.0:
        raise ValueError(f"{name} must be > 0{_u(unit)}, got {v}")
    return v


def non_negative(name: str, value: float, unit: str = "") -> float:
    v = finite(name, value, unit)
    if v < 0.0:
        raise ValueError(f"{name} must be >= 0{_u(unit)}, got {v}")
    return v


def vector(name: str, value: Any, size: int, unit: str = "") -> np.ndarray:
    """Return ``value`` as a float array of shape (size,); reject wrong shapes and NaN/inf."""
    try:
        arr = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a {size}-vector{_u(unit)}, got {value!r}") from None
    if arr.shape != (size,):
        raise ValueError(f"{name} must have {size} components{_u(unit)}, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite{_u(unit)}, got {arr.tolist()}")
    return arr


def matrix3(name: str, value: Any) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a 3x3 rotation matrix, got {value!r}") from None
    if arr.shape != (3, 3):
        raise ValueError(f"{name} must be a 3x3 rotation matrix, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite")
    if not np.allclose(arr.T @ arr, np.eye(3), atol=1e-6) or np.linalg.det(arr) < 0.0:
        raise ValueError(f"{name} must be a proper rotation matrix (orthonormal, det +1)")
    return arr


def _u(unit: str) -> str:
    return f" [{unit}]" if unit else ""
