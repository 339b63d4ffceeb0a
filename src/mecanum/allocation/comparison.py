"""Other allocations that meet the same dynamics, side by side, (A17).

:func:`compare_allocations` computes the minimum-norm allocation and the splits a user
might apply instead (proportional, min-voltage, min-max, idle wheel, preload), each with
its costs over the trajectory (:class:`AllocationSummary`, :class:`AllocationComparison`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mecanum.allocation.energy import _cumulative, _energetics
from mecanum.allocation.model import AllocationModel
from mecanum.allocation.qp import _least_violation
from mecanum.geometry import RobotSpec
from mecanum.trajectory import Trajectory

__all__ = ["AllocationComparison", "AllocationSummary", "compare_allocations"]


@dataclass(frozen=True, slots=True, eq=False)
class AllocationSummary:
    """One allocation of a comparison, with its costs over the trajectory.

    Attributes
    ----------
    name, description : str
    torques : ndarray, shape (N, n)
        τ [N·m]; every row meets J_Bᵀ τ = b.
    torque_cost : float
        Σ ∫ τ² dt [N²·m²·s].
    copper_energy, electrical_energy : float or None
        ∫ Σ R_a I² dt and ∫ Σ U I dt [J], with motors.
    input_work : float
        ∫ τ·φ̇ dt [J]: the same for every allocation (it is ∫ bᵀν dt).
    peak_torque : float
        max |τ_i| [N·m].
    peak_current : float or None
        max |I_i| [A].
    dynamics_residual : float
        max ‖J_Bᵀ τ − b‖ / max ‖b‖.
    """

    name: str
    description: str
    torques: np.ndarray
    torque_cost: float
    copper_energy: float | None
    electrical_energy: float | None
    input_work: float
    peak_torque: float
    peak_current: float | None
    dynamics_residual: float


@dataclass(frozen=True, slots=True, eq=False)
class AllocationComparison:
    """Allocations side by side; ``rows[0]`` is the minimum-norm one.

    Attributes
    ----------
    rows : tuple of AllocationSummary
    t : ndarray, shape (N,)
    """

    rows: tuple[AllocationSummary, ...]
    t: np.ndarray

    def __getitem__(self, name: str) -> AllocationSummary:
        for r in self.rows:
            if r.name == name:
                return r
        raise KeyError(f"no allocation {name!r}; have {', '.join(r.name for r in self.rows)}")

    def table(self) -> str:
        """A plain-text table: one allocation per line, costs relative to the minimum-norm."""
        base = self.rows[0]

        def rel(v, b):
            return "—" if v is None else f"{v:.5g} ({v / b:.3f}×)" if b else f"{v:.5g}"

        head = (
            f"{'allocation':<14} {'Σ∫τ² dt [N²m²s]':>24} {'copper loss [J]':>24} "
            f"{'electrical [J]':>24} {'peak |τ| [N·m]':>16}"
        )
        lines = [head]
        for r in self.rows:
            lines.append(
                f"{r.name:<14} {rel(r.torque_cost, base.torque_cost):>24} "
                f"{rel(r.copper_energy, base.copper_energy):>24} "
                f"{rel(r.electrical_energy, base.electrical_energy):>24} "
                f"{r.peak_torque:>16.5g}"
            )
        return "\n".join(lines)

    def describe(self) -> str:
        """The table with a line per allocation saying what it is."""
        return self.table() + "\n" + "\n".join(f"  {r.name}: {r.description}" for r in self.rows)


def compare_allocations(
    robot: RobotSpec, trajectory: Trajectory, t, *, preload: float | None = None
) -> AllocationComparison:
    """Allocations a user might apply, all meeting the same dynamics, side by side, (A17).

    Rows, in order:

    ``min-norm``
        min Σ τ² (A4), the thesis' choice.
    ``proportional``
        Competition-code style (WPILib ``MecanumDrive``, Road Runner): the wheel commands
        are the inverse kinematics of a body command u, τ = J_B u, with u chosen so that the
        dynamics are met (J_Bᵀ J_B u = b). Any such τ lies in range(J_B) ⟂ null(J_Bᵀ), so
        it *is* the minimum-norm allocation: computed separately to show it.
    ``min-voltage``
        min Σ U² (A6), with motors; equal to min-norm for identical motors (S9).
    ``min-max``
        Equal peak effort: min max_i |τ_i| at each sample (a linear programme).
    ``idle-wheel``
        The last n − 3 wheels unpowered (τ = 0), the rest carry the load: the thesis'
        elimination with M4 = 0. Omitted when those wheels cannot be idle.
    ``preload``
        min-norm plus a constant internal "fighting" torque along the compatibility vector
        w (``KinematicModel.compatibility``, (K8)): τ = τ_min + z w. The wheels push
        against each other; the motion is unchanged.

    Parameters
    ----------
    robot : RobotSpec
    trajectory : Trajectory
    t : array_like, shape (N,)
    preload : float, optional
        z [N·m] of the ``preload`` row (along unit w); default half the peak min-norm torque.

    Returns
    -------
    AllocationComparison

    Notes
    -----
    Every allocation differs from the minimum-norm one by a step along null(J_Bᵀ), which is
    orthogonal to τ_min, so Σ τ² = Σ τ_min² + ‖z‖² ≥ Σ τ_min² at every sample; for identical
    motors the copper loss and the electrical power differ by (R_a/(η N k_t)²) ‖z‖² (S8).

    Examples
    --------
    >>> import numpy as np
    >>> from mecanum.geometry import preset
    >>> from mecanum.trajectory import thesis_lissajous
    >>> cmp = compare_allocations(preset("thesis"), thesis_lissajous(), np.linspace(0, 6.3, 101))
    >>> [r.name for r in cmp.rows]
    ['min-norm', 'proportional', 'min-voltage', 'min-max', 'idle-wheel', 'preload']
    >>> all(r.torque_cost >= cmp.rows[0].torque_cost * (1 - 1e-12) for r in cmp.rows)
    True
    """
    model = AllocationModel(robot)
    inv = model.inverse_dynamics(trajectory, t)
    times, b, rates, tau0 = inv.t, inv.generalized_forces, inv.wheel_rates, inv.torques
    J = model.dynamics.kinematics.jacobian
    n = model.n_wheels
    Z = model.null_basis
    m = Z.shape[1]
    rows: list[tuple[str, str, np.ndarray]] = [
        ("min-norm", "min Σ τ² (A4), τ = J_B (J_Bᵀ J_B)⁻¹ b", tau0)
    ]
    u = np.linalg.solve(J.T @ J, b.T).T
    rows.append(
        (
            "proportional",
            "inverse kinematics of a body command, τ = J_B u with "
            "J_Bᵀ J_B u = b (WPILib-style); equals min-norm",
            u @ J.T,
        )
    )
    if model.motors is not None:
        vmodel = AllocationModel(robot, objective="voltage")
        rows.append(
            (
                "min-voltage",
                "min Σ U² (A6)",
                vmodel.solve(b, rates, inv.wheel_accelerations).torques,
            )
        )
    if m:
        # min t s.t. −t ≤ τ0 + Z z ≤ t, the least-violation LP of (A13) with zero bounds.
        G = np.concatenate([-Z, Z], axis=0)
        H = np.concatenate([tau0, -tau0], axis=1)
        _, zs = _least_violation(G, H)
        rows.append(("min-max", "equal peak effort: min max_i |τ_i| per sample", tau0 + zs @ Z.T))
        idle = list(range(n - m, n))
        Zi = Z[idle]
        if np.linalg.cond(Zi) < 1e10:
            z = np.linalg.solve(Zi, -tau0[:, idle].T).T
            names = ", ".join(str(i + 1) for i in idle)
            rows.append(
                (
                    "idle-wheel",
                    f"wheel(s) {names} unpowered, the others carry the load",
                    tau0 + z @ Z.T,
                )
            )
        w = model.dynamics.kinematics.compatibility[0]
        w = w / np.linalg.norm(w)
        z0 = 0.5 * float(np.max(np.abs(tau0))) if preload is None else float(preload)
        rows.append(
            (
                "preload",
                f"min-norm plus an internal torque {z0:.4g} N·m along the compatibility vector w",
                tau0 + z0 * w,
            )
        )
    b_scale = max(float(np.max(np.abs(b))), 1e-300)
    out = []
    for name, desc, tau in rows:
        _, amps, _, _, e_el, e_cu, _, work = _energetics(model, times, tau, rates)
        out.append(
            AllocationSummary(
                name=name,
                description=desc,
                torques=tau,
                torque_cost=float(_cumulative(np.sum(tau**2, axis=1), times)[-1]),
                copper_energy=None if e_cu is None else float(e_cu[-1]),
                electrical_energy=None if e_el is None else float(e_el[-1]),
                input_work=float(work[-1]),
                peak_torque=float(np.max(np.abs(tau))),
                peak_current=None if amps is None else float(np.max(np.abs(amps))),
                dynamics_residual=float(np.max(np.abs(tau @ J - b)) / b_scale),
            )
        )
    return AllocationComparison(rows=tuple(out), t=times)
