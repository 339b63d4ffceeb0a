"""Robot–trailer dynamics (``docs/theory/trailers.md`` §6, (T-D1)–(T-D13)): the equations against an
independent sympy derivation, the KKT and reduced forms against each other, runs against energy
conservation and closed forms, and the limit of a massless trailer against the kinematic model.

The independent derivation (``derived``) works from point positions in sympy: G, the wheel centres,
the hitch H = G + R(ψ) r_H, the rod's midpoint H − (l/2) e1(β), the joint J = H − l e1(β) and
T = J − c e1(θ); velocities as Jacobians in q; T as the sum of ½ m |v|², ½ J ȧ² and the spins; M its
Hessian in q̇; h = Σ_j ∂²T/∂q̇∂q_j q̇_j − ∂T/∂q (Lagrange's left side at q̈ = 0); the rows of A from
the contact-point velocity v_Q = v_O + ω × (−R e_z) as in
``tests/trailers/test_articulated.py``, and
Ȧq̇ = ∂(A q̇)/∂q · q̇. The model builds all of them from point-velocity matrices, without sympy.

Trailer values (illustrative, the thesis gives none): l = 0.3 m, p = 0.1 m, R_t = 64.5 mm (ERRATA
TR11), m_T = 0.5 kg, J_T = 3e-3 kg·m², m_r = 0.05 kg, J_r = m_r l²/12, J_t33 = 1e-4 kg·m².
"""

from __future__ import annotations

import functools
import itertools
import math

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

from mecanum.articulated import TrailerSpec, simulate_trailer
from mecanum.dynamics.reduced import DynamicModel
from mecanum.errors import ConfigError, ShapeError, SimulationError, SingularConfigurationError
from mecanum.geometry import BodySpec, mecanum_robot, preset
from mecanum.trailer_dynamics import CHART_SWITCH_RATIO, TowingModel, simulate_towing
from mecanum.trajectory import ExpressionTrajectory, circle, line

#: Lambdified sympy against the composed point velocities: entries of M span 1e-7..1 kg and are sums
#: of a few dozen products, so 1e-12 of the largest entry is ~1e4 ulps of margin (DESIGN: ≤ 1e-12).
SYMPY = 1e-12
#: Two solutions of the same 11×11 linear equations (KKT vs reduced), in the scaled units of (T-D6)
#: where the systems are well conditioned: round-off ~1e-15; the promise is 1e-10.
FORMS = 1e-10
#: DOP853 at rtol 1e-12 integrates W and D with the state; the promise of the power balance is 1e-8.
ENERGY = 1e-8
#: The promised accuracy of integrated trajectories against closed forms (DESIGN §5: 1e-9).
INTEGRATED = 1e-9
#: The constraints hold by construction (q̇ = S ν): |A q̇| is round-off on O(1) m/s-scaled rows.
RESIDUAL = 1e-13
#: Finite differences used only here, to check that the exact Ṡν is the derivative of S along q̇:
#: a central difference with step 1e-6 has truncation error ~1e-12 and round-off ~1e-10 relative.
CENTRAL_DIFFERENCE = 1e-8

L, P, RT = 0.3, 0.1, 0.0645
D45 = math.pi / 4
MASSES = dict(
    mass=0.5, inertia=3e-3, rod_mass=0.05, rod_inertia=0.05 * L**2 / 12, wheel_inertia_axle=1e-4
)


def trailer(wheel_type="conventional", joint="free", **kw) -> TrailerSpec:
    values = {**MASSES, **kw}
    return TrailerSpec(
        rod_length=values.pop("rod_length", L),
        half_track=values.pop("half_track", P),
        wheel_radius=values.pop("wheel_radius", RT),
        wheel_type=wheel_type,
        roller_angles=(D45, -D45) if wheel_type == "mecanum" else None,
        joint=joint,
        **values,
    )


SCENARIOS = {
    1: ("conventional", "free"),
    2: ("conventional", "fixed"),
    3: ("mecanum", "free"),
    4: ("mecanum", "fixed"),
}


def spec_of(scenario: int, **kw) -> TrailerSpec:
    return trailer(*SCENARIOS[scenario], **kw)


THESIS = preset("thesis")
#: An asymmetric robot: G is not the wheels' centroid (their first moment is non-zero), rollers are
#: not ±45°, every inertia is non-zero.
ASYMMETRIC = mecanum_robot(
    l1=0.12,
    l2=0.08,
    d1=0.06,
    d2=0.04,
    radius=0.02,
    roller_angles_deg=(40.0, -50.0, -45.0, 45.0),
    body=BodySpec(mass=1.3, inertia=0.011),
    wheel_mass=0.07,
    wheel_inertia_axle=1.4e-5,
    wheel_inertia_vertical=9e-6,
)
OFFSETS = dict(robot_hitch=(-0.13, 0.02), trailer_hitch=0.07)


