"""The thesis' printed equations (8)–(10) against the corrected dynamics.

``docs/theory/dynamics.md`` (D1)–(D10) derives the correct equations; its section
"Where the thesis as printed differs" cites the tests below, one per erratum
(``ERRATA.md`` D1–D13, S2–S3). The corrected printed form must equal the reduced
(D7) and KKT (D5) forms; the printed form must fail the power balance (D8) exactly
where the errata say, and coincide with the correct form where they say it does.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from mecanum.dynamics.kkt import KKTModel
from mecanum.dynamics.printed import (
    PrintedThesisModel,
    ThesisParameters,
    simulate_printed,
)
from mecanum.dynamics.reduced import DynamicModel
from mecanum.errors import ConfigError, ShapeError, SimulationError
from mecanum.frames import body_to_world, world_to_body
from mecanum.geometry import BodySpec, RobotSpec, WheelSpec, kiwi, mecanum_robot
from robots import printed_asymmetric_robot as asymmetric_robot

#: Two independent solves of the same linear equations: the printed-form 3×3 solve and
#: the reduced 3×3 (or KKT 11×11) solve. Both lose at most log10(cond) digits; the test
#: asserts cond(A) < MAX_COND, so the error is ≲ 1e5 · 2.2e-16 ≈ 2e-11 of the largest
#: acceleration (measured: ≤ 1e-14). 1e-10 catches any wrong coefficient (those are O(m_w L)).
SOLVE = 1e-10
MAX_COND = 1e5
#: Sums of a few products of O(1) numbers: round-off ≲ 10 · 2.2e-16.
SUM_ROUNDOFF = 1e-13
#: DOP853 at rtol 1e-11 on smooth 5 s runs: the global error of T and of W is ≲ 1e-10
#: relative (measured ≈ 1e-13); 1e-8 is a comfortable bound that still proves the balance.
POWER_BALANCE_CORRECT = 1e-8
#: The printed form must miss the balance by more than this fraction (measured 0.41).
POWER_BALANCE_PRINTED = 0.1
#: Closed forms that are polynomials in t of degree ≤ 3: DOP853 (order 8) integrates them
#: exactly, so only round-off remains (measured 2e-15 relative).
POLYNOMIAL = 1e-12

SEED = 20240519


# -- robots ------------------------------------------------------------------------------------
def errata_d11_robot() -> RobotSpec:
    """The off-centre case of ERRATA D11, rebuilt: (m_G, J_Gzz, m_w, J_w22, J_w33) = (2, 3, 0.5,
    0.2, 0.3) in SI. The errata do not give the geometry; these inertias are those of a 4 m × 2 m
    chassis (2 (4² + 2²)/12 = 3.3 kg·m²) on wheels of about 1 m radius (½ · 0.5 · 1.1² = 0.3),
    so: l1 = 2.4, l2 = 1.6, d1 = 1.2, d2 = 0.8, R = 1.0 m — G lies 0.4 m ahead of and 0.2 m left
    of the wheels' centre. δ = (45, −45, −45, 45)°."""
    return mecanum_robot(
        l1=2.4,
        l2=1.6,
        d1=1.2,
        d2=0.8,
        radius=1.0,
        body=BodySpec(mass=2.0, inertia=3.0),
        wheel_mass=0.5,
        wheel_inertia_vertical=0.2,
        wheel_inertia_axle=0.3,
    )


def thesis_unit_robot() -> RobotSpec:
    """Figs 2.10/2.11 as printed (ERRATA D12): l = 100, d = 50, R = 10 (the thesis' mm, taken
    as numbers), every mass and inertia 1, torques in the matching unit."""
    return mecanum_robot(
        l1=100.0,
        l2=100.0,
        d1=50.0,
        d2=50.0,
        radius=10.0,
        body=BodySpec(mass=1.0, inertia=1.0),
        wheel_mass=1.0,
        wheel_inertia_axle=1.0,
        wheel_inertia_vertical=1.0,
    )


# -- independent statements --------------------------------------------------------------------
def world_acceleration_of(model: DynamicModel, psi, velocity_world, torques) -> np.ndarray:
    """(ẍ, ÿ, ψ̈) from the reduced form (D7): world acceleration = R(ψ) (v̇ + ω E v)."""
    nu = world_to_body(velocity_world, psi)
    nu_dot = model.acceleration(nu, torques)
    w = nu[..., 2]
    body = np.stack(
        [nu_dot[..., 0] - w * nu[..., 1], nu_dot[..., 1] + w * nu[..., 0], nu_dot[..., 2]], axis=-1
    )
    return body_to_world(body, psi)


