"""Planar frames: world ↔ body rotations, the SE(2) exponential (K11), angle wrapping."""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from mecanum.errors import ShapeError
from mecanum.frames import body_to_world, se2_exp, world_to_body, wrap_angle

#: A rotation of O(1) numbers: a few flops, each within an ulp (cos/sin within an ulp too).
EXACT = dict(rtol=1e-13, atol=1e-14)
#: exp(ξ) = exp(ξ/N)^N composed N = 1000 times: round-off grows ~ N · eps ≈ 2e-13.
COMPOSED = dict(rtol=1e-11, atol=1e-11)
#: The midpoint polygon of N = 20,000 chords: each chord is short of its arc by a factor
#: 1 − Δθ²/24 (Δθ ≤ 3e-4 here), a relative error ≲ 4e-9 of the path.
POLYGON = dict(rtol=1e-8, atol=1e-8)
#: Across the small-angle switch of se2_exp both branches must give the true value to
#: a few ulps on O(1) outputs.
SWITCH_REL = 1e-15
#: sin θ/θ and (1 − cos θ)/θ to a few ulps of their own size, compared with 40-digit mpmath.
ACCURATE_REL = 1e-14

SEEDED = dict(derandomize=True, deadline=None)


def rot(a: float) -> np.ndarray:
    return np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])


# -- world ↔ body ------------------------------------------------------------------------------
def test_world_to_body_hand_values():
    # ψ = 90°: body +x is world +y, body +y is world −x; ω is the same in both frames
    assert_allclose(world_to_body([0.0, 1.0, 0.5], math.pi / 2), [1.0, 0.0, 0.5], **EXACT)
    assert_allclose(world_to_body([-1.0, 0.0, 0.0], math.pi / 2), [0.0, 1.0, 0.0], **EXACT)
    assert_allclose(body_to_world([1.0, 0.0, 0.5], math.pi / 2), [0.0, 1.0, 0.5], **EXACT)
    # ψ = 30°: the body x axis is (cos 30°, sin 30°) in the world
    c, s = math.sqrt(3) / 2, 0.5
    assert_allclose(body_to_world([1.0, 0.0, 0.0], math.pi / 6), [c, s, 0.0], **EXACT)
    assert_allclose(body_to_world([0.0, 1.0, 0.0], math.pi / 6), [-s, c, 0.0], **EXACT)


@settings(max_examples=200, **SEEDED)
@given(
    v=st.tuples(*[st.floats(-10.0, 10.0)] * 3),
    psi=st.floats(-10.0, 10.0),
)
def test_world_body_are_inverse_and_match_a_rotation_matrix(v, psi):
    v = np.asarray(v)
    body = world_to_body(v, psi)
    assert_allclose(body[:2], rot(psi).T @ v[:2], rtol=EXACT["rtol"], atol=1e-13)
    assert body[2] == v[2]
    assert_allclose(body_to_world(body, psi), v, rtol=EXACT["rtol"], atol=1e-13)
    assert_allclose(world_to_body(body_to_world(v, psi), psi), v, rtol=EXACT["rtol"], atol=1e-13)


@pytest.mark.parametrize("shape", [(), (7,), (3, 5)], ids=str)
def test_world_body_batched(shape):
    rng = np.random.default_rng(42)
    v = rng.uniform(-1, 1, (*shape, 3))
    psi = rng.uniform(-np.pi, np.pi, shape)
    body = world_to_body(v, psi)
    world = body_to_world(body, psi)
    assert body.shape == world.shape == (*shape, 3)
    assert_allclose(world, v, **EXACT)
    for idx in np.ndindex(*shape):
        assert_allclose(body[idx], world_to_body(v[idx], float(psi[idx])), **EXACT)


def test_one_heading_broadcasts_over_a_batch():
    v = np.random.default_rng(1).uniform(-1, 1, (4, 3))
    assert_allclose(world_to_body(v, 0.3), [world_to_body(x, 0.3) for x in v], **EXACT)