def torques(scale=1e-3):
    """Time-varying torques, different on every wheel, so that the robot turns and reverses."""
    return [lambda t, k=k: scale * (1 + 0.5 * math.sin(0.7 * t + k)) for k in range(4)]


def random_state(model: TowingModel, rng, chart=None):
    """A configuration with every angle random and a q̇ = S ν that satisfies the constraints."""
    km = model.kinematics
    q = np.zeros(model.n_coordinates)
    q[:2] = rng.uniform(-2, 2, 2)
    q[2 : km.n_configuration] = rng.uniform(-math.pi, math.pi, km.n_configuration - 2)
    q[km.n_configuration :] = rng.uniform(-10, 10, km.n_wheels)
    K = chart or model.best_chart(q)[0]
    nu = rng.normal(size=model.dof) * np.array([0.3 if k < 2 else 1.0 for k in K])
    return q, model.speed_basis(q, K) @ nu


# -- the independent derivation ----------------------------------------------------------------


def _e1(a):
    return sp.Matrix([sp.cos(a), sp.sin(a), 0])


def _e2(a):
    return sp.Matrix([-sp.sin(a), sp.cos(a), 0])


def _rot(a, x, y):
    return sp.Matrix([sp.cos(a) * x - sp.sin(a) * y, sp.sin(a) * x + sp.cos(a) * y, 0])


@functools.cache
def derived(robot, spec):
    """Lambdified (M(q), h(q, q̇), A(q), Ȧq̇(q, q̇)) from point positions; see the module doc."""
    fixed = spec.joint == "fixed"
    n = robot.n_wheels + 2
    names = ["x", "y", "psi", *([] if fixed else ["beta"]), "theta"]
    names += [f"phi{i + 1}" for i in range(n)]
    q = sp.Matrix(sp.symbols(" ".join(f"{k}_" for k in names), real=True))
    qd = sp.Matrix(sp.symbols(" ".join(f"{k}dot" for k in names), real=True))
    x, y, psi = q[0], q[1], q[2]
    theta = q[3] if fixed else q[4]
    beta = theta if fixed else q[3]
    phid = qd[len(q) - n :]
    l, p, c = (sp.Float(v, 30) for v in (spec.rod_length, spec.half_track, spec.trailer_hitch))
    hx, hy = (sp.Float(v, 30) for v in spec.robot_hitch)
    G = sp.Matrix([x, y, 0])
    H = G + _rot(psi, hx, hy)
    rod_mid = H - l / 2 * _e1(beta)
    T = H - l * _e1(beta) - c * _e1(theta)

    def vel(P):
        return P.jacobian(q) * qd

    def sq(v):
        return (v.T * v)[0]

    kin = sp.Rational(1, 2) * robot.body.mass * sq(vel(G))
    kin += sp.Rational(1, 2) * spec.rod_mass * sq(vel(rod_mid))
    kin += sp.Rational(1, 2) * spec.mass * sq(vel(T))
    psid = qd[2]
    yaw = robot.body.inertia + sum(w.inertia_vertical for w in robot.wheels)
    kin += sp.Rational(1, 2) * yaw * psid**2
    kin += sp.Rational(1, 2) * spec.rod_inertia * qd[names.index("theta" if fixed else "beta")] ** 2
    kin += sp.Rational(1, 2) * spec.inertia * qd[names.index("theta")] ** 2
    wheels = []  # (centre, body angle, heading, δ or None, radius)
    for i, w in enumerate(robot.wheels):
        O = G + _rot(psi, w.x, w.y)
        kin += sp.Rational(1, 2) * w.mass * sq(vel(O))
        kin += sp.Rational(1, 2) * w.inertia_axle * phid[i] ** 2
        wheels.append((O, psi, w.heading, w.roller_angle, w.radius))
    deltas = spec.roller_angles if spec.wheel_type == "mecanum" else (None, None)
    for k, sign in enumerate((1, -1)):
        wheels.append((T + sign * p * _e2(theta), theta, 0.0, deltas[k], spec.wheel_radius))
        kin += sp.Rational(1, 2) * spec.wheel_inertia_axle * phid[robot.n_wheels + k] ** 2
    M = sp.hessian(kin, qd)
    dT_dqd = sp.Matrix([kin.diff(v) for v in qd])
    h = dT_dqd.jacobian(q) * qd - sp.Matrix([kin.diff(v) for v in q])
    ez = sp.Matrix([0, 0, 1])
    rows = []
    for i, (O, a, hd, delta, R) in enumerate(wheels):
        ad = (sp.Matrix([a]).jacobian(q) * qd)[0]
        omega = phid[i] * _e2(a + hd) + ad * ez
        vq = vel(O) + omega.cross(-R * ez)
        if delta is None:
            rows += [vq.dot(_e1(a + hd)), vq.dot(_e2(a + hd))]
        else:
            rows.append(vq.dot(sp.sin(delta) * _e1(a + hd) - sp.cos(delta) * _e2(a + hd)))
    Aq = sp.Matrix(rows)
    A = Aq.jacobian(qd)
    adq = Aq.jacobian(q) * qd  # Ȧ q̇ = Σ_j ∂(A q̇)/∂q_j q̇_j
    args = (list(q), list(qd))
    return (
        sp.lambdify([list(q)], M, "numpy"),
        sp.lambdify(args, h, "numpy"),
        sp.lambdify([list(q)], A, "numpy"),
        sp.lambdify(args, adq, "numpy"),
    )


