"""Thesis Table 2.1 as printed, and the printed inputs replayed through the model (R2–R5)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.integrate import simpson

from mecanum.errors import DomainError
from mecanum.geometry import RobotSpec
from mecanum.kinematics import KinematicModel
from mecanum.simulate import KinematicRun, simulate_forward
from mecanum.studies.roller_angle.closed_forms import (
    KNOWN,
    TABLE_T_END,
    _readonly,
    ramp_pose,
    ramp_twist_coefficients,
    study_robot,
)

__all__ = ["PRINTED_TABLE_2_1", "PrintedRow", "ReplayResult", "replay_printed_rows"]


@dataclass(frozen=True, slots=True)
class PrintedRow:
    """One row of thesis Table 2.1, as printed (x converted from mm to m).

    Attributes
    ----------
    delta_deg : float
        Roller angle δ [deg]; the rollers are (δ, −δ, −δ, δ).
    a2, a3 : float
        Input slopes: φ̇2 = a2 t, φ̇3 = a3 t [rad/s²].
    x_end : float
        Printed x(10 s) = y(10 s) [m] (the thesis prints mm).
    """

    delta_deg: float
    a2: float
    a3: float
    x_end: float


#: Thesis Table 2.1, "Results of the test through the trajectory T: x − y = 0 for a final
#: time t = 10 s" (§2.3): roller angle, a2, a3 and x(10) = y(10), printed in mm.
PRINTED_TABLE_2_1: tuple[PrintedRow, ...] = (
    PrintedRow(10.0, 0.2, 1.05, 49.97e-3),
    PrintedRow(20.0, 0.285, 0.705, 71.1e-3),
    PrintedRow(30.0, 0.31, 0.488, 77.41e-3),
    PrintedRow(45.0, 0.5, 0.5, 124.73e-3),
    PrintedRow(50.0, 0.527, 0.473, 131.42e-3),
    PrintedRow(60.0, 0.559, 0.431, 139.31e-3),
    PrintedRow(70.0, 0.5783, 0.4227, 144.02e-3),
    PrintedRow(80.0, 0.5603, 0.4397, 139.43e-3),
)


class _Ramp:
    """φ̇(t) = slope·t [rad/s], for scalars and arrays alike."""

    __slots__ = ("slope",)

    def __init__(self, slope: float) -> None:
        self.slope = float(slope)

    def __call__(self, t):
        return self.slope * t


def _columns_of(obj, names: Sequence[str]) -> dict[str, np.ndarray]:
    return {name: np.asarray(getattr(obj, name), dtype=float) for name in names}


@dataclass(frozen=True, slots=True)
class ReplayResult:
    """The printed Table 2.1 inputs run through the model.

    Arrays have shape (m,), one entry per replayed row.

    Attributes
    ----------
    delta_deg, a2, a3 : ndarray
        The printed roller angle [deg] and input slopes [rad/s²].
    printed_x_end : ndarray
        Printed x(10) = y(10) [m].
    x_end, y_end, psi_end : ndarray
        Simulated pose at t = 10 s [m, m, rad].
    max_abs_x_minus_y : ndarray
        max over the output samples of |x − y| [m]: the distance from the wanted line.
    rms_x_minus_y : ndarray
        sqrt(1/T ∫₀^T (x − y)² dt) [m] (Simpson's rule on the samples).
    body_forward : ndarray
        ∫ vx dt at 10 s, the body-frame forward distance [m]; R a2 t²/4 for the
        symmetric robot, 250·a2 mm.
    printed_over_body_forward : ndarray
        printed_x_end / body_forward [1] (``ERRATA.md`` R3).
    phidot4_slope : ndarray
        φ̇4 / t of the model [rad/s²]; (a2 − a3) for the symmetric robot.
    phidot4_deviation : ndarray
        max over the run of |φ̇4 − phidot4_slope·t| [rad/s]: φ̇4 is a ramp.
    closed_form_deviation : ndarray
        max over the run of the distance between simulated and closed-form
        (:func:`ramp_pose`) positions [m].
    runs : tuple of KinematicRun
        The simulations (rows every ``dt``).
    """

    delta_deg: np.ndarray
    a2: np.ndarray
    a3: np.ndarray
    printed_x_end: np.ndarray
    x_end: np.ndarray
    y_end: np.ndarray
    psi_end: np.ndarray
    max_abs_x_minus_y: np.ndarray
    rms_x_minus_y: np.ndarray
    body_forward: np.ndarray
    printed_over_body_forward: np.ndarray
    phidot4_slope: np.ndarray
    phidot4_deviation: np.ndarray
    closed_form_deviation: np.ndarray
    runs: tuple[KinematicRun, ...]

    def columns(self) -> dict[str, np.ndarray]:
        """CSV columns with unit-suffixed headers, one row per replayed table row."""
        cols = _columns_of(self, ["delta_deg"])
        cols.update(
            {
                "a2_rad_s2": self.a2,
                "a3_rad_s2": self.a3,
                "printed_x_end_m": self.printed_x_end,
                "x_end_m": self.x_end,
                "y_end_m": self.y_end,
                "psi_end_rad": self.psi_end,
                "max_abs_x_minus_y_m": self.max_abs_x_minus_y,
                "rms_x_minus_y_m": self.rms_x_minus_y,
                "body_forward_m": self.body_forward,
                "printed_over_body_forward_1": self.printed_over_body_forward,
                "phidot4_slope_rad_s2": self.phidot4_slope,
            }
        )
        return cols


def replay_printed_rows(
    rows: Sequence[PrintedRow] = PRINTED_TABLE_2_1,
    *,
    robot_base: RobotSpec | None = None,
    dt: float = 0.01,
) -> ReplayResult:
    """Run the printed (δ, a2, a3) of Table 2.1 through the model, t ∈ [0, 10] s.

    Each row drives :func:`study_robot` (rollers (δ, −δ, −δ, δ)) with φ̇1 = 0,
    φ̇2 = a2 t, φ̇3 = a3 t on the known wheels 1, 2, 3 (:func:`simulate_forward`,
    adaptive DOP853), from the origin with ψ = 0.

    Parameters
    ----------
    rows : sequence of PrintedRow
        Default the whole printed table.
    robot_base : RobotSpec, optional
        Geometry to use instead of the thesis robot.
    dt : float
        Output interval [s].

    Returns
    -------
    ReplayResult

    Notes
    -----
    For the thesis robot the result is x(10)/y(10) = 56.91/36.85 mm at 10°, …,
    125.00/125.00 mm at 45°, …, −1.19/633.68 mm at 80° (``ERRATA.md`` R2), not the
    printed x = y.

    Examples
    --------
    >>> res = replay_printed_rows(PRINTED_TABLE_2_1[:1], dt=1.0)       # the 10° row
    >>> (res.x_end * 1e3).round(2), (res.y_end * 1e3).round(2)
    (array([56.91]), array([36.85]))
    """
    rows = tuple(rows)
    if not rows:
        raise DomainError("rows must contain at least one PrintedRow")
    names = [f.name for f in dataclasses.fields(ReplayResult) if f.name != "runs"]
    acc: dict[str, list[float]] = {name: [] for name in names}
    runs = []
    for row in rows:
        robot = study_robot(row.delta_deg, robot_base)
        run = simulate_forward(
            robot,
            [_Ramp(0.0), _Ramp(row.a2), _Ramp(row.a3)],
            known=KNOWN,
            t_end=TABLE_T_END,
            dt=dt,
        )
        runs.append(run)
        t = run.t
        x, y, psi = run.pose.T
        e = x - y
        A, _, _ = ramp_twist_coefficients(robot, row.a2, row.a3)
        body_fwd = float(A) * TABLE_T_END**2 / 2
        slope4 = float(
            KinematicModel.of(robot).jacobian[3] @ ramp_twist_coefficients(robot, row.a2, row.a3)
        )
        exact = ramp_pose(robot, row.a2, row.a3, t)
        values = {
            "delta_deg": row.delta_deg,
            "a2": row.a2,
            "a3": row.a3,
            "printed_x_end": row.x_end,
            "x_end": x[-1],
            "y_end": y[-1],
            "psi_end": psi[-1],
            "max_abs_x_minus_y": np.abs(e).max(),
            "rms_x_minus_y": math.sqrt(max(simpson(e * e, x=t), 0.0) / (t[-1] - t[0])),
            "body_forward": body_fwd,
            "printed_over_body_forward": row.x_end / body_fwd,
            "phidot4_slope": slope4,
            "phidot4_deviation": np.abs(run.wheel_rates[:, 3] - slope4 * t).max(),
            "closed_form_deviation": np.hypot(*(run.pose[:, :2] - exact[:, :2]).T).max(),
        }
        for name in names:
            acc[name].append(float(values[name]))
    arrays = {name: _readonly(np.array(v)) for name, v in acc.items()}
    return ReplayResult(**arrays, runs=tuple(runs))
