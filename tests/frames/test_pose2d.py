"""Pose2d: SE(2) algebra against the homogeneous matrices, and the exponential of frames."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mecanum.errors import DomainError, ShapeError
from mecanum.frames import Pose2d, se2_exp

EXACT = dict(rtol=0, atol=1e-12)  # a few rotations and sums of order-one numbers
rng = np.random.default_rng(20261224)


def matrix(p: Pose2d) -> np.ndarray:
    c, s = math.cos(p.psi), math.sin(p.psi)
    return np.array([[c, -s, p.x], [s, c, p.y], [0.0, 0.0, 1.0]])


def from_matrix(T: np.ndarray) -> np.ndarray:
    return np.array([T[0, 2], T[1, 2], math.atan2(T[1, 0], T[0, 0])])


def random_pose() -> Pose2d:
    x, y = rng.uniform(-3, 3, 2)
    return Pose2d(x, y, rng.uniform(-math.pi, math.pi))


def test_compose_inverse_relative_to_are_the_matrix_products():
    for _ in range(50):
        a, b = random_pose(), random_pose()
        np.testing.assert_allclose(
            from_matrix(matrix(a) @ matrix(b))[:2], (a @ b).as_array()[:2], **EXACT
        )
        assert math.isclose(
            math.remainder(from_matrix(matrix(a) @ matrix(b))[2] - (a @ b).psi, 2 * math.pi),
            0.0,
            abs_tol=1e-12,
        )
        np.testing.assert_allclose(matrix(a.inverse()), np.linalg.inv(matrix(a)), **EXACT)
        np.testing.assert_allclose(
            matrix(b.relative_to(a)), np.linalg.inv(matrix(a)) @ matrix(b), **EXACT
        )
        assert a.compose(a.inverse()).isclose(Pose2d(), atol=1e-12)
        assert a.compose(b) == a @ b


def test_canonical_values():
    # a quarter turn left then one metre ahead in the turned frame: (0, 1) in the world
    assert (Pose2d(0, 0, math.pi / 2) @ Pose2d(1, 0, 0)).isclose(Pose2d(0, 1, math.pi / 2))
    assert Pose2d(1, 2, 0).inverse() == Pose2d(-1, -2, -0.0)
    assert Pose2d(2, 0, 0).relative_to(Pose2d(1, 0, math.pi)).isclose(Pose2d(-1, 0, -math.pi))
    # a quarter circle of radius 1 travelled at a constant twist
    assert Pose2d.exp([math.pi / 2, 0.0, math.pi / 2]).isclose(Pose2d(1, 1, math.pi / 2))


def test_exp_log_round_trip_and_agree_with_frames():
    for _ in range(50):
        inc = rng.uniform(-1, 1, 3) * (2, 2, 3)
        p = Pose2d.exp(inc)
        np.testing.assert_allclose(p.as_array(), se2_exp(inc), **EXACT)
        np.testing.assert_allclose(p.log(), inc, rtol=0, atol=1e-11)
    np.testing.assert_allclose(Pose2d.exp([1e-9, 0, 1e-9]).log(), [1e-9, 0, 1e-9], atol=1e-20)


def test_log_wraps_the_heading():
    np.testing.assert_allclose(Pose2d(0, 0, 2 * math.pi + 0.1).log(), [0, 0, 0.1], atol=1e-12)


def test_value_type():
    p = Pose2d(1, 2, 3)
    with pytest.raises(AttributeError):
        p.x = 5  # type: ignore[misc]
    assert hash(p) == hash(Pose2d(1.0, 2.0, 3.0)) and {p, Pose2d(1, 2, 3)} == {p}
    assert tuple(p) == (1.0, 2.0, 3.0) and Pose2d.of([1, 2, 3]) == p and Pose2d.of(p) is p
    assert repr(p) == "Pose2d(x=1.0, y=2.0, psi=3.0)"
    assert Pose2d(0, 0, math.pi).isclose(Pose2d(0, 0, -math.pi))
    assert not Pose2d(0, 0, 0).isclose(Pose2d(0, 1e-6, 0))


def test_bad_input():
    with pytest.raises(DomainError, match="finite"):
        Pose2d(math.nan, 0, 0)
    with pytest.raises(ShapeError, match="pose must have shape"):
        Pose2d.of([1, 2])
    with pytest.raises(ShapeError, match="shape"):
        Pose2d.exp([1, 2])