@pytest.mark.parametrize("scenario", [1, 2, 3, 4])
def test_equations_equal_the_independent_derivation(scenario):
    # (T-D1), (T-D3), (T-D5) against sympy, on a robot and trailer with every term present.
    spec = spec_of(scenario, **OFFSETS)
    model = TowingModel.of(ASYMMETRIC, spec)
    M_s, h_s, A_s, adq_s = derived(ASYMMETRIC, spec)
    rng = np.random.default_rng(20260701 + scenario)
    rows = list(model.rows)
    for _ in range(5):
        q, _ = random_state(model, rng)
        qd = rng.normal(size=model.n_coordinates)  # M, h and Ȧq̇ are defined for any q̇
        M = model.mass_matrix(q)
        Ms = np.array(M_s(q), dtype=float)
        assert_allclose(M, Ms, rtol=SYMPY, atol=SYMPY * np.max(np.abs(Ms)))
        hs = np.array(h_s(q, qd), dtype=float).ravel()
        assert_allclose(
            model.velocity_terms(q, qd), hs, rtol=SYMPY, atol=SYMPY * np.max(np.abs(hs))
        )
        As = np.array(A_s(q), dtype=float)[rows]
        assert_allclose(model.constraint_matrix(q), As, rtol=0, atol=SYMPY)
        adq = np.array(adq_s(q, qd), dtype=float).ravel()[rows]
        assert_allclose(
            model.constraint_rate_terms(q, qd), adq, rtol=SYMPY, atol=SYMPY * np.max(np.abs(adq))
        )
        assert np.all(np.linalg.eigvalsh(M) > 0)


@pytest.mark.parametrize("scenario", [1, 2, 3, 4])
def test_constraint_rows_are_the_kinematic_models(scenario):
    model = TowingModel.of(THESIS, spec_of(scenario, **OFFSETS))
    rng = np.random.default_rng(7)
    for _ in range(5):
        q, _ = random_state(model, rng)
        A = model.kinematics.constraint_matrix(q)[list(model.rows)]
        assert_allclose(model.constraint_matrix(q), A, rtol=0, atol=1e-15)


def test_velocity_terms_are_mdot_qdot_minus_dT_dq():
    # (T-D3) against its definition, with Ṁ and ∂T/∂q from the exact gradient (T-D2).
    model = TowingModel.of(ASYMMETRIC, spec_of(1, **OFFSETS))
    rng = np.random.default_rng(3)
    for _ in range(5):
        q, _ = random_state(model, rng)
        qd = rng.normal(size=model.n_coordinates)
        grad = model.mass_matrix_gradient(q)
        Mdot = np.einsum("kij,k->ij", grad, qd)
        dT_dq = 0.5 * np.einsum("i,kij,j->k", qd, grad, qd)
        h = Mdot @ qd - dT_dq
        assert_allclose(model.velocity_terms(q, qd), h, rtol=1e-12, atol=1e-14)


def test_speed_basis_spans_the_null_space_and_its_rate_is_its_derivative():
    model = TowingModel.of(ASYMMETRIC, spec_of(1, **OFFSETS))
    rng = np.random.default_rng(11)
    for K in model.charts():
        q, qd = random_state(model, rng, chart=K)
        S = model.speed_basis(q, K)
        assert_allclose(model.constraint_matrix(q) @ S, 0.0, atol=1e-14)
        nu = qd[list(K)]
        eps = 1e-6  # the derivative of S(q(t)) ν along q̇, by central differences
        fd = (model.speed_basis(q + eps * qd, K) - model.speed_basis(q - eps * qd, K)) @ nu
        fd /= 2 * eps
        exact = model.speed_basis_rate(q, qd, K)
        assert_allclose(exact, fd, rtol=0, atol=CENTRAL_DIFFERENCE * np.max(np.abs(exact)))


