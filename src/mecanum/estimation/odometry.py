"""Stateful dead reckoning from wheel encoders, with or without a gyro: :class:`Odometry`."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from mecanum.errors import InputError
from mecanum.estimation._plain import (
    Pose,
    WheelSolvers,
    exp_step,
    gyro_float,
    known_tuple,
    pose_tuple,
    wheel_tuple,
)
from mecanum.geometry import RobotSpec
from mecanum.kinematics import KinematicModel

__all__ = ["Odometry"]


class Odometry:
    """Dead reckoning: the pose of G from encoder angles, and a gyro when there is one.

    Parameters
    ----------
    robot : RobotSpec
    wheel_angles : array_like, shape (n,)
        Encoder angles φ_i [rad] at the start, wheel order.
    pose : Pose2d or 3 floats, default (0, 0, 0)
        The pose of G in the world frame at the start (x [m], y [m], ψ [rad]).
    gyro_angle : float, optional
        The gyro's yaw angle [rad] at the start (counter-clockwise positive, continuous,
        any offset). Given here, it must be given at every :meth:`update`.

    Notes
    -----
    Each :meth:`update` takes the wheel increments Δφ since the last call to the body
    increment Δν = P Δφ (least squares over all wheels, (K7) of
    ``docs/theory/kinematics.md``; ``known`` picks a subset) and advances the pose by the
    exact SE(2) exponential ((K11), ``docs/theory/estimation.md`` (E1)). With a gyro the
    heading change is the gyro's instead of the wheels' Δψ, and the heading is
    ψ₀ + (gyro − gyro₀), ψ₀ and gyro₀ those of the construction or the last
    :meth:`reset` — WPILib's ``MecanumDriveOdometry`` semantics; the turn of a step is
    the gyro's change modulo 2π, so a gyro that wraps its angle works too (the heading
    then wraps with it).

    Raises
    ------
    ShapeError
        Wheel angles of the wrong length.
    DomainError
        Non-finite angles or pose.
    InputError
        A gyro angle missing where one was given at construction (or the reverse).

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> odo = Odometry(preset("thesis"), [0.0, 0.0, 0.0, 0.0])
    >>> odo.update([10.0, 10.0, 10.0, 10.0]).round(12) + 0.0     # R = 0.01 m: 0.1 m ahead
    array([0.1, 0. , 0. ])
    """

    def __init__(self, robot: RobotSpec, wheel_angles, pose=(0.0, 0.0, 0.0), gyro_angle=None):
        if not isinstance(robot, RobotSpec):
            raise InputError(f"robot must be a RobotSpec, got {type(robot).__name__}")
        self.robot = robot
        self.model = KinematicModel.of(robot)
        self.n_wheels = robot.n_wheels
        self._solvers = WheelSolvers(self.model)
        self._reset(pose, wheel_angles, gyro_angle)

    def _reset(self, pose, wheel_angles, gyro_angle) -> None:
        self._phi = wheel_tuple("wheel_angles", wheel_angles, self.n_wheels)
        self._pose: Pose = pose_tuple("pose", pose)
        self._gyro0 = gyro_float("gyro_angle", gyro_angle)
        self._psi0 = self._pose[2]
        #: The body increment (Δx_B [m], Δy_B [m], Δψ [rad]) of the last update.
        self.increment: Pose = (0.0, 0.0, 0.0)

    def reset(self, pose, wheel_angles, gyro_angle=None) -> None:
        """Start again from ``pose`` with these wheel angles (and gyro angle)."""
        self._reset(pose, wheel_angles, gyro_angle)

    @property
    def pose(self) -> np.ndarray:
        """The current pose (x [m], y [m], ψ [rad]), shape (3,)."""
        return np.array(self._pose)

    @property
    def uses_gyro(self) -> bool:
        """Whether the heading follows a gyro (one was given at construction or reset)."""
        return self._gyro0 is not None

    def update(self, wheel_angles, gyro_angle=None, *, known: Sequence[int] | None = None):
        """Advance to these wheel angles (and gyro angle); return the new pose, shape (3,).

        Parameters
        ----------
        wheel_angles : array_like, shape (n,)
            Encoder angles φ_i [rad] now.
        gyro_angle : float, optional
            The gyro's yaw angle [rad] now; required when one was given at construction.
        known : sequence of int, optional
            0-based wheels the twist is fitted to (default all); e.g. all but a wheel
            known to slip.
        """
        phi = wheel_tuple("wheel_angles", wheel_angles, self.n_wheels)
        gyro = gyro_float("gyro_angle", gyro_angle)
        idx = None if known is None else known_tuple(known, self.n_wheels)
        return np.array(self.advance(phi, gyro, idx))

    def advance(self, phi: tuple[float, ...], gyro: float | None, known=None) -> Pose:
        """:meth:`update` on checked plain floats (the estimators' fast path); a pose tuple."""
        if (gyro is None) != (self._gyro0 is None):
            raise InputError(
                "gyro_angle: give it at every update when it was given at construction or "
                "reset, and never otherwise"
                if gyro is None
                else "gyro_angle given, but the odometry was started without a gyro; "
                "reset it with one"
            )
        rows = self._solvers.all if known is None else self._solvers.rows(known)
        prev = self._phi
        d = list(map(float.__sub__, phi, prev))
        r0, r1, r2 = rows
        dx = sum(map(float.__mul__, r0, d))
        dy = sum(map(float.__mul__, r1, d))
        x, y, psi = self._pose
        if gyro is None:
            dth = sum(map(float.__mul__, r2, d))
            new = exp_step(x, y, psi, dx, dy, dth)
        else:
            heading = self._psi0 + (gyro - self._gyro0)
            # The turn of this step modulo 2π (as WPILib's Rotation2d difference): a gyro
            # that wraps its angle still gives the step its true, small turn.
            dth = math.remainder(heading - psi, 2.0 * math.pi)
            nx, ny, _ = exp_step(x, y, psi, dx, dy, dth)
            new = (nx, ny, heading)
        self._phi = phi
        self._pose = new
        self.increment = (dx, dy, dth)
        return new
