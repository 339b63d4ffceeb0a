"""The roller-angle test in closed form (ERRATA R1): the study robot, the ramp twist and pose.

With φ̇1 = 0, φ̇2 = a2 t, φ̇3 = a3 t on wheels 1–3 the body twist grows along a fixed
direction, so the pose has a closed form; the straight line x = y needs a2 = a3, and
then the robot travels at the angle δ in the body frame.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from functools import lru_cache

import numpy as np

from mecanum.errors import ConfigError, DomainError, SingularConfigurationError
from mecanum.geometry import RobotSpec, mecanum_robot
from mecanum.kinematics import KinematicModel

__all__ = [
    "DEFAULT_DELTAS_DEG",
    "TABLE_T_END",
    "line_error_integral",
    "ramp_pose",
    "ramp_twist_closed_form",
    "ramp_twist_coefficients",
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


def _readonly(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a
