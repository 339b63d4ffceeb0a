"""Checks shared by the specs: each returns a list of problems, never raises.

Messages use the public vocabulary of the robot file (``radius_m``,
``roller_angle_deg``), so the same text serves a Python user and a file user.
"""

from __future__ import annotations

import math

import numpy as np

from mecanum.errors import ShapeError

__all__ = ["as_float_array", "check_finite", "check_nonnegative", "check_positive"]


def check_finite(key: str, value: float) -> list[str]:
    """Problems of ``value`` as a finite real number."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return [f"{key} must be a number, got {value!r}"]
    if not math.isfinite(value):
        return [f"{key} must be finite, got {value}"]
    return []


def check_positive(key: str, value: float) -> list[str]:
    """Problems of ``value`` as a finite number > 0."""
    problems = check_finite(key, value)
    if not problems and not value > 0:
        problems.append(f"{key} must be > 0, got {value}")
    return problems


def check_nonnegative(key: str, value: float) -> list[str]:
    """Problems of ``value`` as a finite number >= 0."""
    problems = check_finite(key, value)
    if not problems and value < 0:
        problems.append(f"{key} must be >= 0, got {value}")
    return problems


def as_float_array(name: str, value, last: int | None = None) -> np.ndarray:
    """``value`` as a float64 array, checking the size of its last axis.

    Raises
    ------
    ShapeError
        If the last axis does not have ``last`` components.
    """
    array = np.asarray(value, dtype=float)
    if last is not None and (array.ndim == 0 or array.shape[-1] != last):
        raise ShapeError(f"{name} must have shape (..., {last}), got {array.shape}")
    return array
