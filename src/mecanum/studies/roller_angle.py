"""The roller-angle study of thesis §2.3 (Table 2.1), replayed, explained and done right.

The thesis asks how the roller angle δ changes the wheel rates a robot needs to
follow a given path. Its test: the thesis robot (l = 0.1 m, d = 0.05 m,
R = 0.01 m) with rollers (δ, −δ, −δ, δ), the wanted path x − y = 0, and the inputs

    φ̇1 = 0,  φ̇2 = a2 t,  φ̇3 = a3 t,   t ∈ [0, 10] s,

with (a2, a3) tuned per δ. Table 2.1 prints the pairs and x(10) = y(10).

What the model says (``ERRATA.md`` R1–R5, derivation in ``docs/theory/kinematics.md``,
section on the roller-angle study). With J_B of (K4) for these rollers, wheels 1–3
give the body twist (with k = l cos δ + d sin δ)

    ν(t) = t · (R a2 / 2,  R tan δ · a3 / 2,  R sin δ (a2 − a3) / (2k))     (R1)

and wheel 4 turns at φ̇4 = (a2 − a3) t for every δ. The body twist grows along a
fixed direction, so the pose has a closed form (:func:`ramp_pose`). Staying on the
line x = y for all t needs the world velocity at 45° all the time; the body-frame
direction of travel is fixed, so ψ must stay constant, hence a2 = a3, and then the
robot travels at the angle δ in the body frame (:func:`straight_line_angle`): the
line x = y is reachable only for δ = 45°. The printed x(10) agree to 0.05–0.46 %
with the body-frame forward distance R a2 t²/4 = 250·a2 mm — the world x only if
ψ ≡ 0 — which suggests the thesis' solver did not propagate ψ.

This module provides

* :data:`PRINTED_TABLE_2_1` and :func:`replay_printed_rows`: the printed inputs run
  through the model;
* :func:`ramp_twist_closed_form`, :func:`ramp_twist_coefficients`, :func:`ramp_pose`,
  :func:`straight_line_inputs`, :func:`straight_line_angle`: the closed forms behind
  the impossibility;
* :func:`fit_line_inputs`: the best (a2, a3) with a2 + a3 = 1 in the least-squares
  sense, and the initial-tangent choice a2/a3 = tan δ;
* :func:`required_rates`: the study the table was after — the wheel rates each δ
  needs to follow a given trajectory exactly (inverse kinematics);
* :func:`roller_study`, :class:`RollerStudyResult` and :func:`format_table`: all of
  it together.

Units: SI inside (m, s, rad); δ is given in degrees as in the thesis (``*_deg``);
a2, a3 in rad/s².
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.integrate import simpson
from scipy.optimize import minimize_scalar

from mecanum.errors import ConfigError, DomainError, SingularConfigurationError
from mecanum.geometry import RobotSpec, mecanum_robot
from mecanum.kinematics import KinematicModel
from mecanum.simulate import KinematicRun, inverse_trajectory, simulate_forward
from mecanum.trajectory import ExpressionTrajectory

__all__ = [
    "DEFAULT_DELTAS_DEG",
    "PRINTED_TABLE_2_1",
    "TABLE_T_END",
    "LineFitResult",
    "PrintedRow",
    "ReplayResult",
    "RequiredRatesResult",
    "RollerStudyResult",
    "default_trajectory",
    "fit_line_inputs",
    "format_table",
    "line_error_integral",
    "ramp_pose",
    "ramp_twist_closed_form",
    "ramp_twist_coefficients",
    "replay_printed_rows",
    "required_rates",
    "roller_study",
    "straight_line_angle",
    "straight_line_inputs",
    "study_robot",
]

#: The thesis robot of §2.2/§2.3: half wheel base l [m], half track d [m], wheel radius R [m].
THESIS_L, THESIS_D, THESIS_R = 0.1, 0.05, 0.01
#: Final time of the thesis' test, "for a final time t = 10 s" (Table 2.1 caption) [s].
TABLE_T_END = 10.0
#: Roller angles of the study, 10° to 80° in 5° steps [deg].
DEFAULT_DELTAS_DEG: tuple[float, ...] = tuple(float(d) for d in range(10, 81, 5))
#: Known wheels of the thesis' test (0-based): wheels 1, 2, 3.
KNOWN = (0, 1, 2)
#: Gauss–Legendre nodes for ∫(x − y)² dt. The integrand is a smooth function of t whose
#: heading term sin(Ω t²/2) turns by at most a few radians over the run; 128 nodes
#: integrate polynomials of degree 255 exactly, far beyond what that needs
#: (tests check against adaptive quadrature at 1e-12 relative).
_GAUSS_NODES = 128
#: Resolution of the grid that brackets the least-squares optimum before refinement.
_FIT_GRID = 201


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


# -- robots and closed forms --------------------------------------------------------------


def _check_deltas(deltas_deg: Sequence[float] | float) -> tuple[float, ...]:
    values = np.atleast_1d(np.asarray(deltas_deg, dtype=float))
    if values.ndim != 1 or values.size == 0:
        raise DomainError(f"deltas_deg must be a non-empty sequence of angles, got {deltas_deg!r}")
    bad = [f"{v:g}" for v in values if not (math.isfinite(v) and 0.0 < v < 90.0)]
    if bad:
        raise DomainError(
            f"roller angles must lie strictly between 0 and 90 deg (0 cannot drive, 90 cannot "
            f"move sideways with rollers (δ, −δ, −δ, δ)), got {', '.join(bad)}"
        )
    return tuple(float(v) for v in values)


def study_robot(delta_deg: float, robot_base: RobotSpec | None = None) -> RobotSpec:
    """The robot of the study with rollers (δ, −δ, −δ, δ).

    Parameters
    ----------
    delta_deg : float
        Roller angle δ [deg], 0 < δ < 90.
    robot_base : RobotSpec, optional
        A four-wheel robot whose wheel positions, radii, body and motor are kept and
        whose roller angles are replaced. Default: the thesis robot of §2.2
        (``mecanum_robot(l1=l2=0.1, d1=d2=0.05, radius=0.01)``).

    Returns
    -------
    RobotSpec

    Raises
    ------
    DomainError
        For δ outside (0°, 90°).
    ConfigError
        If ``robot_base`` does not have four wheels.

    Examples
    --------
    >>> [round(math.degrees(w.roller_angle), 9) for w in study_robot(30.0).wheels]
    [30.0, -30.0, -30.0, 30.0]
    """
    (delta,) = _check_deltas(delta_deg)
    angles = (delta, -delta, -delta, delta)
    if robot_base is None:
        return mecanum_robot(
            l1=THESIS_L,
            l2=THESIS_L,
            d1=THESIS_D,
            d2=THESIS_D,
            radius=THESIS_R,
            roller_angles_deg=angles,
            name=f"thesis-delta{delta:g}",
            description=f"thesis §2.3 robot, rollers ({delta:g}, −{delta:g}, −{delta:g}, "
            f"{delta:g})°",
        )
    if not isinstance(robot_base, RobotSpec):
        raise ConfigError(f"robot_base must be a RobotSpec, got {type(robot_base).__name__}")
    if robot_base.n_wheels != 4:
        raise ConfigError(
            f"robot {robot_base.name!r}: the roller-angle study needs four wheels in the order "
            f"front-left, front-right, rear-left, rear-right, got {robot_base.n_wheels}"
        )
    wheels = tuple(
        dataclasses.replace(w, roller_angle=math.radians(a))
        for w, a in zip(robot_base.wheels, angles, strict=True)
    )
    return dataclasses.replace(robot_base, wheels=wheels, name=f"{robot_base.name}-delta{delta:g}")


def ramp_twist_closed_form(
    delta_deg, a2, a3, t, *, l: float = THESIS_L, d: float = THESIS_D, radius: float = THESIS_R
) -> np.ndarray:
    """Body twist of the thesis' test inputs, closed form (R1).

    For the symmetric robot (half wheel base l, half track d, radius R) with rollers
    (δ, −δ, −δ, δ) and φ̇1 = 0, φ̇2 = a2 t, φ̇3 = a3 t, solving rows 1–3 of J_B gives

    .. math:: ν(t) = t\\left(\\frac{R a_2}{2},\\; \\frac{R \\tan δ\\, a_3}{2},\\;
              \\frac{R \\sin δ\\,(a_2 - a_3)}{2k}\\right), \\qquad k = l\\cos δ + d\\sin δ.

    Parameters
    ----------
    delta_deg, a2, a3, t : array_like, broadcast together
        Roller angle δ [deg], input slopes [rad/s²], time [s].
    l, d, radius : float
        Half wheel base, half track and wheel radius [m]; default the thesis robot.

    Returns
    -------
    ndarray, shape (..., 3)
        (vx [m/s], vy [m/s], ω [rad/s]) of G in the body frame.

    Notes
    -----
    Derivation: rows i of J_B are (1/R)(1, ∓cot δ, ∓(l cot δ + d)); row 1 set to zero
    and rows 2, 3 to a2 t, a3 t (``docs/theory/kinematics.md``, roller-angle study;
    ``ERRATA.md`` R1). :func:`ramp_twist_coefficients` gives the same from the
    numerical Jacobian of any robot.

    Examples
    --------
    >>> ramp_twist_closed_form(45.0, 0.5, 0.5, 10.0).round(12) + 0.0
    array([0.025, 0.025, 0.   ])
    """
    delta = np.radians(np.asarray(delta_deg, dtype=float))
    a2 = np.asarray(a2, dtype=float)
    a3 = np.asarray(a3, dtype=float)
    t = np.asarray(t, dtype=float)
    k = l * np.cos(delta) + d * np.sin(delta)
    vx = radius * a2 * t / 2
    vy = radius * np.tan(delta) * a3 * t / 2
    omega = radius * np.sin(delta) * (a2 - a3) * t / (2 * k)
    return np.stack(np.broadcast_arrays(vx, vy, omega), axis=-1)


def ramp_twist_coefficients(robot: RobotSpec, a2, a3) -> np.ndarray:
    """c with ν(t) = t·c for φ̇1 = 0, φ̇2 = a2 t, φ̇3 = a3 t, from the robot's Jacobian.

    Parameters
    ----------
    robot : RobotSpec
        Any robot whose wheels 1, 2, 3 determine the motion ((K6)).
    a2, a3 : array_like, broadcast together, shape (...)
        Input slopes [rad/s²].

    Returns
    -------
    ndarray, shape (..., 3)
        (A [m/s²], B [m/s²], Ω [rad/s²]): vx = A t, vy = B t, ω = Ω t.

    Raises
    ------
    SingularConfigurationError
        If wheels 1–3 cannot determine the motion.

    Examples
    --------
    >>> ramp_twist_coefficients(study_robot(45.0), 0.5, 0.5).round(12) + 0.0
    array([0.0025, 0.0025, 0.    ])
    """
    P = KinematicModel.of(robot).solver(KNOWN)
    a2, a3 = np.broadcast_arrays(np.asarray(a2, dtype=float), np.asarray(a3, dtype=float))
    return a2[..., None] * P[:, 1] + a3[..., None] * P[:, 2]


def _sinc(z: np.ndarray) -> np.ndarray:
    """sin z / z, 1 at z = 0 (numpy's sinc is sin(πz)/(πz))."""
    return np.sinc(z / np.pi)


def ramp_pose(robot: RobotSpec, a2: float, a3: float, t) -> np.ndarray:
    """Exact pose for φ̇1 = 0, φ̇2 = a2 t, φ̇3 = a3 t, starting at the origin with ψ = 0.

    With ν = t·(A, B, Ω) (:func:`ramp_twist_coefficients`) the heading is ψ = Ω t²/2,
    and with u = t²/2 the world velocity integrates in closed form:

    .. math:: x = u\\,[A\\,S(ψ) - B\\,C(ψ)], \\quad y = u\\,[A\\,C(ψ) + B\\,S(ψ)],
              \\quad S(ψ) = \\frac{\\sin ψ}{ψ},\\; C(ψ) = \\frac{1 - \\cos ψ}{ψ}
              = \\sin\\frac{ψ}{2}\\, S\\!\\left(\\frac{ψ}{2}\\right).

    Parameters
    ----------
    robot : RobotSpec
    a2, a3 : float
        Input slopes [rad/s²].
    t : array_like, shape (N,) or scalar
        Times [s].

    Returns
    -------
    ndarray, shape (N, 3) (or (3,) for scalar t)
        (x [m], y [m], ψ [rad]) in the world frame.

    Examples
    --------
    >>> ramp_pose(study_robot(45.0), 0.5, 0.5, 10.0).round(12) + 0.0  # Table 2.1, 45° row
    array([0.125, 0.125, 0.   ])
    """
    coef = ramp_twist_coefficients(robot, float(a2), float(a3))
    return _pose_of_coefficients(coef, np.asarray(t, dtype=float))


def _pose_of_coefficients(coef: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Closed-form pose for ν = t·coef; coef (..., 3) and t (N,) give (..., N, 3)."""
    A, B, W = (coef[..., i, None] if t.ndim else coef[..., i] for i in range(3))
    u = t * t / 2
    psi = W * u
    S, C = _sinc(psi), np.sin(psi / 2) * _sinc(psi / 2)
    return np.stack(np.broadcast_arrays(u * (A * S - B * C), u * (A * C + B * S), psi), axis=-1)


def straight_line_inputs(
    delta_deg: float, *, robot_base: RobotSpec | None = None
) -> tuple[float, float]:
    """The input ratio (a2, a3), a2 + a3 = 1, that keeps the heading constant (ω ≡ 0).

    Along a straight line the body-frame direction of travel is fixed (R1), so the
    world direction stays fixed only if ψ does: Ω = 0. For the symmetric robot
    Ω ∝ a2 − a3, so a2 = a3 = 1/2.

    Returns
    -------
    tuple of float
        (a2, a3) [rad/s²], normalised to a2 + a3 = 1 (or a2 = 1 if the ω = 0 pair has
        a2 + a3 = 0).

    Raises
    ------
    SingularConfigurationError
        If no φ̇2 : φ̇3 ratio (or every one) keeps ω = 0.

    Examples
    --------
    >>> [round(a, 12) for a in straight_line_inputs(30.0)]
    [0.5, 0.5]
    """
    robot = study_robot(delta_deg, robot_base)
    P = KinematicModel.of(robot).solver(KNOWN)
    # Ω = P[2,1] a2 + P[2,2] a3 = 0  →  (a2, a3) ∝ (P[2,2], −P[2,1]).
    a2, a3 = float(P[2, 2]), float(-P[2, 1])
    norm = math.hypot(a2, a3)
    if norm < 1e-12 * np.abs(P).max():
        raise SingularConfigurationError(
            f"{robot.name}: wheels 2 and 3 do not turn the robot, so every input keeps ω = 0"
        )
    total = a2 + a3
    if abs(total) > 1e-9 * norm:
        return a2 / total, a3 / total
    return (1.0, a3 / a2) if a2 != 0 else (0.0, 1.0)


def straight_line_angle(delta_deg: float, *, robot_base: RobotSpec | None = None) -> float:
    """Direction of travel in the body frame for the straight-line inputs [rad].

    The angle of (vx, vy) from body +x (counter-clockwise) when φ̇1 = 0 and (φ̇2, φ̇3)
    are in the ratio of :func:`straight_line_inputs` (positive sum). For the symmetric
    robot, (R1) with a2 = a3 gives (vx, vy) ∝ (1, tan δ): the angle **is δ**, so the
    world line x = y (45°, starting with ψ = 0) is reachable only for δ = 45°.

    Returns
    -------
    float
        Angle in (−π, π] [rad].

    Examples
    --------
    >>> round(math.degrees(straight_line_angle(30.0)), 9)
    30.0
    """
    robot = study_robot(delta_deg, robot_base)
    a2, a3 = straight_line_inputs(delta_deg, robot_base=robot_base)
    A, B, _ = ramp_twist_coefficients(robot, a2, a3)
    return math.atan2(float(B), float(A))


def line_error_integral(robot: RobotSpec, a2, a3, t_end: float = TABLE_T_END) -> float | np.ndarray:
    """∫₀^T (x − y)² dt [m²·s] of the closed-form motion (:func:`ramp_pose`).

    Gauss–Legendre quadrature with 128 nodes on the exact pose (no time stepping).

    Parameters
    ----------
    robot : RobotSpec
    a2, a3 : array_like, broadcast together, shape (...)
        Input slopes [rad/s²].
    t_end : float
        T [s].

    Returns
    -------
    float or ndarray, shape (...)

    Examples
    --------
    >>> line_error_integral(study_robot(45.0), 0.5, 0.5) + 0.0
    0.0
    """
    nodes, weights = _gauss_legendre()
    t = (nodes + 1.0) * (t_end / 2)
    pose = _pose_of_coefficients(ramp_twist_coefficients(robot, a2, a3), t)
    e = pose[..., 0] - pose[..., 1]
    out = (e * e) @ weights * (t_end / 2)
    return float(out) if np.ndim(out) == 0 else out


@lru_cache(maxsize=1)
def _gauss_legendre() -> tuple[np.ndarray, np.ndarray]:
    return np.polynomial.legendre.leggauss(_GAUSS_NODES)


# -- replay of the printed table ----------------------------------------------------------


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


def _readonly(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


# -- least-squares and initial-tangent inputs ---------------------------------------------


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


# -- the study the table was after: rates each roller angle needs ------------------------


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


# -- everything together ------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class RollerStudyResult:
    """The roller-angle study: replay of Table 2.1, line fits, required rates.

    Attributes
    ----------
    replay : ReplayResult
        The printed rows run through the model.
    fits : LineFitResult
        Least-squares and initial-tangent inputs per δ of ``rates``.
    rates : RequiredRatesResult
        Rates needed per δ for the study trajectory.
    straight_angle : ndarray, shape (m,)
        Body-frame travel direction of the straight-line inputs per δ [rad]
        (:func:`straight_line_angle`).
    """

    replay: ReplayResult
    fits: LineFitResult
    rates: RequiredRatesResult
    straight_angle: np.ndarray

    def columns(self) -> dict[str, np.ndarray]:
        """The per-δ table as CSV columns (unit-suffixed headers), one row per δ.

        The replay of the printed rows has its own: ``result.replay.columns()``.
        """
        cols = dict(self.rates.columns())
        cols["straight_line_angle_deg"] = np.degrees(self.straight_angle)
        fit = self.fits.columns()
        del fit["delta_deg"]
        cols.update(fit)
        return cols

    def rows(self) -> list[dict[str, float]]:
        """The per-δ table as one dict per δ (same keys as :meth:`columns`)."""
        cols = self.columns()
        n = len(cols["delta_deg"])
        return [{k: float(v[i]) for k, v in cols.items()} for i in range(n)]


def roller_study(
    robot_base: RobotSpec | None = None,
    deltas_deg: Sequence[float] = DEFAULT_DELTAS_DEG,
    trajectory=None,
    t_end: float = TABLE_T_END,
    dt: float = 0.01,
) -> RollerStudyResult:
    """The roller-angle study of thesis §2.3, corrected.

    Parameters
    ----------
    robot_base : RobotSpec, optional
        Four-wheel geometry (positions, radii) to use; default the thesis robot.
    deltas_deg : sequence of float
        Roller angles of the fits and the rate table [deg], each in (0, 90); default
        10° to 80° in 5° steps. The replay always uses the printed rows.
    trajectory : Trajectory, optional
        Trajectory of the rate table; default x = y = 0.00125 t² m.
    t_end : float
        Duration of the fits and the rate table [s] (the replay uses the table's 10 s).
    dt : float
        Output interval of every run [s].

    Returns
    -------
    RollerStudyResult

    Examples
    --------
    >>> res = roller_study(deltas_deg=[30.0, 45.0], dt=0.5)
    >>> res.rates.peak_overall.round(6)
    array([6.830127, 5.      ])
    """
    deltas = _check_deltas(deltas_deg)
    return RollerStudyResult(
        replay=replay_printed_rows(robot_base=robot_base, dt=dt),
        fits=fit_line_inputs(deltas, robot_base=robot_base, t_end=t_end),
        rates=required_rates(
            deltas, robot_base=robot_base, trajectory=trajectory, t_end=t_end, dt=dt
        ),
        straight_angle=_readonly(
            np.array([straight_line_angle(d, robot_base=robot_base) for d in deltas])
        ),
    )


def _table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(header)]
    line = "  ".join(h.rjust(w) for h, w in zip(header, widths, strict=True))
    out = [line, "-" * len(line)]
    out += ["  ".join(c.rjust(w) for c, w in zip(r, widths, strict=True)) for r in rows]
    return out


def format_table(result: RollerStudyResult) -> str:
    """The study as plain text: Table 2.1 beside the model, the fits, the rate table.

    Lengths in mm, rates in rad/s, angles in degrees.

    Examples
    --------
    >>> text = format_table(roller_study(deltas_deg=[45.0], dt=1.0))
    >>> print(text.splitlines()[0])
    Table 2.1 (thesis §2.3) replayed: φ̇1 = 0, φ̇2 = a2·t, φ̇3 = a3·t, t = 0..10 s
    """
    rp, ft, rt = result.replay, result.fits, result.rates
    lines = ["Table 2.1 (thesis §2.3) replayed: φ̇1 = 0, φ̇2 = a2·t, φ̇3 = a3·t, t = 0..10 s"]
    lines += _table(
        [
            "δ [°]",
            "a2",
            "a3",
            "printed x=y [mm]",
            "250·a2 [mm]",
            "printed/250a2",
            "x(10) [mm]",
            "y(10) [mm]",
            "max|x−y| [mm]",
            "φ̇4/t",
        ],
        [
            [
                f"{rp.delta_deg[i]:g}",
                f"{rp.a2[i]:g}",
                f"{rp.a3[i]:g}",
                f"{rp.printed_x_end[i] * 1e3:.2f}",
                f"{rp.body_forward[i] * 1e3:.2f}",
                f"{rp.printed_over_body_forward[i]:.4f}",
                f"{rp.x_end[i] * 1e3:.2f}",
                f"{rp.y_end[i] * 1e3:.2f}",
                f"{rp.max_abs_x_minus_y[i] * 1e3:.2f}",
                f"{rp.phidot4_slope[i]:+.4f}",
            ]
            for i in range(len(rp.delta_deg))
        ],
    )
    lines += [
        "",
        f"Inputs with a2 + a3 = 1 for the line x = y over 0..{ft.t_end:g} s "
        "(x ≡ y is reachable only at 45°)",
    ]
    lines += _table(
        [
            "δ [°]",
            "travel angle [°]",
            "LSQ a2",
            "LSQ a3",
            "LSQ rms(x−y) [mm]",
            "tangent a2",
            "tangent a3",
            "tangent rms(x−y) [mm]",
        ],
        [
            [
                f"{ft.delta_deg[i]:g}",
                f"{math.degrees(result.straight_angle[i]):.2f}",
                f"{ft.a2[i]:.4f}" + ("*" if ft.at_bound[i] else ""),
                f"{ft.a3[i]:.4f}",
                f"{ft.rms[i] * 1e3:.3f}",
                f"{ft.a2_tangent[i]:.4f}",
                f"{ft.a3_tangent[i]:.4f}",
                f"{ft.rms_tangent[i] * 1e3:.3f}",
            ]
            for i in range(len(ft.delta_deg))
        ],
    )
    if ft.at_bound.any():
        lines.append("* on the bound a2 ∈ [0, 1]")
    n = rt.peak.shape[1]
    lines += ["", f"Wheel rates needed to follow {rt.trajectory} exactly"]
    lines += _table(
        [
            "δ [°]",
            *(f"peak φ̇{i + 1}" for i in range(n)),
            "peak [rad/s]",
            "rms [rad/s]",
            "travel [rad]",
        ],
        [
            [
                f"{rt.delta_deg[i]:g}",
                *(f"{rt.peak[i, j]:.3f}" for j in range(n)),
                f"{rt.peak_overall[i]:.3f}",
                f"{rt.rms_overall[i]:.3f}",
                f"{rt.travel[i]:.2f}",
            ]
            for i in range(len(rt.delta_deg))
        ],
    )
    return "\n".join(lines)
