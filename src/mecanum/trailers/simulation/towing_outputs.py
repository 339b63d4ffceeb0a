"""The outputs of a towing run: at every output row q̇ from the row's chart, λ and q̈ from the
KKT system, the hitch force, energies, and the run's accuracy checks.

Both solutions of the equations are evaluated at every row — the reduced form the run
integrated (T-D8) and the KKT system (T-D6) — and their difference is reported; the wheel
constraints are checked over every row of A, dependent ones included, and the power
balance T(t) − T(0) = W − D (T-D11) (``docs/theory/trailers.md``).
"""

from __future__ import annotations

import numpy as np

from mecanum.errors import SimulationError
from mecanum.integrate import CONSTRAINT_DRIFT_LIMIT, check_constraint_drift
from mecanum.trailers.simulation.results import TowingRun

__all__ = ["CONSTRAINT_DRIFT_LIMIT", "collect"]


def collect(model, drive, t, segments, info) -> TowingRun:
    """The :class:`TowingRun` of a run's segments ``[(t_rows, y_rows, chart)]``.

    Outputs at every row: q̇ from the row's chart, λ from the KKT system, checks.

    Raises
    ------
    SimulationError
        ``kind="non-finite"`` for a non-finite state or multiplier; ``kind="drift"`` if
        the wheel constraints drift beyond :data:`CONSTRAINT_DRIFT_LIMIT`.
    """
    n, km = model.n_coordinates, model.kinematics
    rows_t = np.concatenate([s[0] for s in segments])
    if rows_t.size != t.size or not np.allclose(rows_t, t, rtol=0, atol=1e-9 * max(1.0, t[-1])):
        raise SimulationError(f"internal: {rows_t.size} output rows for {t.size} times")
    N, n_robot = t.size, model.n_robot
    q = np.empty((N, n))
    qd = np.empty((N, n))
    tau = np.empty((N, n_robot))
    lam = np.empty((N, len(model.rows)))
    hitch = np.empty((N, 2))
    ke = np.empty(N)
    residual = np.zeros(N)
    terms = np.zeros(N)  # max_i Σ_j |A_ij q̇_j|: the size of what cancels in A q̇ = 0
    z_diff = np.zeros((N, n))  # q̈ in the scaled units of (T-D6), m/s²
    z_acc = np.zeros((N, n))
    energy = np.empty((N, 2))
    wrench = np.empty((N, 3)) if drive.kind == "trajectory" else None
    k = 0
    for t_seg, y_seg, K in segments:
        for tt, yy in zip(t_seg, y_seg, strict=True):
            qq, qdd_q, nu_dot, Q, ev, S, w = drive.evaluate(float(tt), yy, K)
            qdd_red = S @ nu_dot + model.speeds.basis_rate(ev, K)
            qdd, lk = model.kkt(ev, Q)
            z_diff[k] = (qdd - qdd_red) / model.column_scale
            z_acc[k] = qdd / model.column_scale
            q[k], qd[k], lam[k] = qq, qdd_q, lk
            tau[k] = Q[model.robot_wheel_columns]
            hitch[k] = model.hitch(ev, qdd, lk)
            ke[k] = 0.5 * qdd_q @ ev.M @ qdd_q
            A = km.constraint_matrix(qq)
            residual[k] = np.max(np.abs(A @ qdd_q))
            terms[k] = np.max(np.abs(A) @ np.abs(qdd_q))
            energy[k] = yy[-2:]
            if wrench is not None:
                wrench[k] = w
            k += 1
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(lam))):
        row = int(np.argmax(~np.all(np.isfinite(lam), axis=1)))
        raise SimulationError(
            f"non-finite state at t = {t[row]:.9g} s", t=t[row], state=q[row], kind="non-finite"
        )
    check_constraint_drift(residual, terms, t, q, CONSTRAINT_DRIFT_LIMIT)
    work, dissipated = energy[:, 0], energy[:, 1]
    d_ke = ke - ke[0]
    # The energy scale includes T itself: a run at constant speed (ΔT = W = 0) is not
    # measured against round-off.
    denom = max(np.max(np.abs(d_ke)), np.max(np.abs(work)), np.max(dissipated), np.max(ke), 1e-300)
    checks = {
        "power_balance_error": float(np.max(np.abs(d_ke - work + dissipated)) / denom),
        "constraint_residual_m_s": float(np.max(residual)),
        "kkt_reduced_difference": float(
            np.max(np.abs(z_diff)) / max(np.max(np.abs(z_acc)), 1e-300)
        ),
        "kkt_reduced_difference_m_s2": float(np.max(np.abs(z_diff))),
    }
    # λ per wheel along its constrained direction; a conventional axle's one side force.
    labels = model.row_labels
    traction = np.zeros((N, n_robot + 2))
    side = None
    for r, label in enumerate(labels):
        wheel = int(label.split()[1]) - 1
        if label.endswith("no side slip"):
            side = lam[:, r].copy()
        else:
            traction[:, wheel] = lam[:, r]
    volts = amps = None
    rates = qd[:, model.robot_wheel_columns]
    if drive.kind == "voltage":
        volts = np.array([[float(f(tt)) for f in drive.funcs] for tt in t])
        amps = np.stack(
            [m.current(volts[:, i], rates[:, i]) for i, m in enumerate(drive.motors)], axis=1
        )
    tc = model.trailer_wheel_columns
    _, beta, theta = km.angles(q)
    return TowingRun(
        t=t,
        coordinates=model.coordinates,
        q=q,
        qd=qd,
        pose=q[:, :3].copy(),
        velocity_world=qd[:, :3].copy(),
        beta=beta.copy(),
        theta=theta.copy(),
        beta_rate=qd[:, km.beta_index].copy(),
        theta_rate=qd[:, km.theta_index].copy(),
        trailer_centre=km.trailer_centre(q),
        wheel_angles=q[:, km.n_configuration :].copy(),
        wheel_rates=qd[:, km.n_configuration :].copy(),
        torques=tau,
        bearing_torques=-drive.friction * qd[:, tc],
        voltages=volts,
        currents=amps,
        traction=traction,
        side_force=side,
        hitch_force=hitch,
        source_wrench=wrench,
        kinetic_energy=ke,
        input_work=work,
        dissipated_energy=dissipated,
        robot=model.robot,
        trailer=model.trailer,
        drive=drive.kind,
        solver=info,
        checks=checks,
    )
