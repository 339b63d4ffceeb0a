"""Pose trajectories: ``mecanum.trajectory``.

Expected values come from closed forms written here by hand (circle, line,
lemniscate of Gerono, the thesis' Lissajous curve), from central finite differences
of the trajectory's own pose, and from facts about cubic splines (a cubic is
reproduced exactly by a not-a-knot spline; the second derivative of a cubic is
affine on every piece).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from mecanum.errors import DomainError, ExpressionError, ShapeError
from mecanum.expressions import parse_expression
from mecanum.trajectory import (
    ExpressionTrajectory,
    SplineTrajectory,
    Trajectory,
    circle,
    diagonal_line,
    figure_eight,
    line,
    sample_trajectory,
    thesis_lissajous,
)

#: Closed forms evaluated with a few float64 operations on O(1..10) numbers; the code
#: under test may associate them differently: a few ulps, ≲ 1e-14 absolute.
CLOSED_FORM = dict(rtol=1e-13, atol=1e-13)
#: Central differences with step H: truncation H²/6·|f'''| + round-off eps·|f|/H.  With
#: |f|, |f'''| ≲ 50 on the trajectories below that is ≲ 1e-9 + 1e-10; 1e-7 is a margin
#: that still catches a wrong derivative (those are O(0.1..1) wrong).
H = 1e-5
FINITE_DIFFERENCE = dict(rtol=1e-7, atol=1e-7)
#: A spline evaluated at its own knot returns the stored ordinate (or a few ulps off at
#: the last knot, where the last piece is evaluated at its far end); data are O(1..10) m.
WAYPOINT = dict(rtol=0.0, atol=1e-14)
#: Jump of the second derivative across a knot, from left/right limits extrapolated
#: linearly on each piece (exact for the affine second derivative of a cubic, up to
#: round-off ~1e-13 on O(10) m/s² values).
C2_JUMP = 1e-9
#: Values that are zero by construction (end conditions), computed with O(10) numbers.
ZERO = dict(rtol=0.0, atol=1e-12)


def central_difference(f, t: np.ndarray) -> np.ndarray:
    return (f(t + H) - f(t - H)) / (2 * H)


def spline_example() -> SplineTrajectory:
    times = np.array([0.0, 0.7, 1.5, 2.0, 3.2, 4.0])
    poses = np.array(
        [
            [0.0, 0.0, 0.0],
            [1.0, 0.5, 0.4],
            [2.5, -0.3, 1.2],
            [3.0, 1.0, 2.9],
            [4.2, 2.0, -3.0],  # heading wraps: unwrapped to 2π - 3.0
            [5.0, 1.5, -2.5],
        ]
    )
    return SplineTrajectory(times, poses)


TRAJECTORIES = {
    "line": lambda: line(velocity=(0.5, -0.25), omega=0.3, start=(1.0, 2.0, 0.5)),
    "circle-fixed": lambda: circle(2.0, 5.0, center=(1.0, -1.0), psi0=0.3),
    "circle-tangent": lambda: circle(2.0, 5.0, heading="tangent"),
    "figure-eight-fixed": lambda: figure_eight(1.5, 6.0),
    "figure-eight-tangent": lambda: figure_eight(1.5, 6.0, heading="tangent", psi0=0.2),
    "lissajous": thesis_lissajous,
    "diagonal": lambda: diagonal_line(0.4),
    "expression": lambda: ExpressionTrajectory("t**2*sin(t)", "exp(-t/3)", "atan(t)"),
    "spline-natural": spline_example,
    "spline-clamped": lambda: SplineTrajectory(
        spline_example().times, spline_example().poses, bc_type="clamped"
    ),
    "spline-not-a-knot": lambda: SplineTrajectory(
        spline_example().times, spline_example().poses, bc_type="not-a-knot"
    ),
}


def interior_times(traj: Trajectory) -> np.ndarray:
    """Random times inside the domain, kept H away from the ends and from the knots."""
    rng = np.random.default_rng(20240613)
    lo = traj.t_start if traj.t_start is not None else -3.0
    hi = traj.t_end if traj.t_end is not None else 7.0
    t = rng.uniform(lo + 2 * H, hi - 2 * H, 200)
    if isinstance(traj, SplineTrajectory):
        t = t[np.min(np.abs(t[:, None] - traj.times[None, :]), axis=1) > 10 * H]
    return t


# ------------------------------------------------------------------- finite differences
@pytest.mark.parametrize("name", TRAJECTORIES)
def test_velocity_and_acceleration_match_finite_differences(name):
    traj = TRAJECTORIES[name]()
    t = interior_times(traj)
    assert_allclose(traj.velocity(t), central_difference(traj.pose, t), **FINITE_DIFFERENCE)
    assert_allclose(traj.acceleration(t), central_difference(traj.velocity, t), **FINITE_DIFFERENCE)


@pytest.mark.parametrize("name", TRAJECTORIES)
def test_shapes_and_sample(name):
    traj = TRAJECTORIES[name]()
    lo = traj.t_start if traj.t_start is not None else 0.0
    hi = traj.t_end if traj.t_end is not None else 2.0
    t = np.linspace(lo, hi, 12)
    for method in (traj.pose, traj.velocity, traj.acceleration):
        assert method(float(t[3])).shape == (3,)
        assert method(t).shape == (12, 3) and method(t).dtype == np.float64
        grid = method(t.reshape(6, 2))
        assert grid.shape == (6, 2, 3)
        assert_array_equal(grid.reshape(12, 3), method(t))
    pose, vel, acc = sample_trajectory(traj, t)
    assert_array_equal(pose, traj.pose(t))
    assert_array_equal(vel, traj.velocity(t))
    assert_array_equal(acc, traj.acceleration(t))


# ------------------------------------------------------------------------- closed forms
def test_line_closed_form():
    traj = line(velocity=(0.5, -0.25), omega=0.3, start=(1.0, 2.0, 0.5))
    t = np.linspace(-2.0, 5.0, 15)
    expected = np.stack([1.0 + 0.5 * t, 2.0 - 0.25 * t, 0.5 + 0.3 * t], axis=-1)
    assert_allclose(traj.pose(t), expected, **CLOSED_FORM)
    assert_allclose(traj.velocity(t), np.tile([0.5, -0.25, 0.3], (15, 1)), **CLOSED_FORM)
    assert_allclose(traj.acceleration(t), np.zeros((15, 3)), **CLOSED_FORM)
    assert_array_equal(line(velocity=(1.0, 0.0)).pose(0.0), [0.0, 0.0, 0.0])


@pytest.mark.parametrize(("radius", "period"), [(2.0, 5.0), (0.3, 12.0), (10.0, 1.0)])
def test_circle_closed_form(radius, period):
    cx, cy = 1.0, -2.0
    fixed = circle(radius, period, center=(cx, cy), psi0=0.7)
    tangent = circle(radius, period, center=(cx, cy), heading="tangent")
    t = np.linspace(0.0, 2 * period, 41)
    w = 2 * np.pi / period
    position = np.stack([cx + radius * np.cos(w * t), cy + radius * np.sin(w * t)], axis=-1)
    for traj in (fixed, tangent):
        pose, vel, acc = sample_trajectory(traj, t)
        assert_allclose(pose[:, :2], position, **CLOSED_FORM)
        # Speed 2πr/T, centripetal acceleration -ω² (p - c) of magnitude r ω².
        assert_allclose(np.hypot(vel[:, 0], vel[:, 1]), 2 * np.pi * radius / period, **CLOSED_FORM)
        assert_allclose(acc[:, :2], -(w**2) * (position - [cx, cy]), **CLOSED_FORM)
    assert_allclose(fixed.pose(t)[:, 2], 0.7, **CLOSED_FORM)
    assert_allclose(fixed.velocity(t)[:, 2], 0.0, **CLOSED_FORM)
    # Tangent heading: dψ/dt = 2π/T, and (cos ψ, sin ψ) is the direction of travel (CCW).
    assert_allclose(tangent.velocity(t)[:, 2], 2 * np.pi / period, **CLOSED_FORM)
    assert_allclose(tangent.acceleration(t)[:, 2], 0.0, **CLOSED_FORM)
    psi = tangent.pose(t)[:, 2]
    direction = tangent.velocity(t)[:, :2] / (2 * np.pi * radius / period)
    assert_allclose(np.stack([np.cos(psi), np.sin(psi)], axis=-1), direction, **CLOSED_FORM)
    assert_allclose(tangent.pose(0.0), [cx + radius, cy, np.pi / 2], **CLOSED_FORM)


def test_thesis_lissajous_closed_form_and_expression_equivalent():
    t = np.linspace(-np.pi, 3 * np.pi, 101)
    expected = (
        np.stack([np.cos(2 * t), np.sin(t), 0 * t], axis=-1),
        np.stack([-2 * np.sin(2 * t), np.cos(t), 0 * t], axis=-1),
        np.stack([-4 * np.cos(2 * t), -np.sin(t), 0 * t], axis=-1),
    )
    for traj in (thesis_lissajous(), ExpressionTrajectory("cos(2*t)", "sin(t)")):
        for got, want in zip(sample_trajectory(traj, t), expected, strict=True):
            assert_allclose(got, want, **CLOSED_FORM)
    assert ExpressionTrajectory("cos(2*t)", "sin(t)") == thesis_lissajous()


@pytest.mark.parametrize("heading", ["fixed", "tangent"])
def test_figure_eight_closed_form(heading):
    a, period = 1.5, 6.0
    w = 2 * np.pi / period
    traj = figure_eight(a, period, heading=heading)
    t = np.linspace(0.0, 2 * period, 401)
    pose, vel, acc = sample_trajectory(traj, t)
    s, c = np.sin(w * t), np.cos(w * t)
    assert_allclose(pose[:, :2], np.stack([a * s, a * s * c], axis=-1), **CLOSED_FORM)
    assert_allclose(
        vel[:, :2], np.stack([a * w * c, a * w * np.cos(2 * w * t)], axis=-1), **CLOSED_FORM
    )
    assert_allclose(
        acc[:, :2],
        np.stack([-a * w**2 * s, -2 * a * w**2 * np.sin(2 * w * t)], axis=-1),
        **CLOSED_FORM,
    )
    if heading == "fixed":
        assert_allclose(pose[:, 2], 0.0, **CLOSED_FORM)
        return
    # Heading along the velocity, continuous along the whole curve, periodic.
    speed = np.hypot(vel[:, 0], vel[:, 1])
    unit = np.stack([np.cos(pose[:, 2]), np.sin(pose[:, 2])], axis=-1)
    assert_allclose(unit, vel[:, :2] / speed[:, None], **CLOSED_FORM)
    assert np.max(np.abs(np.diff(pose[:, 2]))) < 0.1  # 400 steps over 2 periods: no jump
    assert_allclose(pose[0, 2], np.pi / 4, **CLOSED_FORM)  # velocity (1, 1) at t = 0
    assert_allclose(traj.pose(period)[2], traj.pose(0.0)[2], **CLOSED_FORM)
    # dψ/dt = (ẋ ÿ - ẏ ẍ) / |v|² (curvature times speed).
    rate = (vel[:, 0] * acc[:, 1] - vel[:, 1] * acc[:, 0]) / speed**2
    assert_allclose(vel[:, 2], rate, **CLOSED_FORM)


def test_diagonal_line_closed_form():
    traj = diagonal_line(0.4)
    t = np.linspace(0.0, 5.0, 11)
    assert_allclose(traj.pose(t), np.stack([0.4 * t, 0.4 * t, 0 * t], axis=-1), **CLOSED_FORM)
    assert_allclose(np.hypot(*traj.velocity(1.0)[:2]), 0.4 * math.sqrt(2), **CLOSED_FORM)


# --------------------------------------------------------------------------------- spline
def test_spline_passes_through_waypoints():
    traj = spline_example()
    assert_allclose(traj.pose(traj.times), traj.knot_poses, **WAYPOINT)
    assert_allclose(traj.knot_poses[:, :2], traj.poses[:, :2], **WAYPOINT)
    # Unwrapped headings equal the given ones modulo 2π and change by less than π per step.
    turns = (traj.knot_poses[:, 2] - traj.poses[:, 2]) / (2 * np.pi)
    assert_allclose(turns, np.round(turns), **WAYPOINT)
    assert np.all(np.abs(np.diff(traj.knot_poses[:, 2])) < np.pi)
    assert traj.knot_poses[4, 2] == pytest.approx(2 * np.pi - 3.0, abs=1e-15)


@pytest.mark.parametrize("bc_type", ["natural", "clamped", "not-a-knot"])
def test_spline_is_c2(bc_type):
    base = spline_example()
    traj = SplineTrajectory(base.times, base.poses, bc_type=bc_type)
    for i in range(1, len(traj.times) - 1):
        knot = traj.times[i]
        step = 1e-3 * min(traj.times[i] - traj.times[i - 1], traj.times[i + 1] - traj.times[i])
        # On each piece ψ'' etc. are affine: extrapolate the limits from two inner points.
        left = 2 * traj.acceleration(knot - step) - traj.acceleration(knot - 2 * step)
        right = 2 * traj.acceleration(knot + step) - traj.acceleration(knot + 2 * step)
        assert np.max(np.abs(left - right)) < C2_JUMP
        # The extrapolated limits are the value at the knot (not a one-sided artefact).
        assert np.max(np.abs(left - traj.acceleration(knot))) < C2_JUMP


def test_spline_is_not_c3_so_the_c2_test_can_fail():
    # The third derivative of the same spline jumps at knots: the limit extrapolation
    # above resolves jumps, so the C² check is meaningful.
    traj = spline_example()
    knot, step = traj.times[2], 1e-4
    jerk_left = (traj.acceleration(knot - step) - traj.acceleration(knot - 2 * step)) / step
    jerk_right = (traj.acceleration(knot + 2 * step) - traj.acceleration(knot + step)) / step
    assert np.max(np.abs(jerk_left - jerk_right)) > 1e-3


def test_clamped_spline_starts_and_ends_at_rest():
    base = spline_example()
    traj = SplineTrajectory(base.times, base.poses, bc_type="clamped")
    assert_allclose(traj.velocity(traj.t_start), np.zeros(3), **ZERO)
    assert_allclose(traj.velocity(traj.t_end), np.zeros(3), **ZERO)
    assert np.max(np.abs(base.velocity(base.t_start))) > 0.1  # natural does not


def test_natural_spline_has_zero_end_curvature():
    traj = spline_example()
    assert_allclose(traj.acceleration([traj.t_start, traj.t_end]), np.zeros((2, 3)), **ZERO)


def test_not_a_knot_spline_reproduces_a_cubic():
    # A cubic is its own not-a-knot interpolant: pose, velocity and acceleration exact.
    times = np.array([0.0, 0.4, 1.1, 2.0, 2.5])

    def cubic(t):
        return np.stack([1 - 2 * t + t**3, 0.5 * t**2, 0.3 * t - 0.1 * t**3], axis=-1)

    def cubic_rate(t):
        return np.stack([-2 + 3 * t**2, t, 0.3 - 0.3 * t**2], axis=-1)

    def cubic_accel(t):
        return np.stack([6 * t, 1 + 0 * t, -0.6 * t], axis=-1)

    traj = SplineTrajectory(times, cubic(times), bc_type="not-a-knot")
    t = np.linspace(0.0, 2.5, 37)
    assert_allclose(traj.pose(t), cubic(t), **CLOSED_FORM)
    assert_allclose(traj.velocity(t), cubic_rate(t), **CLOSED_FORM)
    assert_allclose(traj.acceleration(t), cubic_accel(t), **CLOSED_FORM)


def test_two_waypoints_make_a_straight_segment():
    traj = SplineTrajectory([1.0, 3.0], [[0.0, 0.0, 0.0], [2.0, 1.0, 0.5]])
    assert_allclose(traj.pose(2.0), [1.0, 0.5, 0.25], **CLOSED_FORM)
    assert_allclose(traj.velocity([1.0, 3.0]), [[1.0, 0.5, 0.25]] * 2, **CLOSED_FORM)


def test_heading_unwrap_makes_a_short_turn():
    poses = [[0.0, 0.0, 3.1], [1.0, 0.0, -3.1]]
    short = SplineTrajectory([0.0, 1.0], poses)
    psi = short.pose(np.linspace(0.0, 1.0, 21))[:, 2]
    assert np.all((psi >= 3.1 - 1e-12) & (psi <= 2 * np.pi - 3.1 + 1e-12))
    assert_allclose(psi[-1] - psi[0], 2 * np.pi - 6.2, **CLOSED_FORM)  # +0.083 rad
    long = SplineTrajectory([0.0, 1.0], poses, unwrap_heading=False)
    assert_allclose(long.pose(1.0)[2] - long.pose(0.0)[2], -6.2, **CLOSED_FORM)


def test_spline_inputs_are_copied_read_only():
    times = np.array([0.0, 1.0, 2.0])
    poses = np.zeros((3, 3))
    traj = SplineTrajectory(times, poses)
    times[1] = 0.5
    poses[1, 0] = 9.0
    assert traj.times[1] == 1.0 and traj.poses[1, 0] == 0.0
    with pytest.raises(ValueError, match="read-only"):
        traj.times[0] = 3.0


# --------------------------------------------------------------------------------- errors
def test_domain_errors_name_time_and_domain():
    traj = spline_example()
    with pytest.raises(DomainError, match=r"t = -0\.5 s is outside the time domain \[0, 4\] s"):
        traj.pose([0.0, -0.5])
    with pytest.raises(DomainError, match=r"t = 4\.25 s .*\[0, 4\]"):
        traj.velocity(np.array([[1.0, 4.25]]))
    with pytest.raises(DomainError, match=r"t = nan"):
        traj.acceleration(np.nan)
    bounded = ExpressionTrajectory("log(t)", "0", t_start=0.5, t_end=2.0)
    with pytest.raises(DomainError, match=r"t = 0\.1 s .*\[0\.5, 2\]"):
        bounded.pose(0.1)
    half = ExpressionTrajectory("t", "t", t_start=0.0)
    with pytest.raises(DomainError, match=r"t = -1 s .*\[0, inf\]"):
        half.pose(-1.0)
    assert_allclose(half.pose(1e6), [1e6, 1e6, 0.0], **CLOSED_FORM)
    with pytest.raises(DomainError, match=r"t = inf"):
        line(velocity=(1.0, 0.0)).pose(np.inf)


def test_expression_errors_name_the_flag():
    traj = ExpressionTrajectory.from_strings("log(t)", "0", names=("--x", "--y", "--psi"))
    with pytest.raises(ExpressionError, match=r"--x: 'log\(t\)' is not finite at t = 0"):
        traj.pose([1.0, 0.0])
    with pytest.raises(ExpressionError, match=r"d/dt\(--x\).*at t = 0"):
        traj.velocity(0.0)
    with pytest.raises(ExpressionError, match=r"--psi: unknown name 'u'"):
        ExpressionTrajectory.from_strings("t", "t", "2*u")
    with pytest.raises(ExpressionError, match=r"^y: "):
        ExpressionTrajectory("t", "t^2")
    with pytest.raises(ShapeError):
        ExpressionTrajectory.from_strings("t", "t", names=("a", "b"))


def test_expression_trajectory_accepts_expressions():
    x = parse_expression("2*t", name="my-x")
    traj = ExpressionTrajectory(x, "3", psi="t/2")
    assert traj.x is x and traj.y.name == "y" and traj.psi.name == "psi"
    assert_allclose(traj.pose(2.0), [4.0, 3.0, 1.0], **CLOSED_FORM)
    assert str(traj) == "x(t) = 2*t, y(t) = 3, psi(t) = t/2"
    with pytest.raises(TypeError):
        ExpressionTrajectory(1.0, "t")
    with pytest.raises(DomainError, match="t_start"):
        ExpressionTrajectory("t", "t", t_start=2.0, t_end=1.0)
    with pytest.raises(AttributeError):
        traj.x = x  # frozen


@pytest.mark.parametrize(
    ("times", "poses", "error", "pattern"),
    [
        ([0.0, 1.0, 2.0], np.zeros((3, 2)), ShapeError, r"poses must have shape \(N, 3\)"),
        ([0.0], np.zeros((1, 3)), ShapeError, "at least 2 waypoints"),
        ([[0.0, 1.0]], np.zeros((2, 3)), ShapeError, r"times must have shape \(N,\)"),
        ([0.0, 1.0, 2.0], np.zeros((2, 3)), ShapeError, "times has 3 entries"),
        (
            [0.0, 1.0, 1.0, 2.0],
            np.zeros((4, 3)),
            DomainError,
            r"times\[2\] = 1 is not greater than times\[1\] = 1",
        ),
        ([0.0, 2.0, 1.0], np.zeros((3, 3)), DomainError, r"times\[2\].*times\[1\]"),
        ([0.0, np.nan], np.zeros((2, 3)), DomainError, r"times\[1\] = nan"),
        ([0.0, 1.0], [[0, 0, 0], [0, np.inf, 0]], DomainError, r"poses\[1, 1\] = inf"),
    ],
)
def test_spline_validation(times, poses, error, pattern):
    with pytest.raises(error, match=pattern):
        SplineTrajectory(times, poses)


def test_spline_bc_type_is_checked():
    with pytest.raises(DomainError, match="bc_type"):
        SplineTrajectory([0.0, 1.0], np.zeros((2, 3)), bc_type="periodic-ish")


def test_factory_validation():
    with pytest.raises(DomainError, match="radius"):
        circle(-1.0, 2.0)
    with pytest.raises(DomainError, match="period"):
        circle(1.0, 0.0)
    with pytest.raises(DomainError, match="heading"):
        circle(1.0, 2.0, heading="backwards")
    with pytest.raises(DomainError, match="size"):
        figure_eight(0.0, 2.0)
    with pytest.raises(ShapeError, match="velocity"):
        line(velocity=(1.0, 2.0, 3.0))
    with pytest.raises(ShapeError, match="start"):
        line(velocity=(1.0, 2.0), start=(0.0, 0.0))
    with pytest.raises(DomainError, match="speed"):
        diagonal_line(math.nan)