@pytest.mark.parametrize("scenario", [1, 2, 3, 4])
def test_reduced_and_kkt_forms_agree_at_random_states(scenario):
    # Every chart a run may use at the state (condition number within CHART_SWITCH_RATIO of the
    # best, (T-D9)); a chart near its own singular set loses digits like its condition number.
    model = TowingModel.of(ASYMMETRIC, spec_of(scenario, **OFFSETS))
    rng = np.random.default_rng(100 + scenario)
    D = model.column_scale
    used = set()
    for _ in range(12):
        q, qd = random_state(model, rng)
        Q = model.generalized_forces(qd, rng.normal(scale=1e-2, size=4), bearing_friction=2e-4)
        a_kkt, _ = model.solve_kkt(q, qd, Q)
        _, best = model.best_chart(q)
        for K in model.charts():
            if model.chart_condition(q, K) > CHART_SWITCH_RATIO * best:
                continue
            used.add(K)
            a_red = model.accelerations(q, qd, Q, chart=K)
            assert_allclose(a_red / D, a_kkt / D, rtol=0, atol=FORMS * np.max(np.abs(a_kkt / D)))
    assert used == set(model.charts())


@pytest.mark.parametrize("scenario", [1, 2, 3, 4])
def test_prescribed_solution_is_the_kkt_solution_with_its_torques(scenario):
    # (T-D10): the least-squares torques produce the wrench, and with them the KKT system moves the
    # robot exactly as prescribed.
    model = TowingModel.of(ASYMMETRIC, spec_of(scenario, **OFFSETS))
    rng = np.random.default_rng(200 + scenario)
    for _ in range(5):
        q, qd = random_state(model, rng)
        acc = rng.normal(size=3)
        qdd, wrench, tau = model.prescribed_accelerations(q, qd, acc, bearing_friction=2e-4)
        assert_allclose(qdd[:3], acc, rtol=1e-12, atol=1e-14)
        a_kkt, _ = model.solve_kkt(q, qd, model.generalized_forces(qd, tau, 2e-4))
        D = model.column_scale
        assert_allclose(qdd / D, a_kkt / D, rtol=0, atol=FORMS * np.max(np.abs(a_kkt / D)))
        JW = model.speed_basis(q, model.best_chart(q, prescribed=True)[0])[
            list(model.kinematics.wheel_index[:4]), :3
        ]
        assert_allclose(JW.T @ tau, wrench, rtol=1e-12, atol=1e-15)


def test_charts():
    # (T-D7): a conventional axle leaves out one body coordinate; Mecanum trailers have one chart.
    names = {}
    for s in (1, 2, 3, 4):
        model = TowingModel.of(THESIS, spec_of(s))
        names[s] = [[model.coordinates[k] for k in K] for K in model.charts()]
    assert names[1] == [
        ["x", "y", "psi", "theta"],
        ["x", "psi", "beta", "theta"],
        ["y", "psi", "beta", "theta"],
    ]
    assert names[2] == [["x", "y", "psi"], ["x", "psi", "theta"], ["y", "psi", "theta"]]
    assert names[3] == [["x", "y", "psi", "beta", "theta"]]
    assert names[4] == [["x", "y", "psi", "theta"]]
    # With the joint ahead of the axle, scenario 1 can also solve θ̇ from the side row.
    assert TowingModel.of(THESIS, spec_of(1, trailer_hitch=0.1)).charts(prescribed=True) == (
        (0, 1, 2, 3),
        (0, 1, 2, 4),
    )


# -- runs ----------------------------------------------------------------------------------------


@pytest.mark.parametrize("scenario", [1, 2, 3, 4])
def test_power_balance_with_time_varying_torques(scenario):
    run = simulate_towing(
        THESIS,
        spec_of(scenario),
        torques=torques(),
        t_end=10.0,
        dt=0.1,
        theta0=0.2,
        **({} if scenario in (2, 4) else {"beta0": 0.1}),
    )
    assert run.checks["power_balance_error"] < ENERGY
    d_ke = run.kinetic_energy - run.kinetic_energy[0]
    assert np.max(np.abs(d_ke - run.input_work)) < ENERGY * np.max(np.abs(run.input_work))
    assert run.checks["constraint_residual_m_s"] < RESIDUAL
    assert run.checks["kkt_reduced_difference"] < FORMS
    assert np.max(np.abs(run.input_work)) > 1e-3  # the torques did work: a real test
    assert np.all(run.dissipated_energy == 0.0)


