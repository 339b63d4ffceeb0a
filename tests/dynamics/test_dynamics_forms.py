"""The reduced body-frame form and the KKT form of the dynamics agree (numeric only).

:class:`~mecanum.dynamics.reduced.DynamicModel` solves ``M_r ν̇ + c(ν) = J_Bᵀ τ`` in the
body frame; :class:`~mecanum.dynamics.kkt.KKTModel` solves Lagrange's equations with
multipliers in world coordinates together with the differentiated constraints. They are
two computations of one physics (``docs/theory/dynamics.md``); here they must agree on
accelerations, traction forces and energy at seeded random states, and the structure
that the derivation promises is checked: admissible velocities satisfy the constraints,
c(ν) does no work, M_r is symmetric positive definite, and the body-frame dynamics do not
depend on where the robot is or which way it faces. A closed form — equal torques on the
symmetric 45° robot — is checked exactly.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from mecanum.dynamics.kkt import KKTModel
from mecanum.dynamics.reduced import DynamicModel
from mecanum.errors import ConfigError
from mecanum.geometry import mecanum_robot, preset
from mecanum.kinematics import wheel_jacobian
from robots import asymmetric_robot as asymmetric
from robots import massive_kiwi

#: Reduced vs KKT: different algorithms (a 3×3 inverse against a (3 + 2n)² KKT solve with
#: condition numbers up to ~3e5, from mixing kg with 1e-6 kg·m² spin inertias), so round-off
#: may grow to cond · ε ≈ 7e-11 relative in the worst case; 1e-10 holds that and still
#: catches every modelling error (those are O(1) relative).
FORMS = 1e-10
#: Identities of a few dozen flops on O(1) quantities (A S ν, νᵀ c, Mᵀ − M, energies).
ROUNDOFF = 1e-13
#: A closed form against one 3×3 inverse of a diagonal matrix: a few ulps.
CLOSED_FORM = 1e-14
N_STATES = 24
SEED = 7


ROBOTS = {"thesis": lambda: preset("thesis"), "asymmetric": asymmetric, "kiwi": massive_kiwi}


@pytest.fixture(scope="module", params=sorted(ROBOTS))
def models(request):
    robot = ROBOTS[request.param]()
    return robot, DynamicModel(robot), KKTModel(robot)


def rot(psi):
    c, s = math.cos(psi), math.sin(psi)
    return np.array([[c, -s], [s, c]])


def admissible_rates(robot, psi, nu):
    """q̇ = S(ψ) ν = (R(ψ) v, ω, J_B ν)."""
    return np.concatenate([rot(psi) @ nu[:2], [nu[2]], wheel_jacobian(robot) @ nu])


def states(robot, seed=SEED):
    rng = np.random.default_rng(seed)
    n = robot.n_wheels
    m = robot.body.mass + sum(w.mass for w in robot.wheels)
    radius = float(np.mean([w.radius for w in robot.wheels]))
    for _ in range(N_STATES):
        q = np.concatenate([rng.uniform(-2, 2, 2), rng.uniform(-math.pi, math.pi, 1 + n)])
        nu = np.array([rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-2, 2)])
        tau = rng.uniform(-1, 1, n) * m * radius  # O(1 m/s²)
        yield q, nu, tau


def world_accelerations(psi, nu, nu_dot, J):
    """ẍ, ÿ = R(ψ)(v̇ + ω E v), E v = (−vy, vx); ψ̈ = ω̇; φ̈ = J_B ν̇."""
    v_dot = nu_dot[:2] + nu[2] * np.array([-nu[1], nu[0]])
    return np.concatenate([rot(psi) @ v_dot, [nu_dot[2]], J @ nu_dot])


def body_accelerations(psi, nu, qdd):
    """Inverse of :func:`world_accelerations` for the (x, y, ψ) part: ν̇."""
    v_dot = rot(psi).T @ qdd[:2] - nu[2] * np.array([-nu[1], nu[0]])
    return np.concatenate([v_dot, [qdd[2]]])


def assert_rel(actual, expected, tol, what=""):
    actual, expected = np.asarray(actual, float), np.asarray(expected, float)
    scale = np.max(np.abs(expected))
    err = np.max(np.abs(actual - expected))
    assert err <= tol * scale, f"{what}: error {err:.3g} > {tol:g} × {scale:.3g}"


def test_accelerations_agree(models):
    robot, dyn, kkt = models
    J = wheel_jacobian(robot)
    for q, nu, tau in states(robot):
        qdd, _ = kkt.solve(q, admissible_rates(robot, q[2], nu), tau)
        expected = world_accelerations(q[2], nu, dyn.acceleration(nu, tau), J)
        assert_rel(qdd[:2], expected[:2], FORMS, "ẍ, ÿ")
        assert_rel(qdd[2], expected[2], FORMS, "ψ̈")
        assert_rel(qdd[3:], expected[3:], FORMS, "φ̈")


def test_traction_forces_agree(models):
    robot, dyn, kkt = models
    for q, nu, tau in states(robot):
        _, lam = kkt.solve(q, admissible_rates(robot, q[2], nu), tau)
        assert_rel(dyn.traction_forces(dyn.acceleration(nu, tau), tau), lam, FORMS, "λ")


def test_admissible_rates_satisfy_the_constraints(models):
    robot, _, kkt = models
    for q, nu, _ in states(robot):
        qd = admissible_rates(robot, q[2], nu)
        residual = kkt.constraints(q) @ qd
        assert np.max(np.abs(residual)) <= ROUNDOFF * np.max(np.abs(qd))


def test_velocity_terms_do_no_work(models):
    robot, dyn, _ = models
    m = dyn.mass.mass
    for _, nu, _ in states(robot):
        c = dyn.bias(nu)
        # c ~ m ω v: compare the power νᵀc with m |ν|³ (ν in SI, O(1) here).
        assert abs(nu @ c) <= ROUNDOFF * m * np.max(np.abs(nu)) ** 3


def test_reduced_mass_is_symmetric_positive_definite(models):
    _, dyn, _ = models
    M_r = dyn.reduced_mass
    # Symmetric to round-off (J_Bᵀ diag(J_w33) J_B is a general matmul, not bitwise
    # symmetric: off-diagonal pairs differ by ~1e-17 relative).
    assert np.max(np.abs(M_r - M_r.T)) <= ROUNDOFF * np.max(np.abs(M_r))
    assert np.all(np.linalg.eigvalsh(M_r) > 0)
    np.linalg.cholesky(M_r)


def test_kinetic_energy_of_both_forms(models):
    robot, dyn, kkt = models
    for q, nu, _ in states(robot):
        T = kkt.kinetic_energy(q, admissible_rates(robot, q[2], nu))
        assert_rel(dyn.kinetic_energy(nu), T, ROUNDOFF, "T")
        assert T > 0


def test_body_dynamics_do_not_depend_on_the_pose(models):
    """KKT at another position and heading, rotated back to the body frame: the same ν̇, λ."""
    robot, _, kkt = models
    rng = np.random.default_rng(SEED + 1)
    for q, nu, tau in states(robot):
        qdd, lam = kkt.solve(q, admissible_rates(robot, q[2], nu), tau)
        reference = body_accelerations(q[2], nu, qdd)
        moved = q.copy()
        moved[:3] += rng.uniform(-5, 5, 3)
        qdd_m, lam_m = kkt.solve(moved, admissible_rates(robot, moved[2], nu), tau)
        assert_rel(body_accelerations(moved[2], nu, qdd_m), reference, FORMS, "ν̇")
        assert_rel(qdd_m[3:], qdd[3:], FORMS, "φ̈")
        assert_rel(lam_m, lam, FORMS, "λ")


@pytest.mark.parametrize("name", ["thesis", "nexus100"])
def test_equal_torques_on_the_symmetric_robot(name):
    """Thesis Fig 2.10 (ERRATA D11, D12): equal torques M from rest drive straight ahead.

    ν̇ = (4M / (R (m + 4 J_w33 / R²)), 0, 0), so x(t) = 2 M t² / (R (m + 4 J_w33 / R²)),
    m = m_G + 4 m_w; the trajectory is checked to satisfy the full KKT equations at
    every sampled t.
    """
    robot = preset(name)
    w = robot.wheels[0]
    R, J = w.radius, w.inertia_axle
    m = robot.body.mass + 4 * w.mass
    M = 2e-3
    a = 4 * M / (R * (m + 4 * J / R**2))
    nu_dot = DynamicModel(robot).acceleration([0.0, 0.0, 0.0], [M] * 4)
    assert abs(nu_dot[0] - a) <= CLOSED_FORM * a
    assert abs(nu_dot[1]) <= CLOSED_FORM * a and abs(nu_dot[2]) <= CLOSED_FORM * a / R
    kkt = KKTModel(robot)
    Jx = wheel_jacobian(robot)[:, 0]
    for t in (0.0, 0.5, 1.0, 3.0):
        x = 2 * M * t**2 / (R * (m + 4 * J / R**2))  # = a t² / 2
        q = np.concatenate([[x, 0.0, 0.0], Jx * x])
        qd = np.concatenate([[a * t, 0.0, 0.0], Jx * a * t])
        qdd, _ = kkt.solve(q, qd, [M] * 4)
        assert_rel(qdd, np.concatenate([[a, 0.0, 0.0], Jx * a]), FORMS, f"q̈ at t = {t}")


@pytest.mark.parametrize("model", [DynamicModel, KKTModel])
def test_missing_body_is_a_config_error(model):
    robot = mecanum_robot(l1=0.1, l2=0.1, d1=0.05, d2=0.05, radius=0.01, name="bare")
    with pytest.raises(ConfigError) as err:
        model(robot)
    text = str(err.value)
    for word in ("'bare'", "[body]", "mass_kg", "inertia_kg_m2"):
        assert word in text
