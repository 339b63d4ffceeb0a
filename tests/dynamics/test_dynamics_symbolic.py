"""The symbolic derivation of the dynamics: numeric models, thesis §2.4–2.5 and its errata.

:func:`mecanum.dynamics.symbolic.derive_equations` derives the equations of motion from
first principles (positions → velocities → T; contact-point velocity → constraints;
Lagrange with multipliers). Here that derivation is held against

- the numeric models :class:`~mecanum.dynamics.kkt.KKTModel` and
  :class:`~mecanum.dynamics.reduced.DynamicModel`, entry by entry, at seeded random
  states, for the thesis robot, an asymmetric four-wheel robot and a kiwi;
- the thesis' printed equations (§2.4 (1)–(10), §2.5 (14)–(16)), transcribed below:
  each corrected fact of ``ERRATA.md`` D1–D10, S2, S3 has its own test, and where the
  thesis is wrong a test shows the printed formula failing.

Notation (``ERRATA.md``): Δl = l1 − l2, Δd = d1 − d2, S_i = sin(ψ + δ_i),
C_i = cos(ψ + δ_i), s_i = sin δ_i, c_i the yaw column of the constraints, J = J_w33,
m = m_G + 4 m_w. Symbolic identities are decided by the module's canonical form (zero
iff identically zero), never by a numeric tolerance.
"""

from __future__ import annotations

import math
import re
import subprocess
import sys

import numpy as np
import pytest
import sympy as sp

from mecanum.dynamics.kkt import KKTModel
from mecanum.dynamics.reduced import DynamicModel
from mecanum.dynamics.symbolic import (
    _Display,
    derive_equations,
    eliminate_wheels,
    format_equations,
)
from mecanum.errors import ConfigError
from mecanum.geometry import mecanum_robot, preset
from mecanum.kinematics import wheel_jacobian
from robots import asymmetric_robot as asymmetric
from robots import massive_kiwi

#: Symbolic vs numeric: both sides evaluate the same closed forms in float64 (tens of
#: flops on quantities scaled to O(1) by a natural scale of each quantity), so they agree
#: to ~1e-15; the KKT solves (condition ≤ 3e5 from the mix of kg and kg·m² entries) were
#: measured to agree to 5e-14. 1e-12 keeps a 20× margin and catches any modelling slip
#: (those are O(1) wrong).
TOL = 1e-12
N_STATES = 24
SEED = 20240611


# -- robots ----------------------------------------------------------------------------------
ROBOTS = {"thesis": lambda: preset("thesis"), "asymmetric": asymmetric, "kiwi": massive_kiwi}


@pytest.fixture(scope="module", params=sorted(ROBOTS))
def case(request):
    """(robot, symbolic equations, their numeric callables, KKT model, reduced model)."""
    robot = ROBOTS[request.param]()
    eqs = derive_equations(robot)
    return robot, eqs, eqs.to_numeric(), KKTModel(robot), DynamicModel(robot)


def scales(robot):
    """Total mass [kg], RMS wheel distance L [m], mean wheel radius [m]."""
    m = robot.body.mass + sum(w.mass for w in robot.wheels)
    length = math.sqrt(np.mean([w.x**2 + w.y**2 for w in robot.wheels]))
    radius = float(np.mean([w.radius for w in robot.wheels]))
    return m, length, radius


def rot(psi):
    c, s = math.cos(psi), math.sin(psi)
    return np.array([[c, -s], [s, c]])


def states(robot, seed=SEED):
    """Seeded admissible states: q, q̇ = S(ψ) ν, ν and torques giving O(1 m/s²)."""
    rng = np.random.default_rng(seed)
    J = wheel_jacobian(robot)
    m, _, radius = scales(robot)
    n = robot.n_wheels
    for _ in range(N_STATES):
        q = np.concatenate([rng.uniform(-2, 2, 2), rng.uniform(-math.pi, math.pi, 1 + n)])
        nu = np.array([rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-2, 2)])
        qd = np.concatenate([rot(q[2]) @ nu[:2], [nu[2]], J @ nu])
        tau = rng.uniform(-1, 1, n) * m * radius
        yield q, qd, nu, tau


