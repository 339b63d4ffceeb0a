"""Tests of mecanum.studies.towing: footprints, swept path, hitch angle, jackknife."""

from __future__ import annotations

import dataclasses
import math
from types import SimpleNamespace

import numpy as np
import pytest
from numpy.testing import assert_allclose

from mecanum.articulated import TrailerSpec, simulate_trailer
from mecanum.errors import ConfigError, DomainError
from mecanum.geometry import preset
from mecanum.kinematics import inverse_kinematics
from mecanum.studies.towing import (
    detect_jackknife,
    footprints,
    hitch_angle,
    swept_path,
)

L, P, RT = 0.3, 0.1, 0.0645
#: Rigid-body placement of rectangles: a rotation and a translation, round-off only.
EXACT = dict(rtol=0, atol=1e-12)
#: Offsets measured on a straight path: the normal is exact, the boundary is flat, so the
#: only error is round-off in the projections.
STRAIGHT = 1e-12
#: Integrated runs (DOP853, rtol 1e-10 of the default): angles good to ~1e-9 rad.
INTEGRATED_ANGLE = 1e-7

# Thesis robot: wheels at (±0.1, ±0.05) m, R = 0.01 m → footprint 0.22 m × 0.12 m.
ROBOT_LENGTH, ROBOT_WIDTH = 0.22, 0.12
# Default trailer footprint: 2 R_t × (2 p + 2 R_t).
TRAILER_LENGTH, TRAILER_WIDTH = 2 * RT, 2 * P + 2 * RT


def fixed_trailer(**kw) -> TrailerSpec:
    return TrailerSpec(
        rod_length=L,
        half_track=P,
        wheel_radius=RT,
        wheel_type="conventional",
        joint="fixed",
        **kw,
    )


@pytest.fixture(scope="module")
def thesis():
    return preset("thesis")


@pytest.fixture(scope="module")
def straight_run(thesis):
    """Scenario 2, wheels 1–3 at 5 rad/s: 0.05 m/s straight ahead, trailer aligned."""
    return simulate_trailer(
        thesis, fixed_trailer(), [lambda t: 5.0] * 3, known=(0, 1, 2), t_end=20.0, dt=0.1
    )


R_CIRCLE, V = 0.5, 0.05


@pytest.fixture(scope="module")
def circle_run(thesis):
    """G on a left circle of radius r at v, the trailer started in its steady state."""
    rates = inverse_kinematics(thesis, [V, 0.0, V / R_CIRCLE])
    period = 2 * math.pi * R_CIRCLE / V
    return simulate_trailer(
        thesis,
        fixed_trailer(),
        [lambda t, w=w: float(w) for w in rates[:3]],
        known=(0, 1, 2),
        t_end=1.25 * period,  # more than one lap: every station sees the steady band
        dt=0.1,
        theta0=-math.asin(L / R_CIRCLE),
    )


# -- footprints ---------------------------------------------------------------------------------


def test_default_footprints_are_the_wheel_boxes(thesis, straight_run):
    fp = footprints(thesis, fixed_trailer(), straight_run)
    assert fp.robot.shape == fp.trailer.shape == (straight_run.t.size, 4, 2)
    assert fp.robot_box == pytest.approx((-0.11, 0.11, -0.06, 0.06), abs=1e-15)
    assert fp.trailer_box == pytest.approx((-RT, RT, -P - RT, P + RT), abs=1e-15)
    x = straight_run.pose[-1, 0]
    assert_allclose(fp.robot[-1], [[x - 0.11, -0.06], [x + 0.11, -0.06], [x + 0.11, 0.06],
                                   [x - 0.11, 0.06]], **EXACT)  # fmt: skip
    assert_allclose(fp.trailer[-1].mean(axis=0), straight_run.trailer_centre[-1], **EXACT)


def test_explicit_sizes_rotate_with_the_bodies(thesis):
    run = SimpleNamespace(
        t=np.zeros(1),
        pose=np.array([[1.0, 2.0, math.pi / 2]]),
        theta=np.array([math.pi]),
        trailer_centre=np.array([[0.0, 0.0]]),
    )
    fp = footprints(thesis, fixed_trailer(), run, robot_size=(0.4, 0.2), trailer_size=(0.2, 0.6))
    # heading +y: the rear-right corner (−0.2, −0.1) of the body lands at (1.1, 1.8)
    assert_allclose(fp.robot[0, 0], [1.1, 1.8], **EXACT)
    # heading −x: the trailer's rear-right corner (−0.1, −0.3) lands at (0.1, 0.3)
    assert_allclose(fp.trailer[0, 0], [0.1, 0.3], **EXACT)
    with pytest.raises(ConfigError, match=r"robot_size must be two finite lengths > 0"):
        footprints(thesis, fixed_trailer(), run, robot_size=(0.4, -1.0))


# -- swept path -------------------------------------------------------------------------------