def test_frames_reject_wrong_shapes_and_keep_inputs():
    with pytest.raises(ShapeError, match=r"velocity_world must have shape \(\.\.\., 3\)"):
        world_to_body([1.0, 2.0], 0.0)
    with pytest.raises(ShapeError, match="twist_body"):
        body_to_world(np.zeros((2, 4)), 0.0)
    v = np.array([1.0, 2.0, 3.0])
    world_to_body(v, 1.0)
    body_to_world(v, 1.0)
    assert v.tolist() == [1.0, 2.0, 3.0]


# -- SE(2) exponential ------------------------------------------------------------------------
def arc_end(vx: float, vy: float, w: float, t: float) -> np.ndarray:
    """End of a constant-twist motion from the origin, heading 0, by geometry.

    The body turns about its instantaneous centre C = (−vy/ω, vx/ω) (where v + ω × (0 − C)
    = 0), a circle of radius |v|/|ω|; after time t the origin has rotated about C by ωt.
    """
    centre = np.array([-vy / w, vx / w])
    p = centre + rot(w * t) @ (-centre)
    return np.array([p[0], p[1], w * t])


@pytest.mark.parametrize(
    ("vx", "vy", "w", "t"),
    [
        (1.0, 0.0, 1.0, math.pi / 2),  # quarter circle of radius 1: ends at (1, 1)
        (0.5, 0.0, -2.0, 1.0),  # clockwise, radius 0.25
        (0.3, -0.4, 0.7, 3.0),  # crab along a circle of radius 0.5/0.7
        (0.0, 1.0, 0.5, 10.0),  # more than a full turn
        (2.0, 1.0, 1e-3, 1.0),  # nearly straight (exact branch)
    ],
)
def test_se2_exp_is_the_circular_arc(vx, vy, w, t):
    got = se2_exp([vx * t, vy * t, w * t])
    expected = arc_end(vx, vy, w, t)
    # the radius: the end point lies on the circle about C with radius |v|/|ω|
    centre = np.array([-vy / w, vx / w])
    assert np.linalg.norm(got[:2] - centre) == pytest.approx(math.hypot(vx, vy) / abs(w), rel=1e-12)
    assert_allclose(got, expected, rtol=1e-12, atol=1e-12 * math.hypot(vx, vy) * t)


def test_se2_exp_quarter_circle_hand_value():
    assert_allclose(se2_exp([math.pi / 2, 0.0, math.pi / 2]), [1.0, 1.0, math.pi / 2], **EXACT)
    # no rotation: a straight line
    assert_allclose(se2_exp([0.3, -0.2, 0.0]), [0.3, -0.2, 0.0], rtol=0, atol=0)