def world_accelerations(psi, nu, nu_dot, J):
    """q̈ of a body-frame ν̇: ẍ, ÿ = R(ψ)(v̇ + ω E v), E v = (−vy, vx); ψ̈ = ω̇; φ̈ = J_B ν̇."""
    v_dot = nu_dot[:2] + nu[2] * np.array([-nu[1], nu[0]])
    return np.concatenate([rot(psi) @ v_dot, [nu_dot[2]], J @ nu_dot])


def assert_rel(actual, expected, scale=None, what=""):
    """‖actual − expected‖∞ ≤ TOL · scale (default ‖expected‖∞)."""
    actual, expected = np.asarray(actual, float), np.asarray(expected, float)
    scale = np.max(np.abs(expected)) if scale is None else scale
    err = np.max(np.abs(actual - expected))
    assert err <= TOL * scale, f"{what}: error {err:.3g} > {TOL:g} × scale {scale:.3g}"


# -- symbolic = numeric ----------------------------------------------------------------------
def test_mass_matrix_equals_kkt(case):
    _, _, num, kkt, _ = case
    for q, _, _, _ in states(kkt.robot):
        assert_rel(num.mass_matrix(q), kkt.mass_matrix(q), what="M(q)")


def test_velocity_terms_equal_kkt(case):
    robot, _, num, kkt, _ = case
    m, length, _ = scales(robot)
    for q, qd, _, _ in states(robot):
        # h ~ m L ω² (it vanishes identically for a centred robot, so scale by physics).
        assert_rel(
            num.velocity_terms(q, qd),
            kkt.velocity_terms(q, qd),
            scale=m * length * qd[2] ** 2,
            what="h(q, q̇)",
        )


def test_constraints_equal_kkt(case):
    robot, _, num, kkt, _ = case
    for q, qd, nu, _ in states(robot):
        A = num.constraints(q)
        assert_rel(A, kkt.constraints(q), what="A(q)")
        speed = math.hypot(nu[0], nu[1])
        assert_rel(
            num.constraint_rate_terms(q, qd),
            kkt.constraint_rate_terms(q, qd),
            scale=abs(qd[2]) * speed,
            what="Ȧ q̇",
        )
        assert_rel(A @ qd, np.zeros(robot.n_wheels), scale=np.max(np.abs(qd)), what="A q̇")


def test_kkt_solution_equals_kkt_model_and_reduced_model(case):
    robot, _, num, kkt, dyn = case
    J = wheel_jacobian(robot)
    for q, qd, nu, tau in states(robot):
        qdd_sym, lam_sym = num.solve(q, qd, tau)
        qdd_kkt, lam_kkt = kkt.solve(q, qd, tau)
        nu_dot = dyn.acceleration(nu, tau)
        qdd_red = world_accelerations(q[2], nu, nu_dot, J)
        lam_red = dyn.traction_forces(nu_dot, tau)
        for other, label in ((qdd_kkt, "KKTModel"), (qdd_red, "DynamicModel")):
            assert_rel(qdd_sym[:2], other[:2], what=f"ẍ, ÿ vs {label}")
            assert_rel(qdd_sym[2], other[2], what=f"ψ̈ vs {label}")
            assert_rel(qdd_sym[3:], other[3:], what=f"φ̈ vs {label}")
        assert_rel(lam_sym, lam_kkt, what="λ vs KKTModel")
        assert_rel(lam_sym, lam_red, what="λ vs DynamicModel")
        # The symbolic reduced form too.
        assert_rel(num.acceleration(nu, tau), nu_dot, what="ν̇ of the symbolic reduced form")