def test_straight_towing_width_is_the_wider_footprint(thesis, straight_run):
    tr = fixed_trailer()
    sp = swept_path(thesis, tr, straight_run)
    assert sp.max_width == pytest.approx(max(ROBOT_WIDTH, TRAILER_WIDTH), abs=STRAIGHT)
    # The trailer's front edge ends l − R_t behind the last station: the band there is
    # the robot's alone; everywhere else the trailer's.
    robot_only = sp.station > sp.station[-1] - (L - RT) + sp.bin_width
    trailer_too = sp.station < sp.station[-1] - (L - RT) - sp.bin_width
    assert robot_only.any() and trailer_too.any()
    assert_allclose(sp.width[robot_only], ROBOT_WIDTH, rtol=0, atol=STRAIGHT)
    assert_allclose(sp.left_offset[trailer_too], TRAILER_WIDTH / 2, rtol=0, atol=STRAIGHT)
    assert_allclose(sp.left_boundary[:, 1], sp.left_offset, **EXACT)  # normal is +y
    # A wide robot with a narrow trailer: the robot decides.
    sp2 = swept_path(thesis, tr, straight_run, robot_size=(0.22, 0.4))
    assert sp2.max_width == pytest.approx(0.4, abs=STRAIGHT)


def test_straight_towing_area_is_the_union_of_two_strips(thesis, straight_run):
    sp = swept_path(thesis, fixed_trailer(), straight_run)
    x0, x1 = straight_run.pose[0, 0], straight_run.pose[-1, 0]
    robot = (x1 - x0 + ROBOT_LENGTH) * ROBOT_WIDTH
    trailer = (x1 - x0 + TRAILER_LENGTH) * TRAILER_WIDTH
    overlap = (min(x1 + 0.11, x1 - L + RT) - max(x0 - 0.11, x0 - L - RT)) * ROBOT_WIDTH
    exact = robot + trailer - overlap
    # Raster: the cells cut by the boundary (perimeter × resolution) bound the error.
    perimeter = 2 * (x1 - x0 + 0.11 + L + RT) + 2 * TRAILER_WIDTH
    assert sp.area == pytest.approx(exact, abs=perimeter * sp.area_resolution)


def test_circle_width_is_the_steady_offtracking_closed_form(thesis, circle_run):
    """G on radius r, hitch at G: T runs on sqrt(r² − l²), the rod tangent to T's circle.

    About the centre C the robot's outer corners are at sqrt((r + w/2)² + (L/2)²), its
    inner edge at r − w/2; the trailer's inner edge (midpoint, the nearest point to C) at
    ρ_T − W/2 and its outer corners at sqrt((ρ_T + W/2)² + (L_T/2)²). Measured along the
    radial normal of G's path the band is [inner, outer].
    """
    tr = fixed_trailer()
    rho_T = math.sqrt(R_CIRCLE**2 - L**2)
    # the trailer centre is at steady state all along
    centre_radius = np.linalg.norm(circle_run.trailer_centre - [0.0, R_CIRCLE], axis=-1)
    assert_allclose(centre_radius, rho_T, rtol=0, atol=1e-8)
    outer = max(
        math.hypot(R_CIRCLE + ROBOT_WIDTH / 2, ROBOT_LENGTH / 2),
        math.hypot(rho_T + TRAILER_WIDTH / 2, TRAILER_LENGTH / 2),
    )
    inner = min(R_CIRCLE - ROBOT_WIDTH / 2, rho_T - TRAILER_WIDTH / 2)
    sp = swept_path(thesis, tr, circle_run)
    h = sp.bin_width
    # Bin tolerance: points up to h/2 off the station's radial line change their offset by
    # ρ (1 − cos(h / 2r)) ≤ ρ (h / 2r)² / 2; edge points every h/2 miss an extreme by
    # (h/4)²/(2ρ); the sample chords sag κ Δs²/8. With h = Δs = 5 mm all ≲ 1e-5 m.
    bin_tol = outer * (h / (2 * R_CIRCLE)) ** 2 + (h / 4) ** 2 / inner + h**2 / R_CIRCLE
    assert sp.max_width >= ROBOT_WIDTH
    assert sp.max_width == pytest.approx(outer - inner, abs=bin_tol)
    # Left turn: left is inwards (towards C), the right side is the outer one.
    # Stations passed once (the path overlaps itself over its first and last quarter lap,
    # where a point goes to one of the two passes, see the module notes):
    lap = 2 * math.pi * R_CIRCLE
    steady = (sp.station > 0.3 * lap) & (sp.station < 0.95 * lap)
    assert_allclose(sp.right_offset[steady], -(outer - R_CIRCLE), rtol=0, atol=bin_tol)
    assert_allclose(sp.left_offset[steady], R_CIRCLE - inner, rtol=0, atol=bin_tol)
    right_r = np.linalg.norm(sp.right_boundary[steady] - [0.0, R_CIRCLE], axis=-1)
    assert_allclose(right_r, outer, rtol=0, atol=bin_tol)
    # the union over more than a lap is the annulus, to the raster tolerance
    annulus = math.pi * (outer**2 - inner**2)
    perimeter = 2 * math.pi * (outer + inner)
    assert sp.area == pytest.approx(annulus, abs=perimeter * sp.area_resolution)
    # and the articulation is the steady one, β − ψ = −asin(l/r)
    assert_allclose(hitch_angle(circle_run).at_robot, -math.asin(L / R_CIRCLE), rtol=0,
                    atol=INTEGRATED_ANGLE)  # fmt: skip