def test_power_balance_with_bearing_friction():
    run = simulate_towing(
        THESIS, spec_of(1), torques=torques(), t_end=10.0, dt=0.1, theta0=0.2, bearing_friction=2e-4
    )
    d_ke = run.kinetic_energy - run.kinetic_energy[0]
    assert run.dissipated_energy[-1] > 1e-3 * run.input_work[-1] > 0
    assert np.all(np.diff(run.dissipated_energy) >= 0)
    assert np.max(np.abs(d_ke - run.input_work + run.dissipated_energy)) < ENERGY * np.max(
        np.abs(run.input_work)
    )
    assert run.checks["power_balance_error"] < ENERGY
    assert_allclose(run.bearing_torques, -2e-4 * run.wheel_rates[:, 4:], rtol=1e-15)


@pytest.mark.parametrize("scenario", [1, 3, 4])
def test_kinetic_energy_is_constant_without_torques(scenario):
    zero = [lambda t: 0.0] * 4
    kw = {"beta0": 0.3} if scenario in (1, 3) else {}
    run = simulate_towing(
        THESIS,
        spec_of(scenario),
        torques=zero,
        t_end=10.0,
        dt=0.5,
        theta0=-0.2,
        initial_velocity_world=(0.05, -0.02, 0.4),
        theta_rate0=0.3,
        **kw,
    )
    ke = run.kinetic_energy
    assert np.max(np.abs(ke - ke[0])) < ENERGY * ke[0]
    assert np.max(np.abs(run.input_work)) == 0.0
    assert np.ptp(run.velocity_world[:, 0]) > 1e-3  # energy moves between robot and trailer


def test_rotating_the_initial_heading_rotates_the_trajectory():
    # Body-frame torques, a world turned by α: the whole motion turns by α about the origin (and
    # uses other charts, (T-D9), since the charts are world-bound).
    alpha = 1.1
    # 5 s: later the trailer flails (β sweeps 10 rad) and amplifies round-off beyond the promise.
    kw = dict(torques=torques(), t_end=5.0, dt=0.5)
    a = simulate_towing(THESIS, spec_of(1, trailer_hitch=0.05), beta0=0.3, theta0=0.1, **kw)
    b = simulate_towing(
        THESIS,
        spec_of(1, trailer_hitch=0.05),
        initial_pose=(0.0, 0.0, alpha),
        beta0=0.3 + alpha,
        theta0=0.1 + alpha,
        **kw,
    )
    c, s = math.cos(alpha), math.sin(alpha)
    R = np.array([[c, -s], [s, c]])
    # Two independent integrations, each within the promise: they differ by up to twice it.
    tol = 2 * INTEGRATED
    scale = np.max(np.abs(a.pose[:, :2]))
    assert_allclose(b.pose[:, :2], a.pose[:, :2] @ R.T, rtol=0, atol=tol * scale)
    assert_allclose(b.trailer_centre, a.trailer_centre @ R.T, rtol=0, atol=tol * scale)
    for x, y in ((a.pose[:, 2], b.pose[:, 2]), (a.beta, b.beta), (a.theta, b.theta)):
        assert_allclose(y - alpha, x, rtol=0, atol=tol * np.max(np.abs(x)))
    assert_allclose(
        b.wheel_angles, a.wheel_angles, rtol=0, atol=tol * np.max(np.abs(a.wheel_angles))
    )
    assert_allclose(b.traction, a.traction, rtol=0, atol=1e-7 * np.max(np.abs(a.traction)))
    assert a.solver["charts"] != b.solver["charts"] or a.solver["chart_switches"] > 0


def test_a_massless_trailer_approaches_the_kinematic_model_scenario2():
    # Scenario 2 has no free DOF: as the trailer's masses and inertias go to ε times the robot's,
    # θ(t) of the dynamic run approaches the kinematic model driven by the robot's own dynamics
    # (without the trailer), with an error ∝ ε.
    dm = DynamicModel(THESIS)
    J = dm.kinematics.jacobian
    taus = torques()

    def robot_alone(t, nu):
        return dm.acceleration(nu, [f(t) for f in taus])

    sol = solve_ivp(
        robot_alone,
        (0.0, 10.0),
        np.zeros(3),
        method="DOP853",
        rtol=1e-13,
        atol=1e-16,
        dense_output=True,
    )
    rates = [lambda t, i=i: float(J[i] @ sol.sol(t)) for i in range(3)]
    geometry = dict(
        rod_length=L, half_track=P, wheel_radius=RT, wheel_type="conventional", joint="fixed"
    )
    kin = simulate_trailer(
        THESIS, TrailerSpec(**geometry), rates, known=(0, 1, 2), t_end=10.0, dt=0.5, theta0=0.5
    )
    mp = dm.mass
    errors = []
    epsilons = (1e-2, 1e-4, 1e-6)
    for eps in epsilons:
        spec = TrailerSpec(
            **geometry,
            mass=eps * mp.mass,
            inertia=eps * mp.yaw_inertia,
            wheel_inertia_axle=eps * mp.spin_inertia[0],
        )
        run = simulate_towing(THESIS, spec, torques=taus, t_end=10.0, dt=0.5, theta0=0.5)
        errors.append(float(np.max(np.abs(run.theta - kin.theta))))
    orders = [math.log10(e0 / e1) / 2 for e0, e1 in itertools.pairwise(errors)]
    assert errors[0] > 1e-3  # the trailer's load matters at ε = 1e-2
    # First order in ε, to 1 %: the error at ε = 1e-6 (8e-7 rad) is 1e4 times the integration's.
    assert_allclose(orders, 1.0, atol=0.01)