def test_reduced_form_equals_dynamic_model(case):
    robot, _, num, _, dyn = case
    m, length, _ = scales(robot)
    assert_rel(num.reduced_mass(), dyn.reduced_mass, what="M_r")
    assert_rel(num.wheel_jacobian(), wheel_jacobian(robot), what="J_B")
    for _, _, nu, _ in states(robot):
        speed = math.hypot(nu[0], nu[1])
        assert_rel(
            num.reduced_bias(nu),
            dyn.bias(nu),
            scale=m * abs(nu[2]) * (speed + length * abs(nu[2])),
            what="c(ν)",
        )


def test_kinetic_energy_equals_both_models(case):
    robot, _, num, kkt, dyn = case
    for q, qd, nu, _ in states(robot):
        T = num.kinetic_energy(q, qd)
        assert_rel(T, kkt.kinetic_energy(q, qd), what="T vs KKTModel")
        assert_rel(T, dyn.kinetic_energy(nu), what="T vs DynamicModel")


def test_reduced_form_is_the_projection_and_independent_of_the_pose(case):
    _, eqs, _, _, _ = case
    S = eqs.projection
    assert eqs.canonical(eqs.constraint_matrix * S) == sp.zeros(eqs.n_wheels, 3)
    for m in (eqs.reduced_mass, eqs.reduced_bias, eqs.wheel_jacobian):
        assert not m.has(eqs.psi)
    nu = sp.Matrix(eqs.twist)
    assert eqs.canonical((nu.T * eqs.reduced_bias)[0, 0]) == 0  # c does no work
    T_body = eqs.kinetic_energy.xreplace(dict(zip(eqs.rates, S * nu, strict=True)))
    assert eqs.canonical(T_body - eqs.body_kinetic_energy()) == 0


def test_symbolic_robot_agrees_with_numeric_robot():
    """The general symbolic robot, given the asymmetric robot's numbers, is that robot."""
    robot = asymmetric()
    general = derive_equations(symbolic_parameters=True).to_numeric(
        {
            "l_1": 0.12,
            "l_2": 0.08,
            "d_1": 0.06,
            "d_2": 0.045,
            "R": 0.03,
            **{f"delta_{i}": math.radians(a) for i, a in enumerate((30, -40, -35, 50), start=1)},
            "m_G": 2.0,
            "m_w": 0.5,
            "J_Gzz": 0.3,
            "J_w22": 0.3,
            "J_w33": 0.2,
        }
    )
    kkt = KKTModel(robot)
    for q, qd, _, tau in states(robot):
        qdd, lam = general.solve(q, qd, tau)
        qdd_kkt, lam_kkt = kkt.solve(q, qd, tau)
        assert_rel(qdd[:3], qdd_kkt[:3], what="ẍ, ÿ, ψ̈")
        assert_rel(lam, lam_kkt, what="λ")


# -- the general four-wheel robot of thesis §2.4 ------------------------------------------
@pytest.fixture(scope="module")
def g():
    return derive_equations(symbolic_parameters=True)


@pytest.fixture(scope="module")
def el(g):
    return eliminate_wheels(g)


@pytest.fixture(scope="module")
def th(g):
    """The thesis' symbols, and its printed formulas' building blocks."""
    p = {s.name: s for s in g.parameters}
    l1, l2, d1, d2, R = (p[k] for k in ("l_1", "l_2", "d_1", "d_2", "R"))
    delta = [p[f"delta_{i}"] for i in range(1, 5)]
    psi = g.psi
    ns = dict(
        l1=l1,
        l2=l2,
        d1=d1,
        d2=d2,
        R=R,
        delta=delta,
        psi=psi,
        mG=p["m_G"],
        mw=p["m_w"],
        JG=p["J_Gzz"],
        J22=p["J_w22"],
        J=p["J_w33"],
        Dl=l1 - l2,
        Dd=d1 - d2,
        m=p["m_G"] + 4 * p["m_w"],
        S=[sp.sin(psi + d) for d in delta],
        C=[sp.cos(psi + d) for d in delta],
        s=[sp.sin(d) for d in delta],
        # c_i as printed in the thesis' constraints (§2.2, correct: ERRATA K2).
        c=[
            -l1 * sp.cos(delta[0]) - d1 * sp.sin(delta[0]),
            -l1 * sp.cos(delta[1]) + d2 * sp.sin(delta[1]),
            l2 * sp.cos(delta[2]) - d1 * sp.sin(delta[2]),
            l2 * sp.cos(delta[3]) + d2 * sp.sin(delta[3]),
        ],
        lsq=l1**2 + l2**2 + d1**2 + d2**2,
        xd=g.rates[0],
        yd=g.rates[1],
        wd=g.rates[2],
        xdd=g.accelerations[0],
        ydd=g.accelerations[1],
        wdd=g.accelerations[2],
        tau=g.torques,
        lam=g.multipliers,
    )
    return type("Thesis", (), ns)