def compose(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Pose b (in a's frame) after pose a."""
    return np.concatenate([a[:2] + rot(a[2]) @ b[:2], [a[2] + b[2]]])


@pytest.mark.parametrize("inc", [(0.3, -0.4, 2.1), (1.0, 0.2, -5.0), (0.2, 0.1, 1e-5)])
def test_se2_exp_composes_from_tiny_steps(inc):
    inc = np.asarray(inc)
    n = 1000
    step = se2_exp(inc / n)
    pose = np.zeros(3)
    for _ in range(n):
        pose = compose(pose, step)
    assert_allclose(pose, se2_exp(inc), **COMPOSED)


@pytest.mark.parametrize("inc", [(0.3, -0.4, 2.1), (1.0, 0.2, -5.0)])
def test_se2_exp_is_the_limit_of_straight_steps(inc):
    # The pose change of a constant twist is ∫ R(θ(s)) v ds; the midpoint polygon of N
    # straight chords (each along the mid-step heading) converges to it as 1/N².
    vx, vy, th = inc
    n = 20_000
    dth = th / n
    headings = (np.arange(n) + 0.5) * dth
    dx = (np.cos(headings) * vx - np.sin(headings) * vy).sum() / n
    dy = (np.sin(headings) * vx + np.cos(headings) * vy).sum() / n
    # each chord is 2 sin(Δθ/2)/Δθ shorter than its arc: POLYGON covers it
    assert_allclose(se2_exp(inc), [dx, dy, th], **POLYGON)


def exact_coefficients(theta: float) -> tuple[float, float]:
    """sin θ / θ and (1 − cos θ)/θ to full double precision (40 digits via mpmath)."""
    with mpmath.workdps(40):
        t = mpmath.mpf(theta)
        return float(mpmath.sin(t) / t), float((1 - mpmath.cos(t)) / t)


SWITCH = 1e-4  # |Δθ| below which se2_exp uses its Taylor series


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_se2_exp_continuous_across_the_small_angle_switch(sign):
    below = sign * np.nextafter(SWITCH, 0.0)
    above = sign * np.nextafter(SWITCH, 1.0)
    at = sign * SWITCH
    for dx, dy in [(1.0, 0.0), (0.0, 1.0), (0.6, -0.8)]:
        values = {th: se2_exp([dx, dy, th]) for th in (below, at, above)}
        for th, got in values.items():
            a, b = exact_coefficients(th)
            expected = np.array([a * dx - b * dy, b * dx + a * dy])
            assert_allclose(got[:2], expected, rtol=SWITCH_REL, atol=SWITCH_REL, err_msg=repr(th))
        assert_allclose(values[below][:2], values[above][:2], rtol=SWITCH_REL, atol=SWITCH_REL)


def _check_against_mpmath(theta: float) -> None:
    a, b = exact_coefficients(theta)
    got = se2_exp([1.0, 0.0, theta])
    assert_allclose(got[:2], [a, b], rtol=ACCURATE_REL, atol=SWITCH_REL)
    got = se2_exp([0.0, 1.0, theta])
    assert_allclose(got[:2], [-b, a], rtol=ACCURATE_REL, atol=SWITCH_REL)


@settings(max_examples=200, **SEEDED)
@given(theta=st.floats(1e-12, SWITCH, exclude_max=True), sign=st.sampled_from([-1.0, 1.0]))
def test_se2_exp_taylor_branch_accurate(theta, sign):
    _check_against_mpmath(sign * theta)


@settings(max_examples=200, **SEEDED)
@given(theta=st.floats(SWITCH, 3.0), sign=st.sampled_from([-1.0, 1.0]))
def test_se2_exp_closed_form_branch_accurate(theta, sign):
    _check_against_mpmath(sign * theta)


@pytest.mark.parametrize("shape", [(), (6,), (2, 3)], ids=str)
def test_se2_exp_batched(shape):
    rng = np.random.default_rng(9)
    inc = rng.uniform(-1, 1, (*shape, 3))
    inc[..., 2] *= np.logspace(-8, 0, inc[..., 2].size).reshape(shape)  # both branches
    out = se2_exp(inc)
    assert out.shape == (*shape, 3)
    for idx in np.ndindex(*shape):
        assert_allclose(out[idx], se2_exp(inc[idx]), rtol=0, atol=0)


# -- wrap_angle ----------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("angle", "expected"),
    [
        (0.0, 0.0),
        (math.pi / 2, math.pi / 2),
        (3 * math.pi / 2, -math.pi / 2),
        (-3 * math.pi / 2, math.pi / 2),
        (math.pi, -math.pi),  # the interval is [−π, π)
        (-math.pi, -math.pi),
        (7.0, 7.0 - 2 * math.pi),
        (-20.0, -20.0 + 6 * math.pi),
    ],
)
def test_wrap_angle_values(angle, expected):
    assert float(wrap_angle(angle)) == pytest.approx(expected, abs=1e-14)


@settings(max_examples=300, **SEEDED)
@given(angle=st.floats(-1e3, 1e3))
def test_wrap_angle_range_and_same_direction(angle):
    w = float(wrap_angle(angle))
    assert -math.pi <= w < math.pi
    # the same direction: differs by a whole number of turns
    turns = (angle - w) / (2 * math.pi)
    assert turns == pytest.approx(round(turns), abs=1e-9)
    assert math.cos(w) == pytest.approx(math.cos(angle), abs=1e-12)
    assert math.sin(w) == pytest.approx(math.sin(angle), abs=1e-12)


def test_wrap_angle_batched():
    a = np.array([[0.0, 4.0], [-4.0, 10.0]])
    assert_allclose(
        wrap_angle(a), [[float(wrap_angle(x)) for x in row] for row in a], rtol=0, atol=0
    )
