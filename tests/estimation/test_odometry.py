"""Odometry: WPILib's MecanumDriveOdometry tests ported, and agreement with the batch odometry."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from wpilib_robots import wpilib_robot
from wpimath.geometry import Pose2d as WPose2d
from wpimath.geometry import Rotation2d, Translation2d
from wpimath.kinematics import ChassisSpeeds, MecanumDriveKinematics
from wpimath.trajectory import TrajectoryConfig, TrajectoryGenerator

from mecanum.errors import DomainError, InputError, ShapeError
from mecanum.estimation import Odometry
from mecanum.frames import Pose2d
from mecanum.geometry import preset
from mecanum.simulate import odometry as batch_odometry

#: The tolerance WPILib's own tests use on these cases (4-digit wheel distances).
WPILIB_TOL = 0.01
#: Two implementations of the same SE(2) steps in float64 over 400 steps: round-off only.
ROUND_OFF = dict(rtol=0, atol=1e-10)

SQUARE = wpilib_robot((12, 12), (12, -12), (-12, 12), (-12, -12))
SKEWED = wpilib_robot((1, 1), (1, -1), (-1, -1), (-1, 1))


def test_wpilib_robot_is_wpilibs_kinematics():
    k = MecanumDriveKinematics(
        Translation2d(1, 1), Translation2d(1, -1), Translation2d(-1, -1), Translation2d(-1, 1)
    )
    from mecanum.kinematics import KinematicModel

    model = KinematicModel(SKEWED)
    for twist in np.random.default_rng(3).uniform(-2, 2, (20, 3)):
        w = k.toWheelSpeeds(ChassisSpeeds(*twist))
        ours = model.inverse(twist)
        assert_allclose(ours, [w.frontLeft, w.frontRight, w.rearLeft, w.rearRight], atol=1e-12)


def test_multiple_consecutive_updates_do_not_move():
    odo = Odometry(SQUARE, [0.0] * 4)
    odo.reset(Pose2d(), [3.536] * 4, 0.0)
    odo.update([3.536] * 4, 0.0)
    assert_allclose(odo.update([3.536] * 4, 0.0), [0, 0, 0], atol=WPILIB_TOL)


def test_two_iterations_forward():
    odo = Odometry(SQUARE, [0.0] * 4, gyro_angle=0.0)
    odo.update([0.0] * 4, 0.0)
    assert_allclose(odo.update([0.3536] * 4, 0.0), [0.3536, 0, 0], atol=WPILIB_TOL)


def test_ninety_degree_turn_with_the_gyro():
    odo = Odometry(SQUARE, [0.0] * 4, gyro_angle=0.0)
    odo.update([0.0] * 4, 0.0)
    pose = odo.update([-13.328, 39.986, -13.329, 39.986], math.pi / 2)
    assert_allclose(pose, [8.4855, 8.4855, math.pi / 2], atol=WPILIB_TOL)


def test_gyro_offset_at_reset():
    odo = Odometry(SQUARE, [0.0] * 4)
    odo.reset((0, 0, 0), [0.0] * 4, math.pi / 2)  # the gyro reads 90° where ψ = 0
    odo.update([0.0] * 4, math.pi / 2)
    assert_allclose(odo.update([3.536] * 4, math.pi / 2), [3.536, 0, 0], atol=0.1)
    assert odo.uses_gyro


def _trajectory():
    return TrajectoryGenerator.generateTrajectory(
        [WPose2d(0, 0, 0), WPose2d(20, 20, 0), WPose2d(10, 10, math.pi),
         WPose2d(30, 30, 0), WPose2d(20, 20, math.pi), WPose2d(10, 10, 0)],
        TrajectoryConfig(0.5, 2),
    )  # fmt: skip


@pytest.fixture(scope="module")
def trajectory():
    return _trajectory()


@pytest.mark.parametrize("facing", ["trajectory", "x-axis"])
def test_accuracy_with_noisy_wheels_and_gyro(trajectory, facing):
    # WPILib's testAccuracyFacingTrajectory / testAccuracyFacingXAxis: wheel speeds with
    # 0.1 m/s noise, a gyro with 0.05 rad noise, 20 ms steps along a long spline path;
    # WPILib's own odometry on the same noisy inputs is the oracle of every pose.
    from wpimath.kinematics import MecanumDriveOdometry, MecanumDriveWheelPositions

    from mecanum.kinematics import KinematicModel

    dt = 0.02
    total = trajectory.totalTime()
    times = np.arange(0.0, total + dt / 2, dt)
    times = times[times <= total]
    states = [trajectory.sample(t) for t in times]
    v = np.array([s.velocity for s in states])
    acc = np.array([s.acceleration for s in states])
    kappa = np.array([s.curvature for s in states])
    truth = np.array([(s.pose.X(), s.pose.Y(), s.pose.rotation().radians()) for s in states])
    rng = np.random.default_rng(5190)
    if facing == "trajectory":
        twists = np.column_stack([v, 0 * v, v * kappa])
        gyro = truth[:, 2] + rng.normal(size=v.size) * 0.05
    else:
        twists = np.column_stack([v * np.cos(truth[:, 2]), v * np.sin(truth[:, 2]), 0 * v])
        gyro = rng.normal(size=v.size) * 0.05
    rates = KinematicModel(SKEWED).inverse(twists) + rng.normal(size=(v.size, 4)) * 0.1
    phi = np.cumsum(rates * dt, axis=0)
    odo = Odometry(SKEWED, [0.0] * 4, (0, 0, 0), 0.0)
    kin = MecanumDriveKinematics(
        Translation2d(1, 1), Translation2d(1, -1), Translation2d(-1, -1), Translation2d(-1, 1)
    )
    theirs = MecanumDriveOdometry(kin, Rotation2d(0), MecanumDriveWheelPositions(), WPose2d())
    poses = np.empty((v.size, 3))
    oracle = np.empty((v.size, 3))
    w = MecanumDriveWheelPositions()
    for k in range(v.size):
        poses[k] = odo.update(phi[k], gyro[k])
        w.frontLeft, w.frontRight, w.rearLeft, w.rearRight = phi[k]
        p = theirs.update(Rotation2d(gyro[k]), w)
        oracle[k] = p.X(), p.Y(), p.rotation().radians()
    assert_allclose(poses[:, :2], oracle[:, :2], **ROUND_OFF)
    assert_allclose(np.remainder(poses[:, 2] - oracle[:, 2] + 1, 2 * math.pi), 1, **ROUND_OFF)
    errors = np.hypot(*(poses[:, :2] - truth[:, :2]).T)
    travelled = np.sum(np.hypot(*np.diff(np.vstack([[0, 0], poses[:, :2]]), axis=0).T))
    truth_travelled = np.sum(v * dt + 0.5 * acc * dt * dt)
    # WPILib's bounds (mean 0.35 / 0.15 m, distance within 5 %); its max-error bound was
    # sized on Java's Random(5190) realisation of the random walk, so the max is checked
    # against the walk's own scale: 0.1 m/s noise over 20 ms steps for ~10^4 steps.
    mean_tol = 0.35 if facing == "trajectory" else 0.15
    assert np.sum(errors) / (total / dt) < mean_tol
    assert errors.max() < 0.1 * dt * math.sqrt(v.size) * 3
    assert abs(travelled / truth_travelled - 1.0) < 0.05


def test_stateful_updates_equal_the_batch_odometry():
    robot = preset("competition")
    rng = np.random.default_rng(7)
    t = np.linspace(0, 2, 401)
    phi = np.cumsum(rng.normal(0.2, 0.3, (401, 4)), axis=0)
    phi[0] = 0.0
    batch = batch_odometry(robot, t, phi, initial_pose=(0.5, -0.2, 0.3))
    odo = Odometry(robot, phi[0], (0.5, -0.2, 0.3))
    poses = np.array([odo.pose] + [odo.update(p) for p in phi[1:]])
    assert_allclose(poses, batch.pose, **ROUND_OFF)


def test_known_wheels_leave_a_slipping_wheel_out():
    robot = preset("competition")
    odo = Odometry(robot, [0.0] * 4)
    r = robot.wheels[0].radius
    phi = [1 / r * 1.3, 1 / r, 1 / r, 1 / r]  # 1 m ahead; wheel 1 spun 30 % more
    assert_allclose(odo.update(phi, known=(1, 2, 3)), [1, 0, 0], atol=1e-12)


def test_bad_input():
    robot = preset("competition")
    odo = Odometry(robot, [0.0] * 4)
    with pytest.raises(ShapeError, match="4 entries"):
        odo.update([0.0] * 3)
    with pytest.raises(DomainError, match="finite"):
        odo.update([0.0, 0.0, math.nan, 0.0])
    with pytest.raises(InputError, match="without a gyro"):
        odo.update([0.0] * 4, 0.1)
    with pytest.raises(InputError, match="RobotSpec"):
        Odometry("competition", [0.0] * 4)
    with_gyro = Odometry(robot, [0.0] * 4, gyro_angle=0.0)
    with pytest.raises(InputError, match="every update"):
        with_gyro.update([0.0] * 4)
