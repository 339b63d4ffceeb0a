"""Plain-float pieces of the estimators: the SE(2) step, pose algebra, wheel solvers.

The estimators are called once per control period (50–200 Hz) with a handful of numbers;
at that size numpy's per-call overhead (~1 µs per call) is most of the cost, so the
per-update work is written in plain Python floats here, and tests tie it to the array
functions of :mod:`mecanum.frames` and :mod:`mecanum.kinematics` to round-off.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from mecanum.errors import DomainError, InputError, ShapeError, SingularConfigurationError
from mecanum.kinematics import KinematicModel

Pose = tuple[float, float, float]
_SMALL = 1e-4  # |Δψ| below which the series of se2_exp are used (as mecanum.frames does)


def exp_step(x: float, y: float, psi: float, dx: float, dy: float, dth: float) -> Pose:
    """The pose (x, y, ψ) moved by the body-frame increment (dx, dy, dθ), (K11)."""
    if abs(dth) < _SMALL:
        t2 = dth * dth
        a = 1.0 - t2 / 6.0 + t2 * t2 / 120.0
        b = dth / 2.0 - dth * t2 / 24.0 + dth * t2 * t2 / 720.0
    else:
        a = math.sin(dth) / dth
        b = 2.0 * math.sin(0.5 * dth) ** 2 / dth
    ex, ey = a * dx - b * dy, b * dx + a * dy
    c, s = math.cos(psi), math.sin(psi)
    return x + c * ex - s * ey, y + s * ex + c * ey, psi + dth


def log_between(a: Pose, b: Pose) -> Pose:
    """The body-frame increment that takes pose a to pose b (heading difference wrapped)."""
    c, s = math.cos(a[2]), math.sin(a[2])
    ddx, ddy = b[0] - a[0], b[1] - a[1]
    px, py = c * ddx + s * ddy, -s * ddx + c * ddy
    th = math.remainder(b[2] - a[2], 2.0 * math.pi)
    if abs(th) < _SMALL:
        t2 = th * th
        ca = 1.0 - t2 / 6.0 + t2 * t2 / 120.0
        cb = th / 2.0 - th * t2 / 24.0
    else:
        ca = math.sin(th) / th
        cb = 2.0 * math.sin(0.5 * th) ** 2 / th
    det = ca * ca + cb * cb
    return (ca * px + cb * py) / det, (-cb * px + ca * py) / det, th


def compose(a: Pose, b: Pose) -> Pose:
    """a ∘ b."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], a[2] + b[2]


def relative(b: Pose, a: Pose) -> Pose:
    """b relative to a: a⁻¹ ∘ b."""
    c, s = math.cos(a[2]), math.sin(a[2])
    dx, dy = b[0] - a[0], b[1] - a[1]
    return c * dx + s * dy, -s * dx + c * dy, b[2] - a[2]


def interpolate(a: Pose, b: Pose, frac: float) -> Pose:
    """The pose a fraction of the way from a to b along the constant twist (WPILib's)."""
    if frac <= 0.0:
        return a
    if frac >= 1.0:
        return b
    dx, dy, dth = log_between(a, b)
    return exp_step(a[0], a[1], a[2], dx * frac, dy * frac, dth * frac)


class WheelSolvers:
    """Least-squares twist solvers of one robot, per set of wheels used, as float rows.

    ``rows(known)`` gives the three rows of P ((K6)/(K7)) over all n wheels (zeros in the
    columns of the wheels left out), so that the twist of wheel increments d is
    ``sum(p * d_i)`` without picking the known entries first.
    """

    def __init__(self, model: KinematicModel) -> None:
        self.model = model
        self.n = model.n_wheels
        self._rows: dict[tuple[int, ...], tuple[tuple[float, ...], ...]] = {}
        self.all = self.rows(tuple(range(self.n)))

    def solvable(self, known: tuple[int, ...]) -> bool:
        """Whether these wheels determine the motion ((K6) is not singular)."""
        if known in self._rows:
            return True
        try:
            self.rows(known)
        except SingularConfigurationError:
            return False
        return True

    def rows(self, known: tuple[int, ...]) -> tuple[tuple[float, ...], ...]:
        cached = self._rows.get(known)
        if cached is None:
            P = self.model.solver(known)
            full = np.zeros((3, self.n))
            full[:, list(known)] = P
            cached = tuple(tuple(float(v) for v in row) for row in full)
            self._rows[known] = cached
        return cached


def wheel_tuple(name: str, values, n: int) -> tuple[float, ...]:
    """``values`` as n finite floats, or a ShapeError / DomainError naming ``name``."""
    try:
        out = tuple(map(float, values))
    except TypeError:
        raise ShapeError(f"{name} must be {n} wheel angles [rad], got {values!r}") from None
    except ValueError as exc:
        raise DomainError(f"{name}: {exc}") from None
    if len(out) != n:
        raise ShapeError(f"{name} must have {n} entries (one per wheel), got {len(out)}")
    if not all(map(math.isfinite, out)):
        raise DomainError(f"{name} must be finite, got {out}")
    return out


def gyro_float(name: str, value) -> float | None:
    """A gyro angle as a finite float, or None."""
    if value is None:
        return None
    try:
        g = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number [rad], got {value!r}") from None
    if not math.isfinite(g):
        raise DomainError(f"{name} must be finite, got {g}")
    return g


def pose_tuple(name: str, pose) -> Pose:
    """A pose (a Pose2d or 3 numbers) as three finite floats."""
    from mecanum.frames import Pose2d

    if isinstance(pose, Pose2d):
        return pose.x, pose.y, pose.psi
    try:
        p = tuple(float(v) for v in pose)
    except (TypeError, ValueError):
        raise ShapeError(
            f"{name} must be a Pose2d or 3 numbers (x, y, psi), got {pose!r}"
        ) from None
    if len(p) != 3:
        raise ShapeError(f"{name} must be 3 numbers (x, y, psi), got {len(p)}")
    if not all(map(math.isfinite, p)):
        raise DomainError(f"{name} must be finite, got {p}")
    return p


def known_tuple(known: Sequence[int] | None, n: int) -> tuple[int, ...]:
    """0-based wheels to use (all by default), sorted and checked."""
    if known is None:
        return tuple(range(n))
    idx = tuple(sorted(int(k) for k in known))
    if any(not 0 <= k < n for k in idx) or len(set(idx)) != len(idx):
        raise InputError(f"known wheels must be distinct 0-based indices below {n}, got {known}")
    return idx
