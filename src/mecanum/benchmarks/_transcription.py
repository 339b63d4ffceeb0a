"""The yardstick of the planning benchmark: a direct transcription solved by CasADi/IPOPT.

Minimum time through pose waypoints, at rest at both ends: states (x, y, ψ, ẋ, ẏ, ψ̇) at
N + 1 nodes, wheel torques constant on each of the N intervals, one free duration per
waypoint interval (the intervals split N evenly), explicit RK4 on the reduced dynamics
M_r ν̇ + c(ν) = J_Bᵀ τ, and at every node the limits |U_i| ≤ U_max (back-EMF included) and
|λ_i| ≤ μ N_i with the torques of the interval that starts there and of the one that ends
there. The formulation the issue measured (2.336 s at N = 100, 2.242 s at N = 400); it is
imported by the benchmark only (casadi is an optional extra).
"""

from __future__ import annotations

import time

import numpy as np

from mecanum.planning import DriveLimits

__all__ = ["transcription"]


def transcription(
    robot, waypoints, N: int, *, init=None, voltage_margin: float = 0.0, print_level: int = 0
) -> dict:
    """Solve the minimum-time problem by direct transcription; the times and the solution.

    Parameters
    ----------
    robot : RobotSpec
    waypoints : array_like (W, 3)
    N : int
        Intervals in all (a multiple of W − 1).
    init : dict, optional
        ``{"X": (N + 1, 6), "U": (N, n), "T": (W − 1,)}`` initial guess; default a straight
        interpolation of the waypoints at 1 s per interval.

    Returns
    -------
    dict
        ``duration_s``, ``solve_s`` (IPOPT), ``setup_s``, ``status``, ``X``, ``U``, ``T``.
    """
    import casadi as ca

    t0 = time.perf_counter()
    lim = DriveLimits.of(robot, voltage_margin=voltage_margin)
    dyn = lim.dynamics
    J = np.asarray(dyn.kinematics.jacobian)
    n = J.shape[0]
    Minv = np.asarray(dyn.reduced_mass_inv)
    m, (bx, by) = dyn.mass.mass, dyn.beta
    jw = np.asarray(dyn.mass.spin_inertia)
    scale = np.asarray(dyn.traction_scale)
    wp = np.asarray(waypoints, dtype=float)
    P = wp.shape[0] - 1
    per = N // P

    def f(x, tau):
        psi = x[2]
        c, s = ca.cos(psi), ca.sin(psi)
        vx = c * x[3] + s * x[4]
        vy = -s * x[3] + c * x[4]
        w = x[5]
        bias = ca.vertcat(
            -m * w * vy - w * w * by, m * w * vx + w * w * bx, w * (by * vx - bx * vy)
        )
        nud = ca.mtimes(Minv, ca.mtimes(J.T, tau) - bias)
        ax_b, ay_b = nud[0] - w * vy, nud[1] + w * vx
        return ca.vertcat(x[3], x[4], x[5], c * ax_b - s * ay_b, s * ax_b + c * ay_b, nud[2]), (
            ca.vertcat(vx, vy, w),
            nud,
        )

    opti = ca.Opti()
    X = opti.variable(6, N + 1)
    U = opti.variable(n, N)
    T = opti.variable(P)
    opti.minimize(ca.sum1(T))
    opti.subject_to(T >= 0.05)
    for k in range(N):
        h = T[k // per] / per
        x, u = X[:, k], U[:, k]
        k1 = f(x, u)[0]
        k2 = f(x + h / 2 * k1, u)[0]
        k3 = f(x + h / 2 * k2, u)[0]
        k4 = f(x + h * k3, u)[0]
        opti.subject_to(X[:, k + 1] == x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4))
    a_gain, c_gain = lim.voltage_gain, lim.emf_damping
    for k in range(N + 1):
        for j in (k - 1, k):
            if not 0 <= j < N:
                continue
            _, (nu, nud) = f(X[:, k], U[:, j])
            rate = ca.mtimes(J, nu)
            acc = ca.mtimes(J, nud)
            for i in range(n):
                volt = (U[i, j] + c_gain[i] * rate[i]) / a_gain[i]
                opti.subject_to(
                    opti.bounded(
                        -lim.torque_voltage[i] / a_gain[i], volt, lim.torque_voltage[i] / a_gain[i]
                    )
                )
                if np.isfinite(lim.torque_traction[i]):
                    lam = (U[i, j] - jw[i] * acc[i]) * scale[i]
                    cap = lim.torque_traction[i] * abs(scale[i])
                    opti.subject_to(opti.bounded(-cap, lam, cap))
    for p in range(P + 1):
        opti.subject_to(X[:3, p * per] == wp[p])
    opti.subject_to(X[3:, 0] == 0)
    opti.subject_to(X[3:, N] == 0)
    if init is None:
        s = np.linspace(0, P, N + 1)
        Xg = np.zeros((N + 1, 6))
        for c in range(3):
            Xg[:, c] = np.interp(s, np.arange(P + 1), wp[:, c])
        init = {"X": Xg, "U": np.zeros((N, n)), "T": np.ones(P)}
    opti.set_initial(X, np.asarray(init["X"]).T)
    opti.set_initial(U, np.asarray(init["U"]).T)
    opti.set_initial(T, np.asarray(init["T"]))
    opti.solver(
        "ipopt",
        {"print_time": False},
        {"print_level": print_level, "max_iter": 3000, "tol": 1e-8, "sb": "yes"},
    )
    t1 = time.perf_counter()
    try:
        sol = opti.solve()
        status = "solved"
    except RuntimeError:
        sol = opti.debug
        status = "failed"
    t2 = time.perf_counter()
    Tv = np.atleast_1d(np.asarray(sol.value(T), dtype=float))
    return {
        "duration_s": float(Tv.sum()),
        "setup_s": t1 - t0,
        "solve_s": t2 - t1,
        "status": status,
        "X": np.asarray(sol.value(X)).T,
        "U": np.asarray(sol.value(U)).T,
        "T": Tv,
    }