def random_states(rng, n):
    psi = rng.uniform(-math.pi, math.pi, n)
    vel = rng.normal(size=(n, 3)) * (1.0, 1.0, 3.0)
    tau = rng.normal(size=(n, 4))
    return psi, vel, tau


# -- the corrected printed form is the correct dynamics ----------------------------------------
def test_corrected_printed_form_equals_reduced_and_kkt_forms():
    """ERRATA D7, D8 (correct coefficients) with D9, D10 applied: at 20 random states of an
    off-centre robot with δ ≠ ±45°, (8)–(10) give the accelerations of (D7) and of (D5)."""
    robot = asymmetric_robot()
    printed = PrintedThesisModel(robot, corrected=True)
    reduced, kkt = DynamicModel(robot), KKTModel(robot)
    rng = np.random.default_rng(SEED)
    for psi, vel, tau in zip(*random_states(rng, 20), strict=True):
        A, _ = printed.coefficients(psi)
        assert np.linalg.cond(A) < MAX_COND
        acc = printed.accelerations(psi, vel, tau)
        scale = np.abs(acc).max()
        assert_allclose(
            acc, world_acceleration_of(reduced, psi, vel, tau), rtol=0, atol=SOLVE * scale
        )
        rates = reduced.kinematics.inverse(world_to_body(vel, psi))
        qdd, _ = kkt.solve(np.r_[0.0, 0.0, psi, np.zeros(4)], np.r_[vel, rates], tau)
        assert_allclose(acc, qdd[:3], rtol=0, atol=SOLVE * scale)


def test_corrected_printed_form_balances_power_at_every_state():
    """(D8) as an identity: dT/dt = νᵀ M_r ν̇ = Σ M_i φ̇_i with ν̇ from the corrected (8)–(10)."""
    robot = asymmetric_robot()
    printed = PrintedThesisModel(robot, corrected=True)
    reduced = DynamicModel(robot)
    rng = np.random.default_rng(SEED + 1)
    psi, vel, tau = random_states(rng, 20)
    acc = printed.accelerations(psi, vel, tau)
    nu = world_to_body(vel, psi)
    a_body = world_to_body(acc, psi)
    w = nu[:, 2]
    nu_dot = np.stack([a_body[:, 0] + w * nu[:, 1], a_body[:, 1] - w * nu[:, 0], acc[:, 2]], -1)
    power_kinetic = np.einsum("ni,ij,nj->n", nu, reduced.reduced_mass, nu_dot)
    power_input = np.einsum("ni,ni->n", tau, reduced.kinematics.inverse(nu))
    scale = np.abs(power_input).max()
    assert_allclose(power_kinetic, power_input, rtol=0, atol=SOLVE * scale)


def test_batch_equals_loop():
    robot = asymmetric_robot()
    rng = np.random.default_rng(SEED + 2)
    psi, vel, tau = random_states(rng, 7)
    for corrected in (False, True):
        model = PrintedThesisModel(robot, corrected=corrected)
        A, B = model.coefficients(psi)
        acc = model.accelerations(psi, vel, tau)
        assert A.shape == B.shape == (7, 3, 3) and acc.shape == (7, 3)
        for k in range(7):
            A1, B1 = model.coefficients(psi[k])
            assert_allclose(A[k], A1, rtol=0, atol=0)
            assert_allclose(B[k], B1, rtol=0, atol=0)
            assert_allclose(acc[k], model.accelerations(psi[k], vel[k], tau[k]), rtol=1e-14)