def test_towed_straight_follows_the_closed_form_dynamically_t13():
    # (T13) holds for the dynamic model too: scenario 2's trailer has no free DOF. x_G = R t²/4 as
    # in thesis Fig 2.16 (R = 0.01 m), θ0 = 0.5 rad: θ(10 s) = 0.22104 rad.
    traj = ExpressionTrajectory.from_strings("0.0025*t**2", "0", "0")
    run = simulate_towing(THESIS, spec_of(2), robot_trajectory=traj, t_end=10.0, dt=0.1, theta0=0.5)
    expected = np.tan(0.25) * np.exp(-run.pose[:, 0] / L)
    assert_allclose(np.tan(run.theta / 2), expected, rtol=INTEGRATED, atol=0)
    assert round(float(run.theta[-1]), 5) == 0.22104
    assert_allclose(run.pose[:, 0], 0.0025 * run.t**2, rtol=1e-15, atol=0)
    # What the robot supplies is the trailer's (and its own) inertia: no friction, so W = ΔT.
    d_ke = run.kinetic_energy - run.kinetic_energy[0]
    assert_allclose(run.input_work, d_ke, rtol=0, atol=ENERGY * d_ke[-1])


def test_trailer_heading_rate_decays_as_the_closed_form_t_d13():
    # (T-D13): with the rod pinned at T (c = 0) the pull makes no moment about T: θ̇ decays with the
    # bearing friction alone, whatever the robot does.
    b = 1e-4
    spec = spec_of(1)
    run = simulate_towing(
        THESIS,
        spec,
        torques=torques(),
        t_end=10.0,
        dt=0.5,
        theta0=0.2,
        theta_rate0=0.3,
        bearing_friction=b,
    )
    tau = (spec.inertia * RT**2 + 2 * spec.wheel_inertia_axle * P**2) / (2 * b * P**2)
    assert_allclose(run.theta_rate, 0.3 * np.exp(-run.t / tau), rtol=INTEGRATED, atol=0)
    free = simulate_towing(
        THESIS, spec, torques=torques(), t_end=10.0, dt=0.5, theta0=0.2, theta_rate0=0.3
    )
    assert_allclose(free.theta, 0.2 + 0.3 * free.t, rtol=INTEGRATED, atol=0)
    assert np.ptp(free.beta - free.pose[:, 2]) > 0.1  # the robot moved the rod meanwhile


def test_steady_towing_pulls_with_the_bearing_drag_t_d12():
    # (T-D12): straight at constant v, aligned: F_H = 2 b v / R_t² along the motion.
    b, v = 1e-3, 0.2
    run = simulate_towing(
        THESIS,
        spec_of(2),
        robot_trajectory=line(velocity=(v, 0.0)),
        t_end=2.0,
        dt=1.0,
        theta0=0.0,
        bearing_friction=b,
    )
    assert_allclose(run.hitch_force[:, 0], 2 * b * v / RT**2, rtol=1e-12)
    assert_allclose(run.hitch_force[:, 1], 0.0, atol=1e-15)
    assert_allclose(run.source_wrench[:, 0], 2 * b * v / RT**2, rtol=1e-12)  # the robot supplies it
    assert_allclose(run.traction[:, 4:], -b * v / RT**2, rtol=1e-12)  # λ_roll = −b φ̇ / R_t
    shared = np.broadcast_to(run.torques[:, :1], run.torques.shape)
    assert_allclose(run.torques, shared, rtol=1e-12)  # shared equally: least squares
    assert_allclose(run.input_work, run.dissipated_energy, rtol=1e-12)
    assert_allclose(run.dissipated_energy[-1], 2 * b * (v / RT) ** 2 * 2.0, rtol=1e-12)