def zero(g, expr) -> bool:
    return g.canonical(sp.expand(expr)) == 0


def ksum(th, f):
    """J/R² Σ_i f(i) / s_i²: the thesis' wheel sums."""
    return th.J / th.R**2 * sum(f(i) / th.s[i] ** 2 for i in range(4))


def printed_a(th):
    """Thesis §2.4 a_ij and f_i as printed; the lost bracket of D3 read as −(l1 − l2)."""
    S, C, c, psi = th.S, th.C, th.c, th.psi
    P = 2 * th.mw * (-th.Dl * sp.sin(psi) - th.Dd * sp.cos(psi))
    Q = 2 * th.mw * (th.Dl * sp.cos(psi) - th.Dd * sp.sin(psi))
    a = {
        "a11": th.m + ksum(th, lambda i: S[i] ** 2),
        "a12": -ksum(th, lambda i: S[i] * C[i]),
        "a13": P + ksum(th, lambda i: S[i] * c[i]),
        "a14": ksum(th, lambda i: S[i] * C[i]),
        "a15": ksum(th, lambda i: S[i] ** 2),
        "a16": 2 * th.mw * (-th.Dl * sp.cos(psi) + th.Dd * sp.sin(psi)),
        "a21": -ksum(th, lambda i: S[i] * C[i]),
        "a22": th.m + ksum(th, lambda i: C[i] ** 2),
        "a23": Q - ksum(th, lambda i: C[i] * c[i]),
        "a24": -ksum(th, lambda i: C[i] ** 2),
        "a25": -ksum(th, lambda i: S[i] * C[i]),
        "a26": P,
        "a31": P + ksum(th, lambda i: S[i] * c[i]),
        "a32": Q - ksum(th, lambda i: C[i] * c[i]),
        "a33": th.JG + 4 * th.J22 + ksum(th, lambda i: c[i] ** 2),
        "a34": 2 * th.mw * (-th.Dl * sp.cos(psi) - th.Dd * sp.sin(psi))
        + ksum(th, lambda i: C[i] * c[i]),
        "a35": P + ksum(th, lambda i: S[i] * c[i]),
        "a36": sp.S.Zero,
        "f1": sum(th.tau[i] * S[i] / (th.R * th.s[i]) for i in range(4)),
        "f2": -sum(th.tau[i] * C[i] / (th.R * th.s[i]) for i in range(4)),
        "f3": sum(th.tau[i] * c[i] / (th.R * th.s[i]) for i in range(4)),
    }
    return a


def test_D1_multiplier_sign_gives_the_printed_wheel_equations(g, th):
    """ERRATA D1: with + Aᵀλ, the φ_i equations are the thesis' (4)–(7) as printed."""
    for i, eq in enumerate(g.lagrange_equations()[3:]):
        printed = sp.Eq(th.J * g.accelerations[3 + i], th.tau[i] - th.lam[i] * th.R * th.s[i])
        assert zero(g, (eq.lhs - eq.rhs) - (printed.lhs - printed.rhs))


def test_D2_kinetic_energy_depends_on_psi(g, th):
    dT = g.kinetic_energy.diff(th.psi)
    expected = (
        2
        * th.mw
        * th.wd
        * (
            th.xd * (-th.Dl * sp.cos(th.psi) + th.Dd * sp.sin(th.psi))
            + th.yd * (-th.Dl * sp.sin(th.psi) - th.Dd * sp.cos(th.psi))
        )
    )
    assert zero(g, dT - expected)
    assert not zero(g, dT)  # the thesis' "does not depend"
    centred = {th.l2: th.l1, th.d2: th.d1}
    assert zero(g, dT.xreplace(centred))  # ... holds only for Δl = Δd = 0