# -- exactly what the printed form changes: D9 and D10, nothing else ---------------------------
def test_printed_and_corrected_differ_only_in_a33_a34_a35():
    """ERRATA D9: a33 lacks 2 m_w (l1² + l2² + d1² + d2²). D10: a34, a35 carry spurious parts
    2 m_w (−Δl cos ψ − Δd sin ψ) (Δd sign as printed, opposite to eq (3)) and
    2 m_w (−Δl sin ψ − Δd cos ψ). D3 (bracket) is read as intended: the parts use Δl = l1 − l2."""
    robot = asymmetric_robot()
    p = ThesisParameters.of(robot)
    dl, dd, mw2 = p.l1 - p.l2, p.d1 - p.d2, 2 * p.wheel_mass
    printed, corrected = PrintedThesisModel(robot), PrintedThesisModel(robot, corrected=True)
    for psi in np.linspace(-3.0, 3.0, 7):
        Ap, Bp = printed.coefficients(psi)
        Ac, Bc = corrected.coefficients(psi)
        dA = np.zeros((3, 3))
        dA[2, 2] = mw2 * (p.l1**2 + p.l2**2 + p.d1**2 + p.d2**2)
        dB = np.zeros((3, 3))
        dB[2, 0] = mw2 * (-dl * math.cos(psi) - dd * math.sin(psi))
        dB[2, 1] = mw2 * (-dl * math.sin(psi) - dd * math.cos(psi))
        assert_allclose(Ac - Ap, dA, rtol=0, atol=SUM_ROUNDOFF)
        assert_allclose(Bp - Bc, dB, rtol=0, atol=SUM_ROUNDOFF)
        # The printed a34 part disagrees with eq (3)'s ẋψ̇ term 2 m_w (−Δl cos ψ + Δd sin ψ)
        # whenever Δd sin ψ ≠ 0; both are spurious (D4).
        eq3 = mw2 * (-dl * math.cos(psi) + dd * math.sin(psi))
        assert (abs(dB[2, 0] - eq3) > 1e-6) == (abs(math.sin(psi)) > 1e-3)


def test_printed_a_i5_contain_the_ydot_psidot_term_missing_from_printed_phi_ddot():
    """ERRATA D6: the printed φ̈_i lack + ẏψ̇ S_i/(R s_i), but the printed a15, a25, a35 are the
    ẏψ̇ coefficients the *correct* φ̈_i produce, so (8)–(10) do not inherit the slip.

    Substituting λ_i = (M_i − J φ̈_i)/(R s_i) into (1)–(3) puts −J/(R s_i) · r_i φ̈_i on the right,
    r_i = (S_i, −C_i, c_i) the first three entries of constraint row i ((D3), ``KKTModel``); the
    ẏψ̇ coefficient of (8)–(10) is therefore Σ J/(R s_i) r_i ∂φ̈_i/∂(ẏψ̇). With m_w = 0 (no
    D10 parts) this must equal B[:, 1] for the correct φ̈ and vanish for the printed φ̈."""
    robot = asymmetric_robot(wheel_mass=0.0)
    kkt = KKTModel(robot)
    p = ThesisParameters.of(robot)
    J, R, s = p.wheel_inertia_axle, p.radius, np.sin(p.roller_angles)
    printed, corrected = PrintedThesisModel(robot), PrintedThesisModel(robot, corrected=True)
    for psi in (-2.0, -0.3, 0.0, 0.7, 2.5):
        rows = kkt.constraints(np.r_[0.0, 0.0, psi, np.zeros(4)])[:, :3]
        unit_ydot_psidot = [0.0, 1.0, 1.0]  # ẏψ̇ = 1, ẋψ̇ = 0, ψ̇² = 1 (not in φ̈)
        unit_xdot_psidot = [1.0, 0.0, 1.0]
        for model, expect_ydot in ((corrected, True), (printed, False)):
            B = model.coefficients(psi)[1]
            for unit, col in ((unit_ydot_psidot, 1), (unit_xdot_psidot, 0)):
                phi_dd = model.wheel_accelerations(psi, unit, [0.0, 0.0, 0.0])
                coef = (J / (R * s) * phi_dd) @ rows
                if col == 1 and not expect_ydot:
                    assert_allclose(coef, 0.0, atol=SUM_ROUNDOFF)
                    assert np.abs(B[:, 1]).max() > 1.0  # yet the printed a_i5 are not zero
                else:
                    assert_allclose(B[:, col], coef, rtol=0, atol=SUM_ROUNDOFF * np.abs(B).max())