def test_reversing_jackknifes_at_the_hitch_angle_limit():
    spec = spec_of(1, trailer_hitch=0.1, hitch_angle_limit=math.radians(45))
    with pytest.raises(
        SimulationError,
        match=r"t = 18\.99\d+ s: .*hitch-angle limit 45° "
        r"\(\|β − ψ\|; jackknifing; ψ = 0°, β = 45°",
    ):
        simulate_towing(
            THESIS,
            spec,
            robot_trajectory=line(velocity=(-0.1, 0.0)),
            t_end=30.0,
            dt=0.1,
            theta0=0.05,
        )
    with pytest.raises(SimulationError, match=r"t = 0 s: the initial configuration exceeds"):
        simulate_towing(THESIS, spec, torques=torques(), t_end=1.0, dt=0.5, beta0=1.0)


def test_a_turning_robot_jams_a_trailer_pinned_at_its_axle_centre():
    # Scenario 1, c = 0: the trailer does not follow (T-D13), the rod swings onto the axle.
    traj = circle(radius=0.5, period=20.0, heading="tangent")
    with pytest.raises(SingularConfigurationError, match=r"t = 3\.262\d* s: .*β − θ = 90°.*jams"):
        # rtol 1e-10: following the fold (T14) to 1e5 rad/s at 1e-12 takes 4× longer, for the
        # same t* to 8 digits.
        simulate_towing(
            THESIS,
            spec_of(1),
            robot_trajectory=traj,
            t_end=10.0,
            dt=0.1,
            beta0=math.pi / 2 + 0.2,
            theta0=math.pi / 2,
            rtol=1e-10,
        )


@pytest.mark.slow
def test_a_drawbar_steers_the_trailer_only_against_drag():
    # c > 0: with bearing friction the trailer settles on a circle inside the robot's; without, the
    # system is conservative and nothing settles (docs/theory/trailers.md §6).
    traj = circle(radius=0.5, period=20.0, heading="tangent")
    gammas = {}
    for b in (0.0, 1e-4, 1e-3):
        run = simulate_towing(
            THESIS,
            spec_of(1, trailer_hitch=0.1),
            robot_trajectory=traj,
            t_end=80.0,
            dt=10.0,
            beta0=math.pi / 2,
            theta0=math.pi / 2,
            bearing_friction=b,
        )
        gammas[b] = np.degrees(run.beta - run.theta)
        assert run.checks["power_balance_error"] < ENERGY
    assert abs(gammas[1e-4][-1] - 22.07) < 0.01 and np.ptp(gammas[1e-4][-3:]) < 0.05
    assert abs(gammas[1e-3][-1] - 15.23) < 0.01 and np.ptp(gammas[1e-3][-3:]) < 1e-3
    assert np.max(gammas[0.0]) > 110


def test_voltage_drive_acts_through_the_motors():
    volts = [lambda t, k=k: 2.0 + math.sin(t + k) for k in range(4)]
    run = simulate_towing(THESIS, spec_of(3), voltages=volts, t_end=3.0, dt=0.5, theta0=0.1)
    motor = THESIS.motor
    U = np.array([[f(t) for f in volts] for t in run.t])
    assert_allclose(run.voltages, U)
    assert_allclose(run.torques, motor.wheel_torque(U, run.wheel_rates[:, :4]), rtol=1e-14)
    assert_allclose(run.currents, motor.current(U, run.wheel_rates[:, :4]), rtol=1e-14)
    assert run.checks["power_balance_error"] < ENERGY
    assert "U1_V" in run.columns() and "I4_A" in run.columns()


def test_rk4_converges_to_the_adaptive_run_at_fourth_order():
    kw = dict(torques=torques(), t_end=2.0, dt=0.5, theta0=0.2, beta0=0.1)
    ref = simulate_towing(THESIS, spec_of(1), **kw)
    errors = []
    for step in (0.02, 0.01):
        run = simulate_towing(THESIS, spec_of(1), method="rk4", step=step, **kw)
        errors.append(float(np.max(np.abs(run.q - ref.q))))
        assert run.solver["method"] == "rk4"
    assert 14 < errors[0] / errors[1] < 18  # 2⁴ = 16


def test_initial_rates():
    model = TowingModel.of(THESIS, spec_of(1))
    q = model.kinematics.configuration(beta=0.4, theta=0.1)
    qd = model.initial_rates(q, (0.1, 0.0, 0.0), theta_rate=0.2)
    assert_allclose(model.constraint_matrix(q) @ qd, 0.0, atol=1e-16)
    assert qd[4] == pytest.approx(0.2, abs=1e-15)
    # c = 0: the robot's velocity fixes β̇ through the side row, l cos γ β̇ = v_H·e2(θ).
    assert qd[3] == pytest.approx(-0.1 * math.sin(0.1) / (L * math.cos(0.3)), rel=1e-12)
    with pytest.raises(ConfigError, match=r"beta_rate = 1 rad/s is not possible: .* give "):
        model.initial_rates(q, (0.1, 0.0, 0.0), beta_rate=1.0)