def test_D3_kinetic_energy_contains_the_wheels_yaw_term(g, th):
    psi, T = th.psi, g.kinetic_energy
    # The coefficient of ψ̇²/2 (the yaw inertia of the whole robot).
    assert zero(g, T.diff(th.wd, 2) - (th.JG + 4 * th.J22 + 2 * th.mw * th.lsq))
    corrected = (
        th.m * (th.xd**2 + th.yd**2) / 2
        + 2
        * th.mw
        * th.wd
        * (
            th.xd * (-th.Dl * sp.sin(psi) - th.Dd * sp.cos(psi))
            + th.yd * (th.Dl * sp.cos(psi) - th.Dd * sp.sin(psi))
        )
        + th.J * sum(v**2 for v in g.rates[3:]) / 2
        + (th.JG + 4 * th.J22 + 2 * th.mw * th.lsq) * th.wd**2 / 2
    )
    assert zero(g, T - corrected)
    # The printed T (bracket repaired) lacks exactly m_w (l1² + l2² + d1² + d2²) ψ̇².
    printed = corrected - th.mw * th.lsq * th.wd**2
    assert zero(g, T - printed - th.mw * th.lsq * th.wd**2)
    assert not zero(g, T - printed)


def test_D3_printed_bracket_is_a_typo(g, th):
    """The ẋψ̇ sin ψ coefficient is −2 m_w (l1 − l2), not the printed −2 m_w (l1 + l2)."""
    coeff = g.canonical(g.kinetic_energy).diff(th.xd).diff(th.wd).coeff(sp.sin(th.psi))
    assert zero(g, coeff + 2 * th.mw * (th.l1 - th.l2))
    assert not zero(g, coeff + 2 * th.mw * (th.l1 + th.l2))


def test_D4_psi_equation_has_no_velocity_terms(g, th):
    psi = th.psi
    assert g.velocity_terms[2] == 0  # h_ψ ≡ 0
    # Independently from T: the velocity part of d/dt ∂T/∂ψ̇ equals ∂T/∂ψ.
    p_psi = g.kinetic_energy.diff(th.wd)
    velocity_part = sum(
        p_psi.diff(qa) * qda for qa, qda in zip(g.coordinates, g.rates, strict=True)
    )
    assert zero(g, velocity_part - g.kinetic_energy.diff(psi))
    eq = g.lagrange_equations()[2]
    corrected_lhs = (
        2 * th.mw * th.xdd * (-th.Dl * sp.sin(psi) - th.Dd * sp.cos(psi))
        + 2 * th.mw * th.ydd * (th.Dl * sp.cos(psi) - th.Dd * sp.sin(psi))
        + (th.JG + 4 * th.J22 + 2 * th.mw * th.lsq) * th.wdd
    )
    assert zero(g, eq.lhs - corrected_lhs)
    assert zero(g, eq.rhs - sum(th.lam[i] * th.c[i] for i in range(4)))
    # The printed (3) (bracket repaired) keeps ẋψ̇, ẏψ̇ terms and lacks 2 m_w Σ ψ̈.
    printed_lhs = (
        corrected_lhs
        - 2 * th.mw * th.lsq * th.wdd
        + 2 * th.mw * th.xd * th.wd * (-th.Dl * sp.cos(psi) + th.Dd * sp.sin(psi))
        + 2 * th.mw * th.yd * th.wd * (-th.Dl * sp.sin(psi) - th.Dd * sp.cos(psi))
    )
    assert not zero(g, g.canonical(printed_lhs - eq.lhs).diff(th.xd, th.wd))