def test_swept_path_rejects_a_standing_robot(thesis):
    z = np.zeros(3)
    run = SimpleNamespace(
        t=np.arange(3.0),
        pose=np.column_stack([[0.0, 1.0, 1.0], z, z]),
        theta=z,
        trailer_centre=np.column_stack([[-0.3, 0.7, 0.7], z]),
    )
    with pytest.raises(DomainError, match=r"stands still between t = 1 s and t = 2 s"):
        swept_path(thesis, fixed_trailer(), run)


# -- hitch angle and jackknife --------------------------------------------------------------------


def test_aligned_straight_towing_has_zero_hitch_angle(straight_run):
    a = hitch_angle(straight_run)
    assert a.at_trailer is None  # fixed joint: β ≡ θ
    assert_allclose(a.at_robot, 0.0, rtol=0, atol=0)
    report = detect_jackknife(straight_run, fixed_trailer(), limit=math.radians(30))
    assert not report.exceeded and not report.jackknifing
    assert report.peak_angle == 0.0
    assert "stays within the limit 30°" in report.describe()


def test_reversing_jackknifes_at_the_closed_form_time(thesis):
    """Reversing straight at v: tan(θ/2) = tan(θ0/2) e^(v t / l) (TR4 with x = −v t)."""
    w, theta0, limit = 5.0, 0.05, math.radians(60)
    run = simulate_trailer(
        thesis, fixed_trailer(), [lambda t: -w] * 3, known=(0, 1, 2), t_end=20.0, dt=0.1,
        theta0=theta0,
    )  # fmt: skip
    v = 0.01 * w
    assert_allclose(
        run.theta, 2 * np.arctan(math.tan(theta0 / 2) * np.exp(v * run.t / L)),
        rtol=0, atol=INTEGRATED_ANGLE,
    )  # fmt: skip
    spec = dataclasses.replace(fixed_trailer(), hitch_angle_limit=limit)
    report = detect_jackknife(run, spec)
    t_star = L / v * math.log(math.tan(limit / 2) / math.tan(theta0 / 2))
    assert report.exceeded and report.first_joint == "robot hitch (β − ψ)"
    # linear interpolation in a convex-then-concave curve over dt = 0.1 s: ≪ one step
    assert report.first_time == pytest.approx(t_star, abs=0.1 * 0.1)
    assert report.peak_time == run.t[-1]
    assert report.growing_at_end and report.reversing_at_end and report.jackknifing
    assert "jackknifing" in report.describe()
    # Driving forward from the same misalignment the trailer straightens: no jackknife.
    forward = simulate_trailer(
        thesis, fixed_trailer(), [lambda t: w] * 3, known=(0, 1, 2), t_end=5.0, dt=0.1,
        theta0=theta0,
    )  # fmt: skip
    rep = detect_jackknife(forward, spec)
    assert not rep.exceeded and not rep.growing_at_end and not rep.reversing_at_end
    assert rep.peak_time == 0.0 and rep.peak_angle == pytest.approx(theta0, abs=1e-15)


def test_free_joint_reports_the_trailer_joint():
    tr = TrailerSpec(rod_length=L, half_track=P, wheel_radius=RT,
                     wheel_type="conventional", joint="free")  # fmt: skip
    t = np.linspace(0.0, 1.0, 11)
    run = SimpleNamespace(
        t=t, pose=np.zeros((11, 3)), beta=0.1 * t, theta=-0.5 * t,
        velocity_world=np.tile([-0.1, 0.0, 0.0], (11, 1)),
    )  # fmt: skip
    report = detect_jackknife(run, tr, limit=0.3)
    assert report.first_joint == "trailer joint (β − θ)"
    assert report.first_time == pytest.approx(0.5, abs=1e-12)  # |0.6 t| = 0.3
    assert report.peak_angle == pytest.approx(0.6, abs=1e-12)
    with pytest.raises(ConfigError, match="needs a limit"):
        detect_jackknife(run, tr)


def test_a_towing_run_works_the_same(thesis):
    """simulate_towing with a prescribed reversing line: the same (T13) closed form."""
    from mecanum.trailer_dynamics import simulate_towing
    from mecanum.trajectory import line

    theta0, limit, v = 0.05, math.radians(60), 0.05
    spec = fixed_trailer(mass=0.5, inertia=3e-3)
    run = simulate_towing(
        thesis, spec, robot_trajectory=line(velocity=(-v, 0.0)), t_end=20.0, dt=0.1,
        theta0=theta0,
    )  # fmt: skip
    report = detect_jackknife(run, dataclasses.replace(spec, hitch_angle_limit=limit))
    t_star = L / v * math.log(math.tan(limit / 2) / math.tan(theta0 / 2))
    assert report.jackknifing
    assert report.first_time == pytest.approx(t_star, abs=0.1 * 0.1)
    sp = swept_path(thesis, spec, run)
    assert sp.max_width > TRAILER_WIDTH  # the trailer swings out sideways while it folds
    assert sp.max_corner_step < sp.bin_width * 2
