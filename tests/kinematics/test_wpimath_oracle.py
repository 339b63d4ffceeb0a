"""Agreement with an independent implementation: robotpy-wpimath's MecanumDriveKinematics.

WPILib fixes the roller pattern at δ = (45, −45, −45, 45)° (front-left, front-right,
rear-left, rear-right, the same order as ours) and reports wheel *surface* speeds in m/s;
ours are wheel rates in rad/s, so R·φ̇ is compared. Wheel positions are arbitrary
``Translation2d`` in WPILib, so each wheel is drawn anywhere in its quadrant (G off-centre).
robotpy-wpimath is a test dependency (``pyproject.toml`` [test]): this module always runs.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from wpimath.geometry import Rotation2d, Translation2d
from wpimath.kinematics import ChassisSpeeds, MecanumDriveKinematics, MecanumDriveWheelSpeeds

from mecanum.geometry import RobotSpec, WheelSpec
from mecanum.kinematics import (
    KinematicModel,
    forward_kinematics,
    inverse_kinematics,
    inverse_kinematics_world,
    least_squares_forward,
)

#: Both sides evaluate the same 4×3 product in float64 (plus cos/sin of ψ, ≤ 1 ulp in each
#: libm) on O(1) values (speeds ≲ 5 m/s): round-off is ~1e-15. 1e-12 leaves a 1000× margin
#: and is still ten orders of magnitude below what any sign, lever-arm or wheel-order
#: mistake would produce.
ORACLE = dict(rtol=1e-12, atol=1e-12)
#: Least squares on a well-conditioned 4×3 system (cond ≲ 10 here): a few more ulps.
ORACLE_LSQ = dict(rtol=1e-12, atol=1e-12)

N_CASES = 1000
DELTAS_DEG = (45.0, -45.0, -45.0, 45.0)
QUADRANTS = ((1, 1), (1, -1), (-1, 1), (-1, -1))  # FL, FR, RL, RR: signs of (x, y)
NAMES = ("front_left", "front_right", "rear_left", "rear_right")


def random_case(rng: np.random.Generator):
    """A robot with each wheel anywhere in its quadrant, and its WPILib twin."""
    xy = rng.uniform(0.02, 0.6, (4, 2)) * np.array(QUADRANTS)
    radius = float(rng.uniform(0.02, 0.1))
    robot = RobotSpec(
        name="oracle",
        wheels=tuple(
            WheelSpec(name=n, x=float(px), y=float(py), radius=radius, roller_angle=math.radians(d))
            for n, (px, py), d in zip(NAMES, xy, DELTAS_DEG, strict=True)
        ),
    )
    wpi = MecanumDriveKinematics(*(Translation2d(float(px), float(py)) for px, py in xy))
    return robot, wpi, radius


def speeds(ws: MecanumDriveWheelSpeeds) -> np.ndarray:
    return np.array([ws.frontLeft, ws.frontRight, ws.rearLeft, ws.rearRight])


@pytest.fixture(scope="module")
def cases():
    rng = np.random.default_rng(20260513)
    out = []
    for _ in range(N_CASES):
        robot, wpi, radius = random_case(rng)
        twist = rng.uniform(-2.0, 2.0, 3)
        psi = float(rng.uniform(-math.pi, math.pi))
        out.append((robot, wpi, radius, twist, psi))
    return out


def test_wheel_speed_attribute_order():
    # FL, FR, RL, RR is the order of the constructor and of our wheels 1..4
    ws = MecanumDriveWheelSpeeds(1.0, 2.0, 3.0, 4.0)
    assert speeds(ws).tolist() == [1.0, 2.0, 3.0, 4.0]


def test_inverse_kinematics_body_frame(cases):
    for robot, wpi, radius, (vx, vy, w), _ in cases:
        expected = speeds(wpi.toWheelSpeeds(ChassisSpeeds(vx, vy, w)))
        model = KinematicModel(robot)
        assert_allclose(radius * model.inverse([vx, vy, w]), expected, **ORACLE)
        assert_allclose(radius * np.array(model.rates_of(vx, vy, w)), expected, **ORACLE)


def test_inverse_kinematics_world_frame(cases):
    for robot, wpi, radius, (vx, vy, w), psi in cases:
        chassis = ChassisSpeeds.fromFieldRelativeSpeeds(vx, vy, w, Rotation2d(psi))
        expected = speeds(wpi.toWheelSpeeds(chassis))
        got = radius * inverse_kinematics_world(robot, [vx, vy, w], psi)
        assert_allclose(got, expected, **ORACLE)


def test_inverse_kinematics_world_frame_batched(cases):
    # one robot, all twists and headings at once: batching must not change a digit that matters
    robot, wpi, radius, _, _ = cases[0]
    twists = np.array([c[3] for c in cases])
    psis = np.array([c[4] for c in cases])
    expected = np.array(
        [
            speeds(wpi.toWheelSpeeds(ChassisSpeeds.fromFieldRelativeSpeeds(*v, Rotation2d(p))))
            for v, p in zip(twists, psis, strict=True)
        ]
    )
    got = radius * KinematicModel(robot).inverse_world(twists, psis)
    assert_allclose(got, expected, **ORACLE)


def test_rotation_about_an_off_centre_point(cases):
    # WPILib's centerOfRotation c: the twist (vx, vy, ω) is of the point c; at G that is
    # v_G = v_c + ω × (0 − c) = (vx + ω c_y, vy − ω c_x).
    rng = np.random.default_rng(99)
    for robot, wpi, radius, (vx, vy, w), _ in cases[:200]:
        cx, cy = rng.uniform(-0.5, 0.5, 2)
        expected = speeds(
            wpi.toWheelSpeeds(ChassisSpeeds(vx, vy, w), Translation2d(float(cx), float(cy)))
        )
        got = radius * inverse_kinematics(robot, [vx + w * cy, vy - w * cx, w])
        assert_allclose(got, expected, **ORACLE)


def test_least_squares_forward_kinematics(cases):
    # toChassisSpeeds is WPILib's least-squares (pseudo-inverse) forward kinematics. With
    # |R sin δ| the same for every wheel, least squares in surface speeds and in rates agree.
    rng = np.random.default_rng(7)
    for robot, wpi, radius, _, _ in cases:
        surface = rng.uniform(-3.0, 3.0, 4)  # generally incompatible: slip
        cs = wpi.toChassisSpeeds(MecanumDriveWheelSpeeds(*map(float, surface)))
        res = least_squares_forward(robot, surface / radius)
        assert_allclose(res.twist_body, [cs.vx, cs.vy, cs.omega], **ORACLE_LSQ)


def test_forward_kinematics_of_compatible_speeds(cases):
    # For speeds a rigid motion produces, three wheels determine it exactly and WPILib's
    # least squares returns the same twist.
    for robot, wpi, radius, (vx, vy, w), _ in cases[:300]:
        surface = speeds(wpi.toWheelSpeeds(ChassisSpeeds(vx, vy, w)))
        cs = wpi.toChassisSpeeds(MecanumDriveWheelSpeeds(*map(float, surface)))
        for known in ((0, 1, 2), (1, 2, 3), (0, 2, 3), (0, 1, 3)):
            res = forward_kinematics(robot, surface[list(known)] / radius, known=known)
            assert_allclose(res.twist_body, [cs.vx, cs.vy, cs.omega], **ORACLE_LSQ)
            assert_allclose(res.twist_body, [vx, vy, w], **ORACLE_LSQ)