def test_D5_velocity_terms_of_the_x_and_y_equations(g, th):
    psi = th.psi
    assert zero(
        g, g.velocity_terms[0] - 2 * th.mw * th.wd**2 * (-th.Dl * sp.cos(psi) + th.Dd * sp.sin(psi))
    )
    assert zero(
        g, g.velocity_terms[1] - 2 * th.mw * th.wd**2 * (-th.Dl * sp.sin(psi) - th.Dd * sp.cos(psi))
    )
    eqs = g.lagrange_equations()
    assert zero(g, eqs[0].rhs - sum(th.lam[i] * th.S[i] for i in range(4)))
    assert zero(g, eqs[1].rhs + sum(th.lam[i] * th.C[i] for i in range(4)))


def test_D6_wheel_accelerations_from_the_differentiated_constraints(g, el, th):
    for i in range(4):
        # Differentiate A_i q̇ = 0 in time here, independently of eliminate_wheels.
        row = (g.constraint_matrix[i, :] * sp.Matrix(g.rates))[0, 0]
        d_row = sum(
            row.diff(qa) * qda + row.diff(qda) * qdda
            for qa, qda, qdda in zip(g.coordinates, g.rates, g.accelerations, strict=True)
        )
        target = g.accelerations[3 + i]  # d_row is linear in φ̈_i
        phi_dd = -d_row.xreplace({target: 0}) / d_row.diff(target)
        corrected = (
            th.xdd * th.S[i]
            - th.ydd * th.C[i]
            + th.wdd * th.c[i]
            + th.wd * (th.xd * th.C[i] + th.yd * th.S[i])
        ) / (th.R * th.s[i])
        printed = (
            th.xdd * th.S[i] - th.ydd * th.C[i] + th.wdd * th.c[i] + th.xd * th.wd * th.C[i]
        ) / (th.R * th.s[i])
        assert zero(g, phi_dd - corrected)
        assert zero(g, el.wheel_accelerations[i] - corrected)
        assert zero(g, corrected - printed - th.yd * th.wd * th.S[i] / (th.R * th.s[i]))
        assert not zero(g, phi_dd - printed)


def test_eliminated_form_has_exactly_the_thesis_terms(el):
    assert el.residual == sp.zeros(3, 1)


@pytest.mark.parametrize(
    "name", ["a11", "a12", "a14", "a15", "a21", "a22", "a24", "a25", "f1", "f2", "f3"]
)
def test_D7_printed_coefficients_that_are_correct(g, el, th, name):
    assert zero(g, el.coefficient(name) - printed_a(th)[name])


@pytest.mark.parametrize("name", ["a13", "a23", "a31", "a32", "a16", "a26"])
def test_D8_printed_coefficients_correct_but_for_the_bracket(g, el, th, name):
    """The lost bracket itself: ``test_D3_printed_bracket_is_a_typo``."""
    assert zero(g, el.coefficient(name) - printed_a(th)[name])


def test_D9_a33_has_the_wheels_yaw_inertia(g, el, th):
    a33 = el.coefficient("a33")
    corrected = th.JG + 4 * th.J22 + 2 * th.mw * th.lsq + ksum(th, lambda i: th.c[i] ** 2)
    assert zero(g, a33 - corrected)
    printed = printed_a(th)["a33"]
    assert zero(g, a33 - printed - 2 * th.mw * th.lsq)
    assert not zero(g, a33 - printed)


def test_D9_a33_of_the_thesis_robot_with_unit_inertias(g, el, th):
    """ERRATA D9: l = 100, d = 50, R = 10 (mm), unit inertias: a33 = 50905, printed 905."""
    values = {
        th.l1: 100,
        th.l2: 100,
        th.d1: 50,
        th.d2: 50,
        th.R: 10,
        th.mG: 1,
        th.mw: 1,
        th.JG: 1,
        th.J22: 1,
        th.J: 1,
        **dict(zip(th.delta, (sp.pi / 4, -sp.pi / 4, -sp.pi / 4, sp.pi / 4), strict=True)),
    }
    assert sp.nsimplify(el.coefficient("a33").xreplace(values)) == 50905
    assert sp.nsimplify(printed_a(th)["a33"].xreplace(values)) == 905


