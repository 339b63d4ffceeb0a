"""Planar frames: rotations between the world frame W and the body frame B.

Conventions (``docs/conventions.md``): W fixed, B at the centre of mass G with
x forward and y left; the heading ψ is the angle of B's x axis in W,
counter-clockwise positive. ``R(ψ)`` maps body components to world components.
All functions broadcast over leading axes; components are last.
"""

from __future__ import annotations

import numpy as np

from mecanum._validation import as_float_array

__all__ = ["body_to_world", "se2_exp", "se2_log", "world_to_body", "wrap_angle"]


def world_to_body(velocity_world, psi) -> np.ndarray:
    """Body-frame twist (vx, vy, ω) from world-frame velocity (ẋ, ẏ, ψ̇) at heading ψ.

    Parameters
    ----------
    velocity_world : array_like, shape (..., 3)
        (ẋ [m/s], ẏ [m/s], ψ̇ [rad/s]).
    psi : array_like, shape (...)
        Heading ψ [rad], broadcast against the leading axes.

    Returns
    -------
    ndarray, shape (..., 3)
        (vx, vy, ω): vx = cos ψ ẋ + sin ψ ẏ, vy = −sin ψ ẋ + cos ψ ẏ, ω = ψ̇.

    Examples
    --------
    >>> world_to_body([0.0, 1.0, 0.5], np.pi / 2).round(12)
    array([1. , 0. , 0.5])
    """
    v = as_float_array("velocity_world", velocity_world, 3)
    psi = np.asarray(psi, dtype=float)
    c, s = np.cos(psi), np.sin(psi)
    out = np.empty(np.broadcast_shapes(v.shape, (*psi.shape, 3)))
    out[..., 0] = c * v[..., 0] + s * v[..., 1]
    out[..., 1] = -s * v[..., 0] + c * v[..., 1]
    out[..., 2] = v[..., 2]
    return out


def body_to_world(twist_body, psi) -> np.ndarray:
    """World-frame velocity (ẋ, ẏ, ψ̇) from body-frame twist (vx, vy, ω) at heading ψ.

    The inverse of :func:`world_to_body`; same shapes and units.

    Examples
    --------
    >>> body_to_world([1.0, 0.0, 0.5], np.pi / 2).round(12)
    array([0. , 1. , 0.5])
    """
    v = as_float_array("twist_body", twist_body, 3)
    psi = np.asarray(psi, dtype=float)
    c, s = np.cos(psi), np.sin(psi)
    out = np.empty(np.broadcast_shapes(v.shape, (*psi.shape, 3)))
    out[..., 0] = c * v[..., 0] - s * v[..., 1]
    out[..., 1] = s * v[..., 0] + c * v[..., 1]
    out[..., 2] = v[..., 2]
    return out


def se2_exp(increment_body) -> np.ndarray:
    """Pose change in the starting body frame after a constant twist over a unit time.

    The SE(2) exponential (``docs/theory/kinematics.md`` (K11)): for a body-frame
    increment (Δx_B, Δy_B, Δθ) held constant over the step,

    .. math:: \\Delta p = \\begin{bmatrix} \\tfrac{\\sin Δθ}{Δθ} & -\\tfrac{1-\\cos Δθ}{Δθ}\\\\
              \\tfrac{1-\\cos Δθ}{Δθ} & \\tfrac{\\sin Δθ}{Δθ}\\end{bmatrix} (Δx_B, Δy_B)

    with Taylor series below |Δθ| = 1e-4 (error < 1e-17 relative).

    Parameters
    ----------
    increment_body : array_like, shape (..., 3)
        (Δx_B [m], Δy_B [m], Δθ [rad]) = twist × step.

    Returns
    -------
    ndarray, shape (..., 3)
        Displacement (Δx, Δy) in the frame at the start of the step, and Δθ.

    Examples
    --------
    >>> se2_exp([np.pi / 2, 0.0, np.pi / 2]).round(12)  # a quarter circle of radius 1
    array([1.        , 1.        , 1.57079633])
    """
    inc = as_float_array("increment_body", increment_body, 3)
    dth = inc[..., 2]
    small = np.abs(dth) < 1e-4
    safe = np.where(small, 1.0, dth)
    th2 = dth * dth
    a = np.where(small, 1.0 - th2 / 6.0 + th2 * th2 / 120.0, np.sin(safe) / safe)
    # 1 − cos Δθ = 2 sin²(Δθ/2) avoids the cancellation of the textbook form.
    b = np.where(small, dth / 2.0 - dth * th2 / 24.0 + dth * th2 * th2 / 720.0,
                 2.0 * np.sin(0.5 * safe) ** 2 / safe)
    out = np.empty_like(inc)
    out[..., 0] = a * inc[..., 0] - b * inc[..., 1]
    out[..., 1] = b * inc[..., 0] + a * inc[..., 1]
    out[..., 2] = dth
    return out


def se2_log(increment) -> np.ndarray:
    """The body twist × time that :func:`se2_exp` maps to a pose change: its inverse.

    For a pose change (Δx, Δy, Δθ) in the frame at the start of a step, the
    body-frame increment (Δx_B, Δy_B, Δθ) that, held constant over the step, produces
    it ((K11) inverted: the 2×2 block of :func:`se2_exp` solved for (Δx_B, Δy_B)), with
    Taylor series below |Δθ| = 1e-4.

    Parameters
    ----------
    increment : array_like, shape (..., 3)
        Pose change (Δx [m], Δy [m], Δθ [rad]) in the frame at the start of the step.

    Returns
    -------
    ndarray, shape (..., 3)
        (Δx_B [m], Δy_B [m], Δθ [rad]) with ``se2_exp(se2_log(p)) == p`` (to round-off).

    Examples
    --------
    >>> se2_log(se2_exp([0.3, -0.1, 0.7])).round(12)
    array([ 0.3, -0.1,  0.7])
    >>> se2_log([1.0, 1.0, np.pi / 2]).round(12)        # a quarter circle of radius 1
    array([1.57079633, 0.        , 1.57079633])
    """
    p = np.asarray(increment, dtype=float)
    th = p[..., 2]
    small = np.abs(th) < 1e-4
    safe = np.where(small, 1.0, th)
    th2 = th * th
    a = np.where(small, 1.0 - th2 / 6.0 + th2 * th2 / 120.0, np.sin(safe) / safe)
    b = np.where(small, th / 2.0 - th * th2 / 24.0, 2.0 * np.sin(0.5 * safe) ** 2 / safe)
    det = a * a + b * b
    out = np.empty_like(p)
    out[..., 0] = (a * p[..., 0] + b * p[..., 1]) / det
    out[..., 1] = (-b * p[..., 0] + a * p[..., 1]) / det
    out[..., 2] = th
    return out


def wrap_angle(angle) -> np.ndarray:
    """Angle wrapped to [−π, π).

    Examples
    --------
    >>> float(wrap_angle(3 * np.pi / 2).round(12))
    -1.570796326795
    """
    return (np.asarray(angle, dtype=float) + np.pi) % (2 * np.pi) - np.pi