def test_printed_phi_ddot_misses_exactly_ydot_psidot_term():
    """ERRATA D6: the corrected φ̈ of (D6) equals the KKT q̈[3:]; printed minus correct is
    exactly −ẏψ̇ S_i/(R s_i)."""
    robot = asymmetric_robot()
    kkt, reduced = KKTModel(robot), DynamicModel(robot)
    p = ThesisParameters.of(robot)
    printed, corrected = PrintedThesisModel(robot), PrintedThesisModel(robot, corrected=True)
    rng = np.random.default_rng(SEED + 3)
    for psi, vel, tau in zip(*random_states(rng, 10), strict=True):
        rates = reduced.kinematics.inverse(world_to_body(vel, psi))
        qdd, _ = kkt.solve(np.r_[0.0, 0.0, psi, np.zeros(4)], np.r_[vel, rates], tau)
        good = corrected.wheel_accelerations(psi, vel, qdd[:3])
        assert_allclose(good, qdd[3:], rtol=0, atol=SOLVE * np.abs(qdd[3:]).max())
        bad = printed.wheel_accelerations(psi, vel, qdd[:3])
        S = np.sin(psi + np.array(p.roller_angles))
        missing = vel[1] * vel[2] * S / (p.radius * np.sin(p.roller_angles))
        assert_allclose(good - bad, missing, rtol=0, atol=SUM_ROUNDOFF * np.abs(good).max())


# -- the printed form fails the power balance (D11) --------------------------------------------
TORQUES_D11 = (
    lambda t: -0.5 + 0.5 * math.sin(t),
    lambda t: 1.0,
    lambda t: -0.3 * t,
    lambda t: 0.8 + 0.4 * math.cos(t),
)


def test_printed_form_fails_power_balance_off_centre():
    """ERRATA D11, rebuilt (the errata's geometry and torques are not given): the robot of
    :func:`errata_d11_robot`, from rest at the origin, torques [N·m]
    M = (−0.5 + 0.5 sin t, 1, −0.3 t, 0.8 + 0.4 cos t), t = 0..5 s.

    Measured (rtol 1e-11):

    ==========  ========  ========  ========  ===========  ============  ==========
    form        x [m]     y [m]     ψ [rad]   T(5)−T(0)    W = ∫ΣMφ̇ dt   rel. error
    ==========  ========  ========  ========  ===========  ============  ==========
    printed     1.8151    1.6591    6.7663    113.34 J     67.25 J       0.41
    corrected   2.7739    1.3063    3.8594    39.141 J     39.141 J      1e-13
    ==========  ========  ========  ========  ===========  ============  ==========

    The printed run gains 46 J that no torque supplied. D9 dominates: the printed a33 is
    14.84 kg·m² instead of 25.24 (2 m_w Σ(l² + d²) = 10.4 missing); with D9 alone the relative
    error is 0.41, with the D10 parts of a34, a35 alone 0.01. The final
    positions differ by 1.02 m, 30 % of the 3.36 m the robot travels; ψ by 2.9 rad. The
    errata's own numbers for their case (T = 101.4 J against W = −43.6 J) are not reproducible
    without their inputs; the claim — orders of magnitude — is (relative error 0.41 against 1e-13).
    """
    robot = errata_d11_robot()
    runs = {
        c: simulate_printed(robot, TORQUES_D11, t_end=5.0, dt=0.01, corrected=c)
        for c in (False, True)
    }
    good, bad = runs[True], runs[False]
    assert good.power_balance_error() < POWER_BALANCE_CORRECT
    work_scale = np.abs(good.input_work).max()
    assert np.abs(good.energy_residual).max() < POWER_BALANCE_CORRECT * work_scale
    assert bad.power_balance_error() > POWER_BALANCE_PRINTED
    assert bad.power_balance_error() > 1e6 * good.power_balance_error()
    travelled = np.sum(np.hypot(*np.diff(good.pose[:, :2], axis=0).T))
    gap = math.hypot(*(bad.pose[-1, :2] - good.pose[-1, :2]))
    assert gap > 0.1 * travelled
    # The table above, to the digits printed (guards the documentation, not the physics).
    assert_allclose(bad.pose[-1], [1.8151, 1.6591, 6.7663], atol=5e-5)
    assert_allclose(good.pose[-1], [2.7739, 1.3063, 3.8594], atol=5e-5)
    assert_allclose(good.kinetic_energy[-1], 39.141, atol=5e-4)


def test_corrected_run_equals_reduced_dynamics_run():
    """The corrected printed form integrates to the same motion as (D7) integrated directly."""
    robot = errata_d11_robot()
    run = simulate_printed(robot, TORQUES_D11, t_end=2.0, dt=0.5, corrected=True)
    model = DynamicModel(robot)
    from scipy.integrate import solve_ivp

    def rhs(t, y):
        nu = y[3:]
        return np.r_[body_to_world(nu, y[2]), model.acceleration(nu, [f(t) for f in TORQUES_D11])]

    sol = solve_ivp(
        rhs, (0.0, 2.0), np.zeros(6), method="DOP853", t_eval=run.t, rtol=1e-12, atol=1e-15
    )
    assert_allclose(run.pose, sol.y[:3].T, rtol=0, atol=1e-8)
    assert_allclose(run.velocity_world, body_to_world(sol.y[3:].T, sol.y[2]), rtol=0, atol=1e-8)


