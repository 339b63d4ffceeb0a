"""The best inputs of the thesis' form for the line x = y: least squares and initial tangent."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar

from mecanum.errors import DomainError, SingularConfigurationError
from mecanum.geometry import RobotSpec
from mecanum.kinematics import KinematicModel
from mecanum.studies.roller_angle.closed_forms import (
    _FIT_GRID,
    DEFAULT_DELTAS_DEG,
    KNOWN,
    TABLE_T_END,
    _check_deltas,
    _readonly,
    line_error_integral,
    ramp_pose,
    study_robot,
)

__all__ = ["LineFitResult", "fit_line_inputs"]


@dataclass(frozen=True, slots=True)
class LineFitResult:
    """Inputs (a2, a3) with a2 + a3 = 1 that keep the robot near the line x = y.

    Arrays have shape (m,), one entry per roller angle.

    Attributes
    ----------
    delta_deg : ndarray
        Roller angle [deg].
    a2, a3 : ndarray
        Least-squares inputs: minimise ∫₀^T (x − y)² dt with a2 + a3 = 1, a2 ∈ [0, 1]
        [rad/s²].
    rms : ndarray
        RMS of x − y over [0, T] with the least-squares inputs [m].
    a2_tangent, a3_tangent : ndarray
        Initial-tangent inputs: the start of the motion points along x = y
        (a2/a3 = tan δ for the symmetric robot), a2 + a3 = 1 [rad/s²].
    rms_tangent : ndarray
        RMS of x − y with the initial-tangent inputs [m].
    x_end, y_end : ndarray
        Position at T with the least-squares inputs [m].
    at_bound : ndarray of bool
        The least-squares a2 lies on a bound of [0, 1] (a2 = 1 for the steep rollers
        of the thesis robot, δ ≥ 75°): the unconstrained optimum would need a3 < 0.
    t_end : float
        T [s].
    """

    delta_deg: np.ndarray
    a2: np.ndarray
    a3: np.ndarray
    rms: np.ndarray
    a2_tangent: np.ndarray
    a3_tangent: np.ndarray
    rms_tangent: np.ndarray
    x_end: np.ndarray
    y_end: np.ndarray
    at_bound: np.ndarray
    t_end: float

    def columns(self) -> dict[str, np.ndarray]:
        """CSV columns with unit-suffixed headers, one row per roller angle."""
        return {
            "delta_deg": self.delta_deg,
            "lsq_a2_rad_s2": self.a2,
            "lsq_a3_rad_s2": self.a3,
            "lsq_rms_x_minus_y_m": self.rms,
            "lsq_x_end_m": self.x_end,
            "lsq_y_end_m": self.y_end,
            "tangent_a2_rad_s2": self.a2_tangent,
            "tangent_a3_rad_s2": self.a3_tangent,
            "tangent_rms_x_minus_y_m": self.rms_tangent,
            "lsq_at_bound": self.at_bound,
        }


def _tangent_inputs(robot: RobotSpec) -> tuple[float, float]:
    """(a2, a3), a2 + a3 = 1, whose initial velocity points along x = y (A = B)."""
    P = KinematicModel.of(robot).solver(KNOWN)
    g2, g3 = P[0, 1] - P[1, 1], P[0, 2] - P[1, 2]  # A − B = g2 a2 + g3 a3
    if abs(g3 - g2) < 1e-12 * max(abs(g2), abs(g3), 1e-300):
        raise SingularConfigurationError(
            f"{robot.name}: no input with a2 + a3 = 1 starts along the line x = y"
        )
    a2 = float(g3 / (g3 - g2))
    return a2, 1.0 - a2


def fit_line_inputs(
    deltas_deg: Sequence[float] = DEFAULT_DELTAS_DEG,
    *,
    robot_base: RobotSpec | None = None,
    t_end: float = TABLE_T_END,
) -> LineFitResult:
    """Best inputs with a2 + a3 = 1 for the line x = y, and the initial-tangent inputs.

    Per δ, a2 ∈ [0, 1] minimises ∫₀^T (x − y)² dt (a3 = 1 − a2) on the closed-form
    motion (:func:`ramp_pose`, :func:`line_error_integral`): a 201-point grid brackets
    the minimum, then ``scipy.optimize.minimize_scalar`` (bounded) refines it. The
    initial-tangent choice makes the initial direction of travel 45° (A = B in (R1):
    a2/a3 = tan δ for the symmetric robot).

    Parameters
    ----------
    deltas_deg : sequence of float
        Roller angles [deg], each in (0, 90).
    robot_base : RobotSpec, optional
        Geometry to use instead of the thesis robot.
    t_end : float
        T [s], default 10.

    Returns
    -------
    LineFitResult

    Examples
    --------
    >>> fit = fit_line_inputs([45.0])
    >>> fit.a2.round(6), (fit.rms * 1e3).round(9) + 0.0
    (array([0.5]), array([0.]))
    """
    deltas = _check_deltas(deltas_deg)
    if not (math.isfinite(t_end) and t_end > 0):
        raise DomainError(f"t_end must be > 0 s, got {t_end}")
    grid = np.linspace(0.0, 1.0, _FIT_GRID)
    h = grid[1] - grid[0]
    out: dict[str, list[float]] = {
        k: []
        for k in (
            "a2",
            "a3",
            "rms",
            "a2_tangent",
            "a3_tangent",
            "rms_tangent",
            "x_end",
            "y_end",
            "at_bound",
        )
    }
    for delta in deltas:
        robot = study_robot(delta, robot_base)

        def cost(a2, robot=robot):
            return line_error_integral(robot, a2, 1.0 - a2, t_end)

        costs = cost(grid)
        k = int(np.argmin(costs))
        lo, hi = max(0.0, grid[k] - h), min(1.0, grid[k] + h)
        best = minimize_scalar(cost, bounds=(lo, hi), method="bounded", options={"xatol": 1e-12})
        a2 = float(best.x) if best.fun <= costs[k] else float(grid[k])
        a2t, a3t = _tangent_inputs(robot)
        end = ramp_pose(robot, a2, 1.0 - a2, t_end)
        values = {
            "a2": a2,
            "a3": 1.0 - a2,
            "rms": math.sqrt(cost(a2) / t_end),
            "a2_tangent": a2t,
            "a3_tangent": a3t,
            "rms_tangent": math.sqrt(line_error_integral(robot, a2t, a3t, t_end) / t_end),
            "x_end": float(end[0]),
            "y_end": float(end[1]),
            "at_bound": a2 <= 1e-9 or a2 >= 1.0 - 1e-9,
        }
        for key, v in values.items():
            out[key].append(v)
    arrays = {k: _readonly(np.array(v)) for k, v in out.items()}
    return LineFitResult(delta_deg=_readonly(np.array(deltas)), t_end=float(t_end), **arrays)
