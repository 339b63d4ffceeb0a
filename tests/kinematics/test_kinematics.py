"""Kinematics of any layout: ``docs/theory/kinematics.md`` (K1)–(K10).

Expected values are written from the conventions (``docs/conventions.md``): body x
forward, y left, counter-clockwise positive; wheel 1 front-left (+l1, +d1), 2 front-right
(+l1, −d2), 3 rear-left (−l2, +d1), 4 rear-right (−l2, −d2); the no-slip constraint of
wheel i is v_Oi · s_i = R_i φ̇_i sin δ_i with s_i = sin δ_i e1 − cos δ_i e2 (thesis §2.1).
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
import scipy.linalg
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from mecanum.errors import ConfigError, SingularConfigurationError
from mecanum.geometry import RobotSpec, WheelSpec, kiwi, mecanum_robot, x_drive
from mecanum.kinematics import (
    KinematicModel,
    forward_kinematics,
    inverse_kinematics,
    inverse_kinematics_world,
    least_squares_forward,
)

#: A handful of flops on numbers up to O(100) (rates of 10 mm wheels): round-off is
#: ≲ 100 · 10 · 2.2e-16 ≈ 2e-13, so 1e-12 relative / 1e-11 absolute still catches any
#: sign, lever-arm or wheel-order mistake (those are O(1) wrong).
EXACT = dict(rtol=1e-12, atol=1e-11)
#: A 3×3 solve with condition number ≤ MAX_COND (cases above are skipped) loses at most
#: log10(MAX_COND) digits: error ≲ 1e4 · 2.2e-16 · |x| ≈ 2e-12 · |x|; 1e-9 is a 500× margin.
ROUND_TRIP = dict(rtol=1e-9, atol=1e-9)
MAX_COND = 1e4
#: Sums of a dozen products: round-off ≲ 12 · 2.2e-16 of the sum of |terms|; 1e-12 is a margin.
SUM_ROUNDOFF = 1e-12

# Thesis §2.2 simulation robot.
L, D, R = 0.1, 0.05, 0.01
SQRT2 = math.sqrt(2.0)
SQRT3 = math.sqrt(3.0)

SEEDED = dict(derandomize=True, deadline=None)


# -- an independent statement of the constraint --------------------------------------------
def constraint_rates(robot: RobotSpec, twist) -> np.ndarray:
    """Wheel rates of one body twist, from v_O · s = R φ̇ sin δ written out with vectors."""
    vx, vy, w = twist
    out = []
    for wheel in robot.wheels:
        v_o = np.array([vx - w * wheel.y, vy + w * wheel.x])  # v_G + ω e_z × r
        h = wheel.heading
        e1 = np.array([math.cos(h), math.sin(h)])
        e2 = np.array([-math.sin(h), math.cos(h)])
        s = math.sin(wheel.roller_angle) * e1 - math.cos(wheel.roller_angle) * e2
        out.append(v_o @ s / (wheel.radius * math.sin(wheel.roller_angle)))
    return np.array(out)


def constraint_jacobian(robot: RobotSpec) -> np.ndarray:
    return np.column_stack([constraint_rates(robot, e) for e in np.eye(3)])


def omni_rates(robot: RobotSpec, twist) -> np.ndarray:
    """Omni wheels (δ = 90°, s = e1): rate = wheel-centre velocity along e1 / R."""
    vx, vy, w = twist
    return np.array(
        [
            ((vx - w * wh.y) * math.cos(wh.heading) + (vy + w * wh.x) * math.sin(wh.heading))
            / wh.radius
            for wh in robot.wheels
        ]
    )


def rot(a: float) -> np.ndarray:
    return np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])


# -- canonical motions on the thesis robot ---------------------------------------------------
V, W = 0.3, 0.7  # m/s, rad/s

THESIS_CANONICAL = {
    # all four wheels forward at v/R
    "forward": ((V, 0.0, 0.0), np.array([1, 1, 1, 1]) * V / R),
    # strafe left: the left wheels roll toward each other (front back, rear forward)
    "strafe_left": ((0.0, V, 0.0), np.array([-1, 1, 1, -1]) * V / R),
    # spin CCW: right wheels forward, left wheels back, lever arm l + d
    "spin_ccw": ((0.0, 0.0, W), np.array([-1, 1, -1, 1]) * W * (L + D) / R),
    # along (1, 1)/√2: wheel 1's and 4's rollers are across the motion, they stand still;
    # wheels 2 and 3: v_O·s = −(√2/2)·(vx + vy) = −V with s = (−√2/2, −√2/2), sin δ = −√2/2
    "diagonal": ((V / SQRT2, V / SQRT2, 0.0), np.array([0.0, SQRT2, SQRT2, 0.0]) * V / R),
    # Pure rotation W about wheel 1's centre (l, d): v_G = −ω e_z × (l, d) = (ω d, −ω l).
    # Wheel centres: v_O1 = 0; v_O2 = (2ωd, 0); v_O3 = (0, −2ωl); v_O4 = (2ωd, −2ωl).
    # φ̇ = v_O·s / (R sin δ): φ̇1 = 0; φ̇2 = (−√2 ωd)/(−√2/2 R) = 2ωd/R;
    # φ̇3 = (√2 ωl)/(−√2/2 R) = −2ωl/R; φ̇4 = (√2 ω(d + l))/(√2/2 R) = 2ω(l + d)/R.
    "turn_about_wheel1": (
        (W * D, -W * L, W),
        np.array([0.0, 2 * W * D, -2 * W * L, 2 * W * (L + D)]) / R,
    ),
}


@pytest.mark.parametrize("motion", THESIS_CANONICAL)
def test_thesis_canonical_inverse(thesis_model, motion):
    twist, expected = THESIS_CANONICAL[motion]
    assert_allclose(thesis_model.inverse(twist), expected, **EXACT)


@pytest.mark.parametrize("motion", THESIS_CANONICAL)
def test_thesis_canonical_forward_and_least_squares(thesis_model, motion):
    twist, rates = THESIS_CANONICAL[motion]
    for known in itertools.combinations(range(4), 3):
        res = thesis_model.forward(rates[list(known)], known=known)
        assert_allclose(res.twist_body, twist, **EXACT)
        assert_allclose(res.rates, rates, **EXACT)
        assert_allclose(res.residual, 0.0, **EXACT)
    res = thesis_model.least_squares(rates)
    assert_allclose(res.twist_body, twist, **EXACT)
    assert_allclose(res.residual, 0.0, **EXACT)


def test_turn_about_wheel1_leaves_its_centre_at_rest(thesis):
    # The twist of the off-centre turn really is a rotation about (l, d): v_G + ω × r_1 = 0.
    vx, vy, w = THESIS_CANONICAL["turn_about_wheel1"][0]
    assert_allclose([vx - w * D, vy + w * L], 0.0, atol=1e-15)
    assert thesis.wheels[0].x == L and thesis.wheels[0].y == D


WORLD_AT_90 = {
    # ψ = 90°: body +x points along world +y, body +y along world −x
    "world_+y_is_forward": ((0.0, V, 0.0), np.array([1, 1, 1, 1]) * V / R),
    "world_-x_is_strafe_left": ((-V, 0.0, 0.0), np.array([-1, 1, 1, -1]) * V / R),
    "world_+x_is_strafe_right": ((V, 0.0, 0.0), np.array([1, -1, -1, 1]) * V / R),
    "spin_is_frame_free": ((0.0, 0.0, W), np.array([-1, 1, -1, 1]) * W * (L + D) / R),
    # world (−1, 1)/√2 is body (1, 1)/√2
    "world_diagonal": ((-V / SQRT2, V / SQRT2, 0.0), np.array([0.0, SQRT2, SQRT2, 0.0]) * V / R),
}


@pytest.mark.parametrize("motion", WORLD_AT_90)
def test_thesis_canonical_world_frame_at_90_degrees(thesis, thesis_model, motion):
    velocity, expected = WORLD_AT_90[motion]
    assert_allclose(thesis_model.inverse_world(velocity, math.pi / 2), expected, **EXACT)
    assert_allclose(inverse_kinematics_world(thesis, velocity, math.pi / 2), expected, **EXACT)


def test_module_functions_match_the_model(thesis, thesis_model):
    twist, rates = THESIS_CANONICAL["turn_about_wheel1"]
    assert_allclose(inverse_kinematics(thesis, twist), rates, **EXACT)
    assert_allclose(forward_kinematics(thesis, rates[:3]).twist_body, twist, **EXACT)
    assert_allclose(least_squares_forward(thesis, rates).twist_body, twist, **EXACT)


# -- canonical motions on the omni presets -----------------------------------------------------
def _omni_twists(robot: RobotSpec) -> dict[str, tuple[float, float, float]]:
    w1 = robot.wheels[0]
    return {
        "forward": (V, 0.0, 0.0),
        "strafe_left": (0.0, V, 0.0),
        "spin_ccw": (0.0, 0.0, W),
        "diagonal": (V / SQRT2, V / SQRT2, 0.0),
        # rotation about wheel 1's centre: v_G = (ω y1, −ω x1)
        "turn_about_wheel1": (W * w1.y, -W * w1.x, W),
    }


@pytest.mark.parametrize("make", [kiwi, x_drive], ids=["kiwi", "x-drive"])
@pytest.mark.parametrize(
    "motion", ["forward", "strafe_left", "spin_ccw", "diagonal", "turn_about_wheel1"]
)
def test_omni_presets_canonical(make, motion):
    robot = make()
    twist = _omni_twists(robot)[motion]
    model = KinematicModel(robot)
    expected = omni_rates(robot, twist)
    assert_allclose(model.inverse(twist), expected, **EXACT)
    assert_allclose(model.least_squares(expected).twist_body, twist, **EXACT)
    if motion == "turn_about_wheel1":
        assert abs(expected[0]) < 1e-12


def test_kiwi_hand_values():
    # kiwi(): wheels at 60°, −60°, 180° on a 0.15 m circle, headings +90° (150°, 30°, 270°),
    # R = 0.03 m. A rate is the wheel-centre velocity along the heading, over R.
    rho, r = 0.15, 0.03
    model = KinematicModel(kiwi())
    assert_allclose(
        model.inverse([V, 0, 0]), np.array([-SQRT3 / 2, SQRT3 / 2, 0.0]) * V / r, **EXACT
    )
    assert_allclose(model.inverse([0, V, 0]), np.array([0.5, 0.5, -1.0]) * V / r, **EXACT)
    assert_allclose(model.inverse([0, 0, W]), np.full(3, W * rho / r), **EXACT)


def test_x_drive_hand_values():
    # x_drive(): corners (±0.2, ±0.2) m, headings 135°, 45°, 225°, −45°, R = 0.05 m.
    a, r = 0.2, 0.05
    h = 1 / SQRT2
    model = KinematicModel(x_drive())
    assert_allclose(model.inverse([V, 0, 0]), np.array([-h, h, -h, h]) * V / r, **EXACT)
    assert_allclose(model.inverse([0, V, 0]), np.array([h, h, -h, -h]) * V / r, **EXACT)
    assert_allclose(model.inverse([0, 0, W]), np.full(4, W * a * SQRT2 / r), **EXACT)


# -- the Jacobian against the constraint ------------------------------------------------------
def test_thesis_jacobian_hand_values(thesis_model):
    # Rows (R sin δ_i)⁻¹ [sin δ_i, −cos δ_i, c_i] (thesis §2.2 at ψ = 0), times R:
    # δ = ±45° gives [1, ∓1, ∓(l + d)]-type rows.
    expected = np.array([[1, -1, -(L + D)], [1, 1, L + D], [1, 1, -(L + D)], [1, -1, L + D]]) / R
    assert_allclose(thesis_model.jacobian, expected, **EXACT)


@st.composite
def robots(draw):
    """Asymmetric four-wheel robots with random roller angles (|δ| in 15°…165°)."""
    dims = [draw(st.floats(0.03, 0.5)) for _ in range(4)]
    radius = draw(st.floats(0.01, 0.1))
    deltas = [draw(st.sampled_from([-1.0, 1.0])) * draw(st.floats(15.0, 165.0)) for _ in range(4)]
    return mecanum_robot(
        l1=dims[0], l2=dims[1], d1=dims[2], d2=dims[3], radius=radius, roller_angles_deg=deltas
    )


twists = st.tuples(*[st.floats(-2.0, 2.0)] * 3)


@settings(max_examples=150, **SEEDED)
@given(robot=robots(), twist=twists)
def test_jacobian_matches_constraint_random_robots(robot, twist):
    model = KinematicModel(robot)
    assert_allclose(model.jacobian, constraint_jacobian(robot), **EXACT)
    assert_allclose(model.inverse(twist), constraint_rates(robot, twist), **EXACT)


# -- round trips ---------------------------------------------------------------------------------
def _cond(model: KinematicModel, known) -> float:
    # condition number of the known rows, the m/s columns times the RMS wheel distance so
    # that all three columns are rad/s per unit of comparable size
    L_ = model.length_scale
    return float(np.linalg.cond(model.jacobian[list(known)] * [L_, L_, 1.0]))


def assume_moves_everywhere(model: KinematicModel) -> None:
    """Skip drawn layouts that cannot move in every direction (e.g. all rollers parallel)."""
    assume(_cond(model, range(model.n_wheels)) < MAX_COND)


@pytest.mark.parametrize("known", list(itertools.combinations(range(4), 3)))
def test_thesis_round_trips_every_triple(thesis_model, known):
    rng = np.random.default_rng(20240501)
    nu = rng.uniform(-1, 1, (50, 3))
    rates = thesis_model.inverse(nu)
    res = thesis_model.forward(rates[:, list(known)], known=known)
    assert_allclose(res.twist_body, nu, **EXACT)
    assert_allclose(res.rates, rates, **EXACT)
    # inverse ∘ forward on arbitrary known rates (a square system always fits them)
    given_rates = rng.uniform(-100, 100, (50, 3))
    res = thesis_model.forward(given_rates, known=known)
    assert_allclose(thesis_model.inverse(res.twist_body)[:, list(known)], given_rates, **EXACT)
    assert_allclose(res.residual, 0.0, **EXACT)


@settings(max_examples=100, **SEEDED)
@given(robot=robots(), twist=twists, given_rates=st.tuples(*[st.floats(-50.0, 50.0)] * 3))
def test_round_trips_random_robots(robot, twist, given_rates):
    model = KinematicModel(robot)
    assume_moves_everywhere(model)
    rates = model.inverse(twist)
    checked = 0
    for known in itertools.combinations(range(4), 3):
        if _cond(model, known) > MAX_COND:
            continue
        checked += 1
        res = model.forward(rates[list(known)], known=known)
        assert_allclose(res.twist_body, twist, **ROUND_TRIP)
        back = model.forward(given_rates, known=known)
        scale = max(1.0, max(abs(g) for g in given_rates))
        assert_allclose(
            model.inverse(back.twist_body)[list(known)],
            given_rates,
            rtol=ROUND_TRIP["rtol"],
            atol=ROUND_TRIP["atol"] * scale,
        )
    assume(checked >= 1)


# -- least squares and the compatibility relation --------------------------------------------
#: Thesis robot: φ̇1 + φ̇2 = φ̇3 + φ̇4 for every rigid motion (ERRATA K3, printed there in
#: R sin δ_i φ̇_i terms as w = (1, −1, 1, −1); with sin δ = (s, −s, −s, s) that is this row).
THESIS_RELATION = np.array([1.0, 1.0, -1.0, -1.0]) / 2.0


def test_thesis_compatibility_relation(thesis_model):
    assert_allclose(thesis_model.compatibility, THESIS_RELATION[None, :], **EXACT)
    assert not thesis_model.compatibility.flags.writeable
    rng = np.random.default_rng(7)
    rates = thesis_model.inverse(rng.uniform(-1, 1, (20, 3)))
    assert_allclose(rates[:, 0] + rates[:, 1], rates[:, 2] + rates[:, 3], **EXACT)


def test_thesis_least_squares_residual_is_the_projection(thesis_model):
    rng = np.random.default_rng(11)
    rates = rng.uniform(-100, 100, (40, 4))
    res = thesis_model.least_squares(rates)
    expected_residual = np.outer(rates @ THESIS_RELATION, THESIS_RELATION)
    assert_allclose(res.residual, expected_residual, **EXACT)
    # the fitted rates are the compatible part, and they are what the twist produces
    assert_allclose(thesis_model.inverse(res.twist_body), rates - expected_residual, **EXACT)
    # a hand case: wheel 4 slips by +1 → w·φ̇ = −1/2 → residual −1/2 · w
    res = thesis_model.least_squares([1.0, 1.0, 1.0, 2.0])
    assert_allclose(res.residual, [-0.25, -0.25, 0.25, 0.25], **EXACT)


@settings(max_examples=100, **SEEDED)
@given(robot=robots(), twist=twists, noise=st.tuples(*[st.floats(-10.0, 10.0)] * 4))
def test_least_squares_random_robots(robot, twist, noise):
    model = KinematicModel(robot)
    assume_moves_everywhere(model)
    J = constraint_jacobian(robot)
    N = scipy.linalg.null_space(J.T)  # independent left null space, (4, 1)
    compatible = J @ np.asarray(twist)
    res = model.least_squares(compatible)
    assert_allclose(res.twist_body, twist, **ROUND_TRIP)
    scale = max(1.0, np.abs(compatible).max())
    assert_allclose(res.residual, 0.0, atol=ROUND_TRIP["atol"] * scale)
    rates = compatible + np.asarray(noise)
    res = model.least_squares(rates)
    scale = max(1.0, np.abs(rates).max())
    assert_allclose(
        res.residual, N @ (N.T @ rates), rtol=ROUND_TRIP["rtol"], atol=ROUND_TRIP["atol"] * scale
    )
    W_ = model.compatibility
    assert_allclose(W_.T @ W_, N @ N.T, **ROUND_TRIP)


# -- batch equals loop -------------------------------------------------------------------------
SHAPES = [(), (5,), (3, 4)]


@pytest.mark.parametrize("shape", SHAPES, ids=str)
def test_batch_equals_loop(shape):
    model = KinematicModel(
        mecanum_robot(
            l1=0.12, l2=0.08, d1=0.06, d2=0.045, radius=0.03, roller_angles_deg=(30, -40, -35, 50)
        )
    )
    rng = np.random.default_rng(3)
    nu = rng.uniform(-1, 1, (*shape, 3))
    psi = rng.uniform(-np.pi, np.pi, shape)
    rk = rng.uniform(-10, 10, (*shape, 3))
    r4 = rng.uniform(-10, 10, (*shape, 4))
    inv = model.inverse(nu)
    inv_w = model.inverse_world(nu, psi)
    fwd = model.forward(rk, known=(1, 2, 3))
    ls = model.least_squares(r4)
    assert inv.shape == inv_w.shape == fwd.rates.shape == ls.rates.shape == (*shape, 4)
    assert fwd.twist_body.shape == ls.twist_body.shape == (*shape, 3)
    assert fwd.residual.shape == (*shape, 3) and ls.residual.shape == (*shape, 4)
    for idx in np.ndindex(*shape):
        assert_allclose(inv[idx], model.inverse(list(nu[idx])), **EXACT)
        assert_allclose(inv_w[idx], model.inverse_world(list(nu[idx]), float(psi[idx])), **EXACT)
        one = model.forward(list(rk[idx]), known=(1, 2, 3))
        assert_allclose(fwd.twist_body[idx], one.twist_body, **EXACT)
        assert_allclose(fwd.rates[idx], one.rates, **EXACT)
        assert_allclose(fwd.residual[idx], one.residual, **EXACT)
        one = model.least_squares(list(r4[idx]))
        assert_allclose(ls.twist_body[idx], one.twist_body, **EXACT)
        assert_allclose(ls.residual[idx], one.residual, **EXACT)
        assert_allclose(model.rates_of(*map(float, nu[idx])), inv[idx], **EXACT)


def test_inverse_over_several_chunks_is_every_row_once(thesis_model):
    # the batched inverse runs one matmul per _CHUNK rows: two chunks and a short tail (also
    # as (2, m, 3)), each row against its own three-term sum (another order: round-off only)
    from mecanum import kinematics

    count = 2 * kinematics._CHUNK + 6
    nu = np.random.default_rng(9).uniform(-1, 1, (count, 3))
    jac = np.asarray(thesis_model.jacobian)
    expected = nu[:, 0:1] * jac[:, 0] + nu[:, 1:2] * jac[:, 1] + nu[:, 2:3] * jac[:, 2]
    out = np.full((count, jac.shape[0]), np.nan)
    assert thesis_model.inverse(nu, out=out) is out
    assert_allclose(out, expected, **EXACT)
    assert_allclose(thesis_model.inverse(nu.reshape(2, -1, 3)).reshape(count, -1), expected,
                    **EXACT)  # fmt: skip


def test_inverse_world_broadcasts_one_heading(thesis_model):
    nu = np.random.default_rng(5).uniform(-1, 1, (6, 3))
    assert_allclose(
        thesis_model.inverse_world(nu, 0.4),
        [thesis_model.inverse_world(v, 0.4) for v in nu],
        **EXACT,
    )


@settings(max_examples=200, **SEEDED)
@given(robot=robots(), twist=twists)
def test_rates_of_equals_inverse(robot, twist):
    model = KinematicModel(robot)
    fast = model.rates_of(*twist)
    assert isinstance(fast, tuple) and all(type(r) is float for r in fast)
    assert_allclose(fast, model.inverse(twist), **EXACT)


def test_inputs_untouched_and_arrays_read_only(thesis_model):
    nu = np.array([[0.1, 0.2, 0.3]])
    before = nu.copy()
    thesis_model.inverse(nu)
    thesis_model.inverse_world(nu, np.array([0.5]))
    assert_allclose(nu, before, rtol=0, atol=0)
    assert not thesis_model.jacobian.flags.writeable
    assert not thesis_model.solver((0, 1, 2)).flags.writeable
    assert KinematicModel.of(thesis_model.robot) is KinematicModel.of(thesis_model.robot)


# -- frame invariance and power duality --------------------------------------------------------
@settings(max_examples=200, **SEEDED)
@given(
    robot=robots(),
    velocity=twists,
    psi=st.floats(-math.pi, math.pi),
    alpha=st.floats(-math.pi, math.pi),
)
def test_rotating_the_world_leaves_wheel_rates_unchanged(robot, velocity, psi, alpha):
    model = KinematicModel(robot)
    v = np.asarray(velocity)
    rotated = np.concatenate([rot(alpha) @ v[:2], v[2:]])
    scale = max(1.0, np.abs(model.inverse_world(v, psi)).max())
    assert_allclose(
        model.inverse_world(rotated, psi + alpha),
        model.inverse_world(v, psi),
        rtol=EXACT["rtol"],
        atol=EXACT["rtol"] * scale,
    )


@settings(max_examples=200, **SEEDED)
@given(robot=robots(), twist=twists, torques=st.tuples(*[st.floats(-1.0, 1.0)] * 4))
def test_power_duality(robot, twist, torques):
    """τ·φ̇ = (J_Bᵀ τ)·ν, and J_Bᵀ τ is the wrench of the roller forces.

    A free roller transmits force only along its axis s: F_i = f_i s_i. The wheel
    torque's power τ_i φ̇_i equals F_i · v_Oi = f_i R φ̇_i sin δ_i, so
    f_i = τ_i / (R_i sin δ_i); the wrench on G is (Σ F_i, Σ r_i × F_i).
    """
    model = KinematicModel(robot)
    tau, nu = np.asarray(torques), np.asarray(twist)
    J = model.jacobian
    scale = np.abs(tau) @ np.abs(J) @ np.abs(nu)  # Σ |τ_i J_ij ν_j|
    wrench = J.T @ tau
    assert abs(tau @ model.inverse(nu) - wrench @ nu) <= SUM_ROUNDOFF * scale
    force, moment = np.zeros(2), 0.0
    for wh, t in zip(robot.wheels, tau, strict=True):
        h, d = wh.heading, wh.roller_angle
        e1 = np.array([math.cos(h), math.sin(h)])
        e2 = np.array([-math.sin(h), math.cos(h)])
        f = t / (wh.radius * math.sin(d)) * (math.sin(d) * e1 - math.cos(d) * e2)
        force += f
        moment += wh.x * f[1] - wh.y * f[0]
    bound = SUM_ROUNDOFF * (np.abs(tau) @ np.abs(J)).max()
    assert_allclose(wrench, [force[0], force[1], moment], rtol=0, atol=bound)


# -- layouts that cannot move in every direction ----------------------------------------------
def no_strafe_robot() -> RobotSpec:
    """Four omni wheels at the corners, all rolling along body x: nothing sees a sideways slide."""
    corners = [(0.1, 0.1), (0.1, -0.1), (-0.1, 0.1), (-0.1, -0.1)]
    return RobotSpec(
        name="no-strafe",
        wheels=tuple(
            WheelSpec(name=f"w{i + 1}", x=x, y=y, radius=0.02, roller_angle=math.pi / 2)
            for i, (x, y) in enumerate(corners)
        ),
    )


#: the point the roller-axis lines of ``concurrent_robot`` meet, body frame [m]
P = (0.05, 0.02)


def concurrent_robot() -> RobotSpec:
    """Three omni wheels on a circle about P, rolling radially: every roller axis meets P."""
    rho = 0.15
    return RobotSpec(
        name="concurrent",
        wheels=tuple(
            WheelSpec(
                name=f"w{i + 1}",
                x=P[0] + rho * math.cos(a),
                y=P[1] + rho * math.sin(a),
                radius=0.02,
                roller_angle=math.pi / 2,
                heading=a,
            )
            for i, a in enumerate((0.3, 2.4, 4.0))
        ),
    )


def test_no_strafe_layout_report():
    model = KinematicModel(no_strafe_robot())
    rep = model.report()
    assert rep.rank == 2 and rep.dof == 2
    assert rep.condition_number == math.inf
    (u,) = rep.uncontrolled
    twist = np.array([u[0] * rep.length_scale, u[1] * rep.length_scale, u[2]])
    assert_allclose(np.abs(twist / np.linalg.norm(twist)), [0.0, 1.0, 0.0], atol=1e-12)
    assert_allclose(model.inverse(twist), 0.0, atol=1e-12)
    assert rep.compatibility.shape == (2, 4)
    text = rep.describe()
    assert "cannot" in text and "only 2 degree(s) of freedom" in text
    assert "translation along (0, 1)" in text


@pytest.mark.parametrize("known", [*itertools.combinations(range(4), 3), (0, 1, 2, 3)])
def test_no_strafe_layout_forward_raises_naming_the_set(known):
    model = KinematicModel(no_strafe_robot())
    names = "{" + ", ".join(str(k + 1) for k in known) + "}"
    with pytest.raises(SingularConfigurationError, match=names.replace("{", r"\{")) as info:
        model.forward([1.0] * len(known), known=known)
    assert "translation along (0, 1)" in str(info.value)


def test_concurrent_roller_axes_are_singular():
    model = KinematicModel(concurrent_robot())
    rep = model.report()
    assert rep.rank == 2
    # the rotation about P turns no wheel: twist ∝ (ω P_y, −ω P_x, ω)
    (u,) = rep.uncontrolled
    twist = np.array([u[0] * rep.length_scale, u[1] * rep.length_scale, u[2]])
    assert_allclose(twist / twist[2], [P[1], -P[0], 1.0], atol=1e-12)
    assert_allclose(omni_rates(model.robot, (P[1], -P[0], 1.0)), 0.0, atol=1e-14)
    assert "rotation about the point (0.05, 0.02) m" in rep.describe()
    with pytest.raises(SingularConfigurationError, match=r"\{1, 2, 3\}.*rotation about the point"):
        model.forward([1.0, 2.0, 3.0], known=(0, 1, 2))


def test_fewer_than_three_known_wheels_raise(thesis_model):
    with pytest.raises(SingularConfigurationError, match=r"\{1, 4\}.*at least 3"):
        thesis_model.forward([1.0, 2.0], known=(0, 3))
    with pytest.raises(SingularConfigurationError, match=r"\{2\}"):
        thesis_model.forward([1.0], known=(1,))


@pytest.mark.parametrize("known", [(0, 1, 4), (-1, 0, 1), (0, 1, 1)])
def test_bad_known_wheel_indices_raise_config_error(thesis_model, known):
    with pytest.raises(ConfigError, match="known wheels"):
        thesis_model.forward([1.0, 2.0, 3.0], known=known)


def test_thesis_report(thesis_model):
    rep = thesis_model.report()
    assert rep.rank == 3 and rep.uncontrolled == ()
    # The columns of R·J_B, (1,1,1,1), (−1,1,1,−1), (l+d)(−1,1,−1,1), are orthogonal; scaled by
    # diag(L, L, 1) with L = √(l² + d²) (RMS wheel distance) their norms 2L, 2L, 2(l + d), over
    # R, are the singular values.
    ls = math.hypot(L, D)
    assert rep.length_scale == pytest.approx(ls, rel=1e-15)
    assert_allclose(
        sorted(rep.singular_values), sorted([2 * ls / R, 2 * ls / R, 2 * (L + D) / R]), rtol=1e-12
    )
    text = rep.describe()
    assert "3 degrees of freedom" in text
    assert "φ̇1 + φ̇2 - φ̇3 - φ̇4 = 0" in text