# -- the symmetric robot: Figs 2.10/2.11 unaffected, a33 wrong when ψ̈ ≠ 0 ----------------------
@pytest.mark.parametrize(
    ("torque", "closed_form"),
    [
        # ẍ (m + 4J/R²) = Σ M_i sin δ_i / (R sin δ_i) = 4M/R = 0.4, m + 4J/R² = 5 + 4/100 = 5.04.
        (lambda t: 1.0, lambda t: 0.4 * t**2 / (2 * 5.04)),  # Fig 2.10, M = 1
        (lambda t: t, lambda t: 0.4 * t**3 / (6 * 5.04)),  # Fig 2.11, M = t
    ],
    ids=["fig2.10_M=1", "fig2.11_M=t"],
)
def test_symmetric_equal_torques_closed_form(torque, closed_form):
    """ERRATA D11/D12, thesis Figs 2.10/2.11 with the unit inertias plugged in as printed:
    printed and corrected coincide (ψ ≡ 0, so a33 and a34/a35 never act) and follow the
    uniform-acceleration closed form (D10) x = 2 M t² / (R (m + 4 J_w33/R²)); y = ψ = 0."""
    robot = thesis_unit_robot()
    runs = [
        simulate_printed(robot, [torque] * 4, t_end=10.0, dt=0.5, corrected=c)
        for c in (False, True)
    ]
    x = closed_form(runs[0].t)
    for run in runs:
        assert_allclose(run.pose[:, 0], x, rtol=POLYNOMIAL, atol=0)
        assert_allclose(run.pose[:, 1:], 0.0, atol=POLYNOMIAL * x.max())
        assert run.power_balance_error() < POWER_BALANCE_CORRECT
    assert_allclose(runs[0].pose, runs[1].pose, rtol=0, atol=POLYNOMIAL * x.max())


def test_symmetric_closed_form_in_si():
    """(D10) on the SI ``thesis``-like robot: ẍ = 4M/(R (m + 4J/R²)) from the correct dynamics."""
    robot = mecanum_robot(
        l1=0.1,
        l2=0.1,
        d1=0.05,
        d2=0.05,
        radius=0.01,
        body=BodySpec(mass=0.8, inertia=5e-3),
        wheel_mass=0.02,
        wheel_inertia_axle=1e-6,
        wheel_inertia_vertical=6.7e-7,
    )
    M, R, m, J = 1e-3, 0.01, 0.8 + 4 * 0.02, 1e-6
    acc = DynamicModel(robot).acceleration([0.0, 0.0, 0.0], [M] * 4)
    assert_allclose(acc, [4 * M / (R * (m + 4 * J / R**2)), 0.0, 0.0], rtol=1e-13, atol=1e-15)
    printed = PrintedThesisModel(robot).accelerations(0.0, [0.0, 0.0, 0.0], [M] * 4)
    assert_allclose(printed, acc, rtol=1e-13, atol=1e-15)