def test_D10_a34_a35_have_no_wheel_mass_part(g, el, th):
    a34, a35 = el.coefficient("a34"), el.coefficient("a35")
    assert zero(g, a34 - ksum(th, lambda i: th.c[i] * th.C[i]))
    assert zero(g, a35 - ksum(th, lambda i: th.c[i] * th.S[i]))
    assert el.coefficient("a36") == 0
    printed = printed_a(th)
    assert not zero(g, a34 - printed["a34"])
    assert not zero(g, a35 - printed["a35"])
    # The printed parts are exactly the 2 m_w terms that cancel (D4).
    assert zero(
        g, printed["a35"] - a35 - 2 * th.mw * (-th.Dl * sp.sin(th.psi) - th.Dd * sp.cos(th.psi))
    )


# -- the symmetric 45° robot of thesis §2.5 --------------------------------------------------
@pytest.fixture(scope="module")
def sym(g, el, th):
    """The eliminated rows for l1 = l2 = l, d1 = d2 = d, δ = (45, −45, −45, 45)°."""
    l, d = sp.symbols("l d", positive=True)
    values = {
        th.l1: l,
        th.l2: l,
        th.d1: d,
        th.d2: d,
        **dict(zip(th.delta, (sp.pi / 4, -sp.pi / 4, -sp.pi / 4, sp.pi / 4), strict=True)),
    }
    xs = (th.xdd, th.ydd, th.wdd, th.xd * th.wd, th.yd * th.wd, th.wd**2)
    rows = [
        g.canonical((sum(el.a[k, j] * xs[j] for j in range(6)) - el.f[k]).xreplace(values))
        for k in range(3)
    ]
    return rows, l, d


def test_S2_equations_14_and_15_as_printed(g, th, sym):
    rows, _, _ = sym
    psi, M, k = th.psi, th.tau, 4 * th.J / th.R**2
    eq14 = (
        th.xdd * (th.m + k)
        + k * th.yd * th.wd
        - (sp.cos(psi) + sp.sin(psi)) / th.R * (M[0] + M[3])
        - (sp.cos(psi) - sp.sin(psi)) / th.R * (M[1] + M[2])
    )
    eq15 = (
        th.ydd * (th.m + k)
        - k * th.xd * th.wd
        + (sp.cos(psi) - sp.sin(psi)) / th.R * (M[0] + M[3])
        - (sp.cos(psi) + sp.sin(psi)) / th.R * (M[1] + M[2])
    )
    assert zero(g, rows[0] - eq14)
    assert zero(g, rows[1] - eq15)
    # The gyroscopic terms are really there: without them (14) fails.
    assert not zero(g, rows[0] - (eq14 - k * th.yd * th.wd))


def test_S3_equation_16_corrected_holds_and_printed_fails(g, th, sym):
    rows, l, d = sym
    M = th.tau
    Jc = th.JG + 4 * th.J22 + 4 * th.mw * (l**2 + d**2)  # thesis §2.5, correct (S1)
    corrected = th.wdd * (Jc + 4 * th.J * (l + d) ** 2 / th.R**2) - (l + d) / th.R * (
        -M[0] + M[1] - M[2] + M[3]
    )
    printed = th.wdd * (Jc + 4 * th.J / th.R**2 * (l**2 + d**2)) - (l + d) / th.R * (
        M[1] - M[0] + M[2] - M[3]
    )
    assert zero(g, rows[2] - corrected)
    assert not zero(g, rows[2] - printed)
    # Both printed errors on their own: the lever (l+d)² and the sign of M3, M4.
    assert not zero(g, (rows[2] - printed).xreplace(dict.fromkeys(M, 0)))
    assert not zero(g, (rows[2] - printed).xreplace({th.wdd: 0}))


