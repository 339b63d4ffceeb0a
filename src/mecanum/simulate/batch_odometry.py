"""Odometry of many wheel-angle logs at once: the exact SE(2) exponential of (K11), vectorised.

The kinematic counterpart of :func:`mecanum.simulate.batch.simulate_batch` (and re-exported
there): B logs of sampled wheel angles integrated in one pass of numpy (no compiled loop).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from mecanum.errors import ConfigError, ShapeError
from mecanum.frames import body_to_world, se2_exp
from mecanum.geometry import RobotSpec
from mecanum.kinematics import KinematicModel

__all__ = ["odometry_batch"]


def _per_robot(name: str, value, width: int, count: int) -> np.ndarray:
    """``value`` of shape (width,) or (count, width) as (count, width)."""
    a = np.asarray(value, dtype=float)
    if a.shape in ((width,), (1, width)):
        a = np.broadcast_to(a.reshape(width), (count, width))
    if a.shape != (count, width):
        raise ShapeError(
            f"{name} must have shape ({width},) or ({count}, {width}), got {np.shape(value)}"
        )
    if not np.all(np.isfinite(a)):
        raise ConfigError(f"{name} must be finite")
    return a


def odometry_batch(robot: RobotSpec, t, wheel_angles, *, initial_pose=(0.0, 0.0, 0.0),
                   known: Sequence[int] | None = None) -> np.ndarray:  # fmt: skip
    """Poses of B wheel-angle logs at once, as :func:`mecanum.simulate.odometry` does one, (K11).

    Between samples the body twist is constant: Δν = P Δφ_K (least squares over the known
    wheels, all by default) and the pose advances by the SE(2) exponential of Δν in the body
    frame at the start of the interval — exact for piecewise-constant wheel rates.

    Parameters
    ----------
    robot : RobotSpec
    t : array_like, shape (N,)
        Sample times [s], strictly increasing, shared by the B logs.
    wheel_angles : array_like, shape (B, N, n)
        Encoder angles φ_i [rad] of each log.
    initial_pose : shape (3,) or (B, 3)
        (x0 [m], y0 [m], ψ0 [rad]).
    known : sequence of int, optional
        0-based wheels to use; default all.

    Returns
    -------
    ndarray, shape (B, N, 3)
        (x, y, ψ) in the world frame.

    Raises
    ------
    ShapeError, ConfigError
        Wrong shapes, or times that do not increase (naming the sample).

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> phi = np.outer([0.0, 1.0, 2.0], [10.0] * 4)[None] * np.array([1.0, 2.0])[:, None, None]
    >>> odometry_batch(preset("thesis"), [0.0, 1.0, 2.0], phi)[:, -1].round(12) + 0.0
    array([[0.2, 0. , 0. ],
           [0.4, 0. , 0. ]])
    """
    model = KinematicModel.of(robot)
    tt = np.asarray(t, dtype=float)
    phi = np.asarray(wheel_angles, dtype=float)
    if tt.ndim != 1 or tt.size < 2:
        raise ShapeError(f"t must have shape (N,) with N >= 2, got {tt.shape}")
    if phi.ndim != 3 or phi.shape[1:] != (tt.size, model.n_wheels):
        raise ShapeError(
            f"wheel_angles must have shape (B, {tt.size}, {model.n_wheels}), got {phi.shape}"
        )
    if not np.all(np.diff(tt) > 0):
        bad = int(np.argmax(np.diff(tt) <= 0)) + 1
        raise ConfigError(
            f"t must be strictly increasing; sample {bad} is at {tt[bad]} s after {tt[bad - 1]} s"
        )
    count = phi.shape[0]
    pose0 = _per_robot("initial_pose", initial_pose, 3, count)
    idx = tuple(range(model.n_wheels)) if known is None else tuple(known)
    inc = model.forward(np.diff(phi, axis=1)[:, :, list(idx)], idx).twist_body  # (B, N-1, 3)
    psi = pose0[:, 2:3] + np.concatenate([np.zeros((count, 1)), np.cumsum(inc[..., 2], axis=1)],
                                         axis=1)  # fmt: skip
    dp_world = body_to_world(se2_exp(inc), psi[:, :-1])
    pose = np.empty((count, tt.size, 3))
    pose[:, 0] = pose0
    pose[:, 1:, :2] = pose0[:, None, :2] + np.cumsum(dp_world[..., :2], axis=1)
    pose[:, :, 2] = psi
    return pose