def test_symmetric_spin_printed_a33_too_small():
    """ERRATA D9 on the symmetric robot: torques (−1, 1, −1, 1)·M spin it in place, and the
    printed ψ̈ exceeds the correct one by a33_corrected / a33_printed — for the unit case
    50905 / 905 (a33 = 1 + 4 + (1/10²) · 4 (100 + 50)² [+ 2 · (2 · 100² + 2 · 50²)])."""
    robot = thesis_unit_robot()
    printed, corrected = PrintedThesisModel(robot), PrintedThesisModel(robot, corrected=True)
    assert_allclose(printed.coefficients(0.3)[0][2, 2], 905.0, rtol=SUM_ROUNDOFF)
    assert_allclose(corrected.coefficients(0.3)[0][2, 2], 50905.0, rtol=SUM_ROUNDOFF)
    spin = np.array([-1.0, 1.0, -1.0, 1.0])
    rng = np.random.default_rng(SEED + 4)
    for psi, vel, scale in zip(
        rng.uniform(-3, 3, 5), rng.normal(size=(5, 3)), rng.uniform(0.5, 2.0, 5), strict=True
    ):
        ap = printed.accelerations(psi, vel, scale * spin)
        ac = corrected.accelerations(psi, vel, scale * spin)
        assert_allclose(ap[:2], ac[:2], rtol=1e-12, atol=1e-15)
        assert_allclose(ap[2] / ac[2], 50905.0 / 905.0, rtol=1e-12)
    # From rest: ψ = ½ ψ̈ t², ψ̈ = 4 (l + d) M / (R a33) (thesis (16) corrected, ERRATA S3).
    runs = [
        simulate_printed(robot, [lambda t, k=k: k for k in spin], t_end=2.0, dt=1.0, corrected=c)
        for c in (False, True)
    ]
    for run, a33 in zip(runs, (905.0, 50905.0), strict=True):
        assert_allclose(
            run.pose[:, 2], 0.5 * 4 * 150.0 / (10.0 * a33) * run.t**2, rtol=POLYNOMIAL, atol=0
        )
        assert_allclose(run.pose[:, :2], 0.0, atol=1e-12)
    assert runs[0].power_balance_error() > 0.9  # T grows 56× faster than W
    assert runs[1].power_balance_error() < POWER_BALANCE_CORRECT


def test_symmetric_eqs_14_15_16_corrected():
    """ERRATA S2, S3: on the symmetric 45° robot the correct dynamics are thesis (14), (15) as
    printed (with the gyroscopic ∓4J/R² ẏψ̇, ±4J/R² ẋψ̇) and (16) corrected to
    ψ̈ (J_c + 4J (l+d)²/R²) = (l+d)/R (−M1 + M2 − M3 + M4)."""
    l, d, R, mG, JG, mw, J22, J = 0.1, 0.05, 0.01, 0.8, 5e-3, 0.02, 6.7e-7, 1e-6
    robot = mecanum_robot(
        l1=l,
        l2=l,
        d1=d,
        d2=d,
        radius=R,
        body=BodySpec(mass=mG, inertia=JG),
        wheel_mass=mw,
        wheel_inertia_axle=J,
        wheel_inertia_vertical=J22,
    )
    m, Jc = mG + 4 * mw, JG + 4 * J22 + 4 * mw * (l**2 + d**2)
    model = PrintedThesisModel(robot, corrected=True)
    rng = np.random.default_rng(SEED + 5)
    for psi, vel, M in zip(*random_states(rng, 10), strict=True):
        M = M * 1e-3
        xd, yd, wd = vel * 0.1
        acc = model.accelerations(psi, [xd, yd, wd], M)
        c, s, k = math.cos(psi), math.sin(psi), 4 * J / R**2
        xdd = (-k * yd * wd + (c + s) / R * (M[0] + M[3]) + (c - s) / R * (M[1] + M[2])) / (m + k)
        ydd = (k * xd * wd - (c - s) / R * (M[0] + M[3]) + (c + s) / R * (M[1] + M[2])) / (m + k)
        psidd = (l + d) / R * (-M[0] + M[1] - M[2] + M[3]) / (Jc + 4 * J * (l + d) ** 2 / R**2)
        assert_allclose(acc, [xdd, ydd, psidd], rtol=1e-11, atol=1e-14)
        # The printed (16), ψ̈ (J_c + 4J(l² + d²)/R²) = (l+d)/R (M2 − M1 + M3 − M4), is not it.
        printed16 = (l + d) / R * (M[1] - M[0] + M[2] - M[3]) / (Jc + 4 * J * (l**2 + d**2) / R**2)
        assert abs(printed16 - psidd) > 1e-3 * abs(psidd)


# -- spec checks and failures --------------------------------------------------------------------
def test_thesis_parameters_read_from_mecanum_robot():
    p = ThesisParameters.of(asymmetric_robot())
    assert (p.l1, p.l2, p.d1, p.d2, p.radius) == (0.12, 0.08, 0.06, 0.04, 0.03)
    assert_allclose(np.degrees(p.roller_angles), [40, -50, -35, 55], rtol=1e-15)
    assert (p.body_mass, p.body_inertia, p.wheel_mass) == (2.0, 3.0, 0.5)
    assert (p.wheel_inertia_vertical, p.wheel_inertia_axle) == (0.2, 0.3)