# -- the printer -----------------------------------------------------------------------------
def test_markdown_of_the_thesis_robot():
    eqs = derive_equations(preset("thesis"))
    text = format_equations(eqs)
    n = eqs.n_wheels
    assert text.startswith("# Equations of motion: thesis\n")
    for heading in (
        "## Kinetic energy",
        "## Constraints",
        "## Lagrange's equations with multipliers",
        "## Reduced body-frame form",
    ):
        assert heading in text
    blocks = text.split("$$")[1::2]
    # T, n constraints, 3 + n Lagrange equations, J_B, M_r, c, (R), (R1)–(R3).
    assert len(blocks) == 1 + n + (3 + n) + 4 + 3
    for k in range(1, 4 + n):
        assert f"\\tag{{{k}}}" in text
    for k in range(1, n + 1):
        assert f"\\tag{{C{k}}}" in text
    for b in blocks:
        assert b.count("{") == b.count("}"), b
    # The thesis robot's numbers: R = 0.01 m, l + d = 0.15 m, δ = ±45°.
    assert "\\sin{\\left(\\psi + \\frac{\\pi}{4} \\right)}" in text
    assert "100 \\tau_{1} + 100 \\tau_{2} + 100 \\tau_{3} + 100 \\tau_{4}" in text


def test_latex_document_body_of_the_general_robot(g):
    text = format_equations(g, style="latex")
    assert "$$" not in text and "\\documentclass" not in text
    assert text.startswith("\\section*{Equations of motion: general four-wheel robot}")
    assert text.count("\\begin{equation*}") == text.count("\\end{equation*}") == 1 + 4 + 7 + 4
    assert "\\Delta_{l}" in text and "\\Delta_{d}" in text
    # ERRATA D9 in print: the ψ equation carries the wheels' 2 m_w (l1² + l2² + d1² + d2²).
    assert "2 m_{w} \\left(d_{1}^{2} + d_{2}^{2} + l_{1}^{2} + l_{2}^{2}\\right)" in text


def test_printer_rewrites_exactly(g, th):
    """The printer's grouping, factoring and Δl, Δd are identities (private helper)."""
    d = _Display(g)
    back = {
        sp.Symbol("Delta_l", real=True): th.l1 - th.l2,
        sp.Symbol("Delta_d", real=True): th.d1 - th.d2,
    }
    shown = [g.kinetic_energy, *(e.lhs for e in g.lagrange_equations()), *g.reduced_bias]
    for e in shown:
        assert zero(g, d.expr(e).xreplace(back) - e)
    assert g.canonical(d.reduced_mass().xreplace(back) - g.reduced_mass) == sp.zeros(3, 3)


def test_printer_rejects_an_unknown_style(g):
    with pytest.raises(ConfigError, match="style must be 'markdown' or 'latex', got 'html'"):
        format_equations(g, style="html")


# -- the entrance ----------------------------------------------------------------------------
def test_missing_body_names_the_table_and_keys():
    robot = mecanum_robot(l1=0.1, l2=0.1, d1=0.05, d2=0.05, radius=0.01)
    with pytest.raises(ConfigError) as err:
        derive_equations(robot)
    for word in ("[body]", "mass_kg", "inertia_kg_m2"):
        assert word in str(err.value)


def test_symbolic_parameters_need_the_four_wheel_layout():
    with pytest.raises(
        ConfigError, match=re.escape("four-wheel robot of thesis §2.4; this robot has 3")
    ):
        derive_equations(massive_kiwi(), symbolic_parameters=True)
    eqs = derive_equations(asymmetric(), symbolic_parameters=True)
    assert eqs.name == "asymmetric" and len(eqs.parameters) == 14


def test_to_numeric_names_missing_and_unknown_parameters(g):
    with pytest.raises(ConfigError) as err:
        g.to_numeric({"l_1": 0.1, "wheelbase": 0.2})
    text = str(err.value)
    assert "'wheelbase' is unknown" in text and "missing: l_2, d_1" in text


def test_derivation_is_cached_per_spec():
    assert derive_equations(preset("thesis")) is derive_equations(preset("thesis"))


def test_importing_dynamics_does_not_import_sympy():
    code = "import sys, mecanum.dynamics; print('sympy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
