"""The kinematic examples of thesis §2.2 (Figs 2.4–2.8), run and checked against closed forms.

Fig 2.4 and 2.5 drive the forward model with three wheel rates (:func:`forward_ramp`,
:func:`forward_sine`); Figs 2.6–2.8 take the wheel rates of a trajectory from the inverse
model and drive the forward model with them back round the trajectory
(:func:`inverse_round_trip`). The trajectories of Figs 2.6–2.8 are not stated by the thesis:
:data:`DIAGONAL_SPEED`, :data:`CIRCLE_RADIUS` and :data:`CIRCLE_PERIOD` are our choices.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from mecanum.expressions import parse_expression
from mecanum.geometry import RobotSpec
from mecanum.kinematics import KinematicModel
from mecanum.simulate import KinematicRun, inverse_trajectory, simulate_forward
from mecanum.studies.thesis import DEMO_T_END
from mecanum.studies.thesis.checks import relative_difference, row_at

__all__ = [
    "CIRCLE_PERIOD",
    "CIRCLE_RADIUS",
    "DIAGONAL_SPEED",
    "FIG_2_4_CHECK_TIMES",
    "ForwardRampResult",
    "ForwardSineResult",
    "RoundTripResult",
    "forward_ramp",
    "forward_sine",
    "inverse_round_trip",
]

#: Speed of each coordinate on the Fig 2.6 diagonal, dx/dt = dy/dt [m/s] (our choice).
DIAGONAL_SPEED = 0.02
#: Circle of Fig 2.7 (our choice): radius [m], one revolution in the span of the figure [s].
CIRCLE_RADIUS, CIRCLE_PERIOD = 0.1, 10.0
#: Times at which Fig 2.4 is compared with x = y = R t²/4 [s].
FIG_2_4_CHECK_TIMES = (1.0, 2.0, 5.0, 10.0)


def _expr_rates(texts: Sequence[str]) -> list:
    return [parse_expression(t, name=f"phidot{i + 1}") for i, t in enumerate(texts)]


# -- forward kinematics: Figs 2.4, 2.5 ----------------------------------------------------


@dataclass(frozen=True, slots=True, eq=False)
class ForwardRampResult:
    """Fig 2.4: φ̇1 = 0, φ̇2 = φ̇3 = t against x = y = R t²/4.

    Attributes
    ----------
    run : KinematicRun
        Wheels 1–3 given, 0–:data:`DEMO_T_END` s.
    rows : tuple of (t, x, y, R t²/4, rel. error x, rel. error y)
        The run at :data:`FIG_2_4_CHECK_TIMES` [s, m, m, m, 1, 1].
    worst : float
        The largest relative error of x and y at those times.
    x_end, x_end_closed_form, x_end_error : float
        x(10 s) [m], R·100/4 [m] and their relative difference.
    max_abs_psi, max_abs_phi4 : float
        max |ψ| [rad] and max |φ4| [rad] over the run (both zero in closed form).
    """

    run: KinematicRun
    rows: tuple[tuple[float, float, float, float, float, float], ...]
    worst: float
    x_end: float
    x_end_closed_form: float
    x_end_error: float
    max_abs_psi: float
    max_abs_phi4: float


def forward_ramp(robot: RobotSpec, dt: float) -> ForwardRampResult:
    """Fig 2.4 on ``robot``, sampled every ``dt`` [s], and its closed form."""
    R = robot.wheels[0].radius
    run = simulate_forward(
        robot, _expr_rates(["0", "t", "t"]), known=(0, 1, 2), t_end=DEMO_T_END, dt=dt
    )
    rows, worst = [], 0.0
    for tc in FIG_2_4_CHECK_TIMES:
        i = row_at(run, tc)
        x, y = run.pose[i, :2]
        exact = R * run.t[i] ** 2 / 4
        ex, ey = relative_difference(x, exact), relative_difference(y, exact)
        worst = max(worst, ex, ey)
        rows.append((tc, x, y, exact, ex, ey))
    x10 = run.pose[-1, 0]
    return ForwardRampResult(
        run=run,
        rows=tuple(rows),
        worst=worst,
        x_end=x10,
        x_end_closed_form=R * 100 / 4,
        x_end_error=relative_difference(x10, R * 25),
        max_abs_psi=np.abs(run.pose[:, 2]).max(),
        max_abs_phi4=np.abs(run.wheel_angles[:, 3]).max(),
    )


@dataclass(frozen=True, slots=True, eq=False)
class ForwardSineResult:
    """Fig 2.5: φ̇1 = 0, φ̇2 = sin t, φ̇3 = cos t against ψ(t) in closed form.

    Attributes
    ----------
    run : KinematicRun
    psi_closed_form : ndarray, shape (N,)
        ψ = R(1 − cos t − sin t)/(2(l + d)) [rad].
    psi_error : float
        max |ψ − closed form| [rad].
    max_abs_psi : float
        max |ψ| of the closed form [rad].
    phi4_error : float
        max |φ4 − (1 − cos t − sin t)| [rad].
    x_range, y_range : tuple of 2 floats
        The extent of the path [m].
    """

    run: KinematicRun
    psi_closed_form: np.ndarray
    psi_error: float
    max_abs_psi: float
    phi4_error: float
    x_range: tuple[float, float]
    y_range: tuple[float, float]


def forward_sine(robot: RobotSpec, dt: float) -> ForwardSineResult:
    """Fig 2.5 on ``robot``, sampled every ``dt`` [s], and its closed form."""
    w = robot.wheels[0]
    R, lever = w.radius, abs(w.x) + abs(w.y)  # l + d
    run = simulate_forward(
        robot, _expr_rates(["0", "sin(t)", "cos(t)"]), known=(0, 1, 2), t_end=DEMO_T_END, dt=dt
    )
    t = run.t
    psi_exact = R * (1 - np.cos(t) - np.sin(t)) / (2 * lever)
    err_psi = np.abs(run.pose[:, 2] - psi_exact).max()
    phi4_exact = 1 - np.cos(t) - np.sin(t)  # φ̇4 = φ̇1 + φ̇2 − φ̇3 integrated
    err_phi4 = np.abs(run.wheel_angles[:, 3] - phi4_exact).max()
    xy = run.pose[:, :2]
    return ForwardSineResult(
        run=run,
        psi_closed_form=psi_exact,
        psi_error=err_psi,
        max_abs_psi=np.abs(psi_exact).max(),
        phi4_error=err_phi4,
        x_range=(xy[:, 0].min(), xy[:, 0].max()),
        y_range=(xy[:, 1].min(), xy[:, 1].max()),
    )


# -- inverse kinematics: Figs 2.6–2.8 ------------------------------------------------------


class _TrajectoryRates:
    """Wheel rates φ̇(t) that make G follow a trajectory, as rate functions of t.

    Used to drive the forward model with the inverse solution (the round trip). One
    evaluation serves all wheels at the same t.
    """

    def __init__(self, robot: RobotSpec, trajectory) -> None:
        self._model = KinematicModel.of(robot)
        self._traj = trajectory
        self._last: tuple[float, np.ndarray] | None = None

    def _rates(self, t):
        if np.ndim(t) == 0:
            tf = float(t)
            if self._last is not None and self._last[0] == tf:
                return self._last[1]
            r = self._model.inverse_world(self._traj.velocity(tf), self._traj.pose(tf)[2])
            self._last = (tf, r)
            return r
        t = np.asarray(t, dtype=float)
        return self._model.inverse_world(self._traj.velocity(t), self._traj.pose(t)[..., 2])

    def wheel(self, i: int) -> Callable:
        return lambda t: self._rates(t)[..., i]


@dataclass(frozen=True, slots=True, eq=False)
class RoundTripResult:
    """Inverse kinematics of a trajectory with ψ ≡ 0, and the forward model driven back round.

    Attributes
    ----------
    run : KinematicRun
        The inverse run (:func:`mecanum.simulate.inverse_trajectory`).
    trajectory : Trajectory
    phi_error, phi_scale : float
        max |φ − J_B·Δp| [rad] (the closed form of ψ ≡ 0) and max |J_B·Δp| [rad].
    position_error, heading_error : float
        How far the forward model, driven by wheels 1–3 at these rates, strays from the
        trajectory [m], [rad].
    phidot4_error : float
        max |φ̇4 of the forward run − φ̇4 of the inverse run| [rad/s].
    peak_rates : ndarray, shape (n,)
        max |φ̇_i| of the inverse run [rad/s].
    """

    run: KinematicRun
    trajectory: object
    phi_error: float
    phi_scale: float
    position_error: float
    heading_error: float
    phidot4_error: float
    peak_rates: np.ndarray


def inverse_round_trip(robot: RobotSpec, trajectory, dt: float) -> RoundTripResult:
    """The inverse run of ``trajectory`` (ψ ≡ 0) on ``robot`` and its round trip."""
    run = inverse_trajectory(robot, trajectory, t_end=DEMO_T_END, dt=dt)
    J = KinematicModel.of(robot).jacobian
    # With ψ ≡ 0 the rates are J_B·(ẋ, ẏ, 0) with constant J_B, so φ_i(t) = J_B,i·Δp(t).
    dp = run.pose - run.pose[0]
    phi_exact = dp @ J.T
    err_phi = np.abs(run.wheel_angles - phi_exact).max()
    scale_phi = max(np.abs(phi_exact).max(), 1e-300)
    rates = _TrajectoryRates(robot, trajectory)
    back = simulate_forward(
        robot,
        [rates.wheel(i) for i in range(3)],
        known=(0, 1, 2),
        t_end=DEMO_T_END,
        dt=dt,
        initial_pose=run.pose[0],
    )
    return RoundTripResult(
        run=run,
        trajectory=trajectory,
        phi_error=err_phi,
        phi_scale=scale_phi,
        position_error=np.hypot(*(back.pose[:, :2] - run.pose[:, :2]).T).max(),
        heading_error=np.abs(back.pose[:, 2] - run.pose[:, 2]).max(),
        phidot4_error=np.abs(back.wheel_rates[:, 3] - run.wheel_rates[:, 3]).max(),
        peak_rates=np.abs(run.wheel_rates).max(axis=0),
    )