def test_missing_mass_properties_name_the_trailer_keys():
    bare = TrailerSpec(
        rod_length=L, half_track=P, wheel_radius=RT, wheel_type="conventional", joint="free"
    )
    with pytest.raises(ConfigError) as info:
        simulate_towing(THESIS, bare, torques=torques(), t_end=1.0, dt=0.5)
    problems = info.value.problems
    assert len(problems) == 2
    assert problems[0].startswith("trailer.mass_kg is missing")
    assert problems[1].startswith("trailer.inertia_kg_m2 is missing")
    # A massless rod and massless wheel spins are fine.
    TowingModel(THESIS, trailer(rod_mass=0.0, rod_inertia=0.0, wheel_inertia_axle=0.0))
    no_body = mecanum_robot(l1=0.1, l2=0.1, d1=0.05, d2=0.05, radius=0.01)
    with pytest.raises(ConfigError, match=r"dynamics needs the chassis mass"):
        TowingModel(no_body, trailer())


def test_bad_inputs():
    spec = spec_of(1)
    base = dict(t_end=1.0, dt=0.5)
    with pytest.raises(ConfigError, match="exactly one of torques, voltages or robot_trajectory"):
        simulate_towing(THESIS, spec, **base)
    with pytest.raises(ConfigError, match="exactly one"):
        simulate_towing(THESIS, spec, torques=torques(), voltages=torques(), **base)
    with pytest.raises(ConfigError) as info:
        simulate_towing(
            THESIS, spec, torques=torques()[:3], method="rk4", bearing_friction=-1.0, **base
        )
    assert len(info.value.problems) == 3  # every problem at once
    no_motor = mecanum_robot(
        l1=0.1, l2=0.1, d1=0.05, d2=0.05, radius=0.01, body=BodySpec(mass=1.0, inertia=0.01)
    )
    with pytest.raises(ConfigError, match="voltage drive needs a motor for every wheel"):
        simulate_towing(no_motor, spec, voltages=torques(), **base)
    traj = line(velocity=(0.1, 0.0))
    with pytest.raises(ConfigError, match=r"initial_pose .* differs from the robot trajectory"):
        simulate_towing(THESIS, spec, robot_trajectory=traj, initial_pose=(1.0, 0.0, 0.0), **base)
    with pytest.raises(ShapeError, match="initial_velocity_world must have shape"):
        simulate_towing(THESIS, spec, torques=torques(), initial_velocity_world=(0.0, 0.0), **base)
    with pytest.raises(ConfigError, match="robot_trajectory must be a Trajectory"):
        simulate_towing(THESIS, spec, robot_trajectory="x = t", **base)
    with pytest.raises(ConfigError, match="trailer must be a TrailerSpec"):
        TowingModel(THESIS, "trailer")


def test_columns_follow_the_public_contract():
    run = simulate_towing(THESIS, spec_of(1), torques=torques(), t_end=1.0, dt=0.5)
    cols = run.columns()
    expected = ["t_s", "x_m", "y_m", "psi_rad", "xdot_m_s", "ydot_m_s", "psidot_rad_s"]
    expected += [f"phi{i}_rad" for i in range(1, 7)] + [f"phidot{i}_rad_s" for i in range(1, 7)]
    expected += [f"M{i}_Nm" for i in range(1, 5)] + [f"lambda{i}_N" for i in range(1, 7)]
    expected += ["lambda_side_N", "beta_rad", "theta_rad", "xT_m", "yT_m", "hitch_Fx_N"]
    expected += ["hitch_Fy_N", "kinetic_energy_J", "input_work_J", "dissipated_energy_J"]
    assert list(cols) == expected
    assert all(v.shape == run.t.shape for v in cols.values())
    assert_allclose(cols["xT_m"], run.trailer_centre[:, 0])
    traj = simulate_towing(
        THESIS, spec_of(3), robot_trajectory=line(velocity=(0.1, 0.0)), **{"t_end": 1.0, "dt": 0.5}
    )
    tcols = list(traj.columns())
    assert "lambda_side_N" not in tcols
    assert tcols[-6:-3] == ["source_Fx_N", "source_Fy_N", "source_Mz_Nm"]
    assert traj.drive == "trajectory" and run.drive == "torque"


def test_thresholds():
    assert CHART_SWITCH_RATIO >= 2
