"""The trajectory at the sample times: body twist and its rate, (A1)–(A3).

A trajectory gives the pose (x, y, ψ) and its world-frame derivatives; the allocation needs
the body twist ν and ν̇ (the derivative of its body components) at strictly increasing,
finite sample times. Time-major arrays, ``(N,)`` and ``(N, 3)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from mecanum.errors import ConfigError, DomainError, ShapeError
from mecanum.frames import world_to_body
from mecanum.trajectory import Trajectory


def _sample_times(t: Any) -> np.ndarray:
    times = np.asarray(t, dtype=float)
    if times.ndim == 0:
        times = times.reshape(1)
    if times.ndim != 1 or times.size == 0:
        raise ShapeError(f"t must be a non-empty 1-D array of times, got shape {times.shape}")
    if not np.all(np.isfinite(times)):
        bad = times[~np.isfinite(times)][0]
        raise DomainError(f"t must be finite, got t = {float(bad)} s")
    steps = np.diff(times)
    if np.any(steps <= 0):
        i = int(np.argmax(steps <= 0)) + 1
        raise DomainError(
            f"t must be strictly increasing: t[{i}] = {float(times[i])!r} s follows "
            f"t[{i - 1}] = {float(times[i - 1])!r} s"
        )
    return times


@dataclass(frozen=True, slots=True)
class _Motion:
    """The trajectory at the sample times, world and body frame."""

    t: np.ndarray
    pose: np.ndarray
    velocity_world: np.ndarray
    acceleration_world: np.ndarray
    twist_body: np.ndarray
    twist_body_dot: np.ndarray


def _body_motion(trajectory: Trajectory, times: np.ndarray) -> _Motion:
    """(A1), (A2): body twist and its rate from the world-frame derivatives of the pose."""
    if not isinstance(trajectory, Trajectory):
        raise ConfigError(
            f"trajectory must be a mecanum.trajectory.Trajectory, got {type(trajectory).__name__}"
        )
    pose = trajectory.pose(times)
    vel = trajectory.velocity(times)
    acc = trajectory.acceleration(times)
    for what, arr in (("pose", pose), ("velocity", vel), ("acceleration", acc)):
        bad = ~np.all(np.isfinite(arr), axis=-1)
        if np.any(bad):
            raise DomainError(
                f"the trajectory's {what} is not finite at t = {float(times[np.argmax(bad)])!r} s: "
                "inverse dynamics needs a trajectory twice differentiable at every sample"
            )
    psi = pose[:, 2]
    nu = world_to_body(vel, psi)
    nu_dot = world_to_body(acc, psi)
    # (A2): (ẍ, ÿ) = R(ψ)(v̇ + ω E v) with E v = (−vy, vx), so v̇ = Rᵀ a − ω E v.
    omega = nu[:, 2]
    nu_dot[:, 0] += omega * nu[:, 1]
    nu_dot[:, 1] -= omega * nu[:, 0]
    return _Motion(
        t=times,
        pose=pose,
        velocity_world=vel,
        acceleration_world=acc,
        twist_body=nu,
        twist_body_dot=nu_dot,
    )
