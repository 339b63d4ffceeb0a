"""The study Table 2.1 was after: the wheel rates each roller angle needs for a trajectory."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.integrate import simpson

from mecanum.geometry import RobotSpec
from mecanum.simulate import KinematicRun, inverse_trajectory
from mecanum.studies.roller_angle.closed_forms import (
    DEFAULT_DELTAS_DEG,
    TABLE_T_END,
    _check_deltas,
    _readonly,
    study_robot,
)
from mecanum.trajectory import ExpressionTrajectory

__all__ = ["RequiredRatesResult", "default_trajectory", "required_rates"]


def default_trajectory():
    """x = y = 0.00125 t² m, ψ = 0: the 45° row's motion (x(10) = 0.125 m).

    At δ = 45° this is exactly φ̇1 = φ̇4 = 0, φ̇2 = φ̇3 = 0.5 t, the Table 2.1 inputs.

    Examples
    --------
    >>> default_trajectory().pose([10.0]).round(12) + 0.0
    array([[0.125, 0.125, 0.   ]])
    """
    return ExpressionTrajectory("0.00125*t**2", "0.00125*t**2", "0")


@dataclass(frozen=True, slots=True)
class RequiredRatesResult:
    """Wheel rates each roller angle needs to follow one trajectory exactly.

    Attributes
    ----------
    delta_deg : ndarray, shape (m,)
        Roller angle [deg].
    peak : ndarray, shape (m, n)
        max_t |φ̇_i| per wheel [rad/s].
    rms : ndarray, shape (m, n)
        sqrt(1/T ∫ φ̇_i² dt) per wheel [rad/s].
    peak_overall : ndarray, shape (m,)
        max over wheels of ``peak`` [rad/s].
    rms_overall : ndarray, shape (m,)
        sqrt(1/(nT) ∫ Σ φ̇_i² dt) [rad/s].
    travel : ndarray, shape (m,)
        Total wheel travel ∫ Σ |φ̇_i| dt [rad].
    runs : tuple of KinematicRun
        The inverse-kinematics runs, one per δ.
    trajectory : str
        Description of the trajectory.

    Notes
    -----
    Integrals by Simpson's rule on the output samples (exact for rates polynomial up
    to degree 3 on a uniform grid).
    """

    delta_deg: np.ndarray
    peak: np.ndarray
    rms: np.ndarray
    peak_overall: np.ndarray
    rms_overall: np.ndarray
    travel: np.ndarray
    runs: tuple[KinematicRun, ...]
    trajectory: str

    def columns(self) -> dict[str, np.ndarray]:
        """CSV columns with unit-suffixed headers, one row per roller angle."""
        cols = {"delta_deg": self.delta_deg}
        for i in range(self.peak.shape[1]):
            cols[f"peak_phidot{i + 1}_rad_s"] = self.peak[:, i]
        cols["peak_phidot_rad_s"] = self.peak_overall
        for i in range(self.rms.shape[1]):
            cols[f"rms_phidot{i + 1}_rad_s"] = self.rms[:, i]
        cols["rms_phidot_rad_s"] = self.rms_overall
        cols["wheel_travel_rad"] = self.travel
        return cols


def _describe(trajectory) -> str:
    text = getattr(trajectory, "description", None)
    if isinstance(text, str) and text:
        return text
    if type(trajectory).__str__ is not object.__str__:
        return str(trajectory)
    return type(trajectory).__name__


def required_rates(
    deltas_deg: Sequence[float] = DEFAULT_DELTAS_DEG,
    *,
    robot_base: RobotSpec | None = None,
    trajectory=None,
    t_end: float = TABLE_T_END,
    dt: float = 0.01,
) -> RequiredRatesResult:
    """Wheel rates each roller angle needs to follow ``trajectory`` (inverse kinematics).

    Parameters
    ----------
    deltas_deg : sequence of float
        Roller angles [deg], each in (0, 90); rollers (δ, −δ, −δ, δ).
    robot_base : RobotSpec, optional
        Geometry to use instead of the thesis robot.
    trajectory : Trajectory, optional
        Anything with world-frame ``pose(t)`` and ``velocity(t)`` (…, 3); default
        :func:`default_trajectory` (x = y = 0.00125 t² m).
    t_end, dt : float
        Duration from t = 0 and output interval [s].

    Returns
    -------
    RequiredRatesResult

    Notes
    -----
    For x = y with ψ = 0 and speed v(t), (K4) gives φ̇1 = φ̇4 = v(1 − cot δ)/R and
    φ̇2 = φ̇3 = v(1 + cot δ)/R: peak rates fall as δ grows, the RMS rate is ∝ 1/sin δ,
    and the wheel travel is least (and constant) for δ ≥ 45°.

    Examples
    --------
    >>> res = required_rates([45.0], dt=0.5)
    >>> res.peak.round(9) + 0.0                 # φ̇2 = φ̇3 = 0.5 t, φ̇1 = φ̇4 = 0
    array([[0., 5., 5., 0.]])
    >>> float(res.travel[0].round(9))           # 2 ∫₀¹⁰ 0.5 t dt
    50.0
    """
    deltas = _check_deltas(deltas_deg)
    traj = default_trajectory() if trajectory is None else trajectory
    peak, rms, travel, runs = [], [], [], []
    for delta in deltas:
        run = inverse_trajectory(study_robot(delta, robot_base), traj, t_end=t_end, dt=dt)
        runs.append(run)
        t, r = run.t, run.wheel_rates
        span = t[-1] - t[0]
        peak.append(np.abs(r).max(axis=0))
        rms.append(np.sqrt(np.maximum(simpson(r * r, x=t, axis=0), 0.0) / span))
        travel.append(float(simpson(np.abs(r).sum(axis=1), x=t)))
    peak_a, rms_a = np.array(peak), np.array(rms)
    return RequiredRatesResult(
        delta_deg=_readonly(np.array(deltas)),
        peak=_readonly(peak_a),
        rms=_readonly(rms_a),
        peak_overall=_readonly(peak_a.max(axis=1)),
        rms_overall=_readonly(np.sqrt(np.mean(rms_a**2, axis=1))),
        travel=_readonly(np.array(travel)),
        runs=tuple(runs),
        trajectory=_describe(traj),
    )