def test_rejects_robots_unlike_the_thesis_robot():
    with pytest.raises(ConfigError, match="4 wheels, got 3"):
        PrintedThesisModel(kiwi(body=BodySpec(mass=1.0, inertia=1.0)))
    with pytest.raises(ConfigError, match=r"add \[body\]"):
        PrintedThesisModel(mecanum_robot(l1=0.1, l2=0.1, d1=0.05, d2=0.05, radius=0.01))
    base = asymmetric_robot()
    w = list(base.wheels)
    w[1] = WheelSpec(
        name=w[1].name,
        x=w[1].x,
        y=w[1].y,
        radius=0.04,
        roller_angle=w[1].roller_angle,
        mass=0.7,
        inertia_axle=0.3,
        inertia_vertical=0.2,
    )
    w[3] = WheelSpec(
        name=w[3].name,
        x=-0.1,
        y=w[3].y,
        radius=0.03,
        roller_angle=w[3].roller_angle,
        heading=0.1,
        mass=0.5,
        inertia_axle=0.3,
        inertia_vertical=0.2,
    )
    odd = RobotSpec(name="odd", wheels=tuple(w), body=base.body)
    with pytest.raises(ConfigError) as info:
        PrintedThesisModel(odd)
    problems = info.value.problems
    assert len(problems) == 4, problems  # every problem at once
    assert any("wheels[3] (rear_right) is at (-0.1, -0.04) m" in p for p in problems)
    assert any("heading_deg must be 0" in p for p in problems)
    assert any("radius differs: 0.03, 0.04, 0.03, 0.03" in p for p in problems)
    assert any("mass differs" in p for p in problems)


def test_simulate_printed_checks_arguments_at_once():
    robot = errata_d11_robot()
    with pytest.raises(ConfigError) as info:
        simulate_printed(
            robot, TORQUES_D11[:3], t_end=-1.0, dt=float("nan"), initial_pose=(0.0, 0.0)
        )
    problems = info.value.problems
    assert len(problems) == 4, problems
    assert any("4 callables" in p for p in problems)
    assert any("t_end must be > 0 s, got -1.0" in p for p in problems)
    assert any("dt must be a finite number" in p for p in problems)
    assert any("initial_pose must be 3 finite numbers" in p for p in problems)
    with pytest.raises(ShapeError, match=r"torques must have shape \(\.\.\., 4\)"):
        PrintedThesisModel(robot).accelerations(0.0, [0.0, 0.0, 0.0], [1.0, 2.0])


def test_simulate_printed_reports_time_of_failure(monkeypatch):
    robot = errata_d11_robot()
    bad = [lambda t: 1.0 if t < 0.5 else math.nan] * 4
    with pytest.raises(SimulationError, match=r"non-finite torque at t = 0\.5"):
        simulate_printed(robot, bad, t_end=1.0, dt=0.1)

    # An integrator that gives up (step size underflow) after evaluating the equations at
    # 0.437 s, between output rows: the error names the time of the failure, not the last
    # output row. (The run integrates through mecanum.integrate, which calls scipy's
    # solve_ivp; the stand-in evaluates the right-hand side as a real step would.)
    import scipy.integrate

    class Failed:
        status, message = -1, "Required step size is less than spacing between numbers."

    def gives_up(fun, t_span, y0, **kwargs):
        for t in (0.0, 0.2, 0.437):
            fun(t, y0)
        return Failed()

    monkeypatch.setattr(scipy.integrate, "solve_ivp", gives_up)
    with pytest.raises(SimulationError, match=r"integrator failed at t = 0\.437 s: Required"):
        simulate_printed(robot, TORQUES_D11, t_end=1.0, dt=0.1)


def test_printed_run_output_grid_and_start():
    robot = errata_d11_robot()
    run = simulate_printed(
        robot,
        TORQUES_D11,
        t_end=0.25,
        dt=0.1,
        initial_pose=(1.0, -2.0, 0.5),
        initial_velocity_world=(0.1, 0.0, 0.2),
    )
    assert_allclose(run.t, [0.0, 0.1, 0.2, 0.25], rtol=0, atol=1e-15)
    assert_allclose(run.pose[0], [1.0, -2.0, 0.5], rtol=0, atol=0)
    assert_allclose(run.velocity_world[0], [0.1, 0.0, 0.2], rtol=0, atol=0)
    assert run.input_work[0] == 0.0 and run.energy_residual[0] == 0.0
    assert run.corrected is False and run.solver["method"] == "DOP853"
