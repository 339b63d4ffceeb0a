"""Planar frames: rotations between the world frame W and the body frame B, and poses.

Conventions (``docs/conventions.md``): W fixed, B at the centre of mass G with
x forward and y left; the heading ψ is the angle of B's x axis in W,
counter-clockwise positive. ``R(ψ)`` maps body components to world components.
All functions broadcast over leading axes; components are last.
"""

from __future__ import annotations

import math

import numpy as np

from mecanum._validation import as_float_array
from mecanum.errors import DomainError, ShapeError

__all__ = ["Pose2d", "body_to_world", "se2_exp", "se2_log", "world_to_body", "wrap_angle"]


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
    b = np.where(
        small,
        dth / 2.0 - dth * th2 / 24.0 + dth * th2 * th2 / 720.0,
        2.0 * np.sin(0.5 * safe) ** 2 / safe,
    )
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


class Pose2d:
    """A planar pose (x, y, ψ): a frozen value type with the SE(2) group operations.

    The pose of a frame F in a frame A: F's origin at (x, y) [m] in A and its x axis at
    ψ [rad] from A's, counter-clockwise positive (``docs/conventions.md``, "Poses").
    Written as a homogeneous matrix T = [[R(ψ), (x, y)], [0, 1]]; ψ is kept as given
    (not wrapped), so a pose built from an unwrapped heading keeps it.

    Parameters
    ----------
    x, y : float
        Position [m].
    psi : float
        Heading [rad].

    Notes
    -----
    ``a.compose(b)`` (also ``a @ b``) is T_a T_b: the pose ``b``, given in a's frame,
    expressed in the frame a is given in; ``b.relative_to(a)`` is T_a⁻¹ T_b. The
    exponential :meth:`exp` takes a body-frame increment (Δx, Δy, Δψ) — a twist held for
    a unit time — to the pose it reaches from the identity ((K11) of
    ``docs/theory/kinematics.md``, :func:`se2_exp`); :meth:`log` is its inverse, with
    the heading wrapped to [−π, π) first. Headings are compared as given by ``==``; use
    :meth:`isclose` for a tolerance that compares headings modulo 2π.

    Examples
    --------
    >>> a = Pose2d(1.0, 0.0, np.pi / 2)
    >>> b = Pose2d(1.0, 0.0, 0.0)             # one metre ahead, in a's frame
    >>> (a @ b).as_array().round(12) + 0.0
    array([1.        , 1.        , 1.57079633])
    >>> (a @ b).relative_to(a).isclose(b)
    True
    >>> Pose2d.exp(Pose2d(1.0, 1.0, np.pi / 2).log()).isclose(Pose2d(1.0, 1.0, np.pi / 2))
    True
    """

    __slots__ = ("_psi", "_x", "_y")

    def __init__(self, x: float = 0.0, y: float = 0.0, psi: float = 0.0) -> None:
        values = (float(x), float(y), float(psi))
        if not all(map(np.isfinite, values)):
            raise DomainError(f"Pose2d needs finite x, y, psi, got {values}")
        object.__setattr__(self, "_x", values[0])
        object.__setattr__(self, "_y", values[1])
        object.__setattr__(self, "_psi", values[2])

    def __setattr__(self, name, value):
        raise AttributeError("Pose2d is immutable")

    @classmethod
    def of(cls, pose) -> Pose2d:
        """``pose`` as a Pose2d: a Pose2d itself, or three numbers (x [m], y [m], ψ [rad])."""
        if isinstance(pose, Pose2d):
            return pose
        p = as_float_array("pose", pose, 3)
        if p.shape != (3,):
            raise ShapeError(f"pose must be 3 numbers (x, y, psi), got shape {p.shape}")
        return cls(p[0], p[1], p[2])

    @property
    def x(self) -> float:
        """x [m]."""
        return self._x

    @property
    def y(self) -> float:
        """y [m]."""
        return self._y

    @property
    def psi(self) -> float:
        """ψ [rad], as given (not wrapped)."""
        return self._psi

    def as_array(self) -> np.ndarray:
        """(x [m], y [m], ψ [rad]) as a new ndarray of shape (3,)."""
        return np.array([self._x, self._y, self._psi])

    def __iter__(self):
        return iter((self._x, self._y, self._psi))

    def __repr__(self) -> str:
        return f"Pose2d(x={self._x!r}, y={self._y!r}, psi={self._psi!r})"

    def __eq__(self, other) -> bool:
        if not isinstance(other, Pose2d):
            return NotImplemented
        return (self._x, self._y, self._psi) == (other._x, other._y, other._psi)

    def __hash__(self) -> int:
        return hash((self._x, self._y, self._psi))

    def isclose(self, other, *, atol: float = 1e-9) -> bool:
        """Whether ``other`` is within ``atol`` [m, rad] on each axis, headings modulo 2π."""
        o = Pose2d.of(other)
        dpsi = abs(float(wrap_angle(self._psi - o._psi)))
        return abs(self._x - o._x) <= atol and abs(self._y - o._y) <= atol and dpsi <= atol

    def compose(self, other) -> Pose2d:
        """a ∘ b: ``other`` (in this pose's frame) expressed in the frame this pose is in."""
        b = Pose2d.of(other)
        c, s = math.cos(self._psi), math.sin(self._psi)
        return Pose2d(
            self._x + c * b._x - s * b._y, self._y + s * b._x + c * b._y, self._psi + b._psi
        )

    def __matmul__(self, other) -> Pose2d:
        if not isinstance(other, Pose2d):
            return NotImplemented
        return self.compose(other)

    def inverse(self) -> Pose2d:
        """a⁻¹, with a ∘ a⁻¹ = identity: (−Rᵀ(ψ)(x, y), −ψ)."""
        c, s = math.cos(self._psi), math.sin(self._psi)
        return Pose2d(-c * self._x - s * self._y, s * self._x - c * self._y, -self._psi)

    def relative_to(self, other) -> Pose2d:
        """This pose in the frame of ``other``: other⁻¹ ∘ self."""
        return Pose2d.of(other).inverse().compose(self)

    @classmethod
    def exp(cls, twist_increment) -> Pose2d:
        """The pose reached from the identity by a body-frame increment (Δx, Δy, Δψ).

        The exact SE(2) exponential (:func:`se2_exp`, (K11)): the increment is a body
        twist (vx, vy, ω) times a duration, held constant.

        Parameters
        ----------
        twist_increment : array_like, shape (3,)
            (Δx [m], Δy [m], Δψ [rad]) in the starting body frame.
        """
        inc = as_float_array("twist_increment", twist_increment, 3)
        if inc.shape != (3,):
            raise ShapeError(f"twist_increment must have shape (3,), got {inc.shape}")
        p = se2_exp(inc)
        return cls(p[0], p[1], p[2])

    def log(self) -> np.ndarray:
        """The body-frame increment (Δx, Δy, Δψ) whose :meth:`exp` is this pose, shape (3,).

        The heading is wrapped to [−π, π) first (the exponential's principal branch).
        """
        return se2_log([self._x, self._y, float(wrap_angle(self._psi))])
