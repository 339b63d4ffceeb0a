"""Nuisance parameters of the ground truth: the tracked body's heading and position offsets.

A motion-capture system tracks a marker body, not the robot's frame at G: the marker's
frame is the robot's moved by a constant transform T = (m, δ) — origin at m (body
frame, from G) and heading δ off the robot's axis, M = G · T. Relative motion then
conjugates, G_a⁻¹ G_b = T (M_a⁻¹ M_b) T⁻¹, sample by sample. Left in the data, δ turns
forward motion sideways (a calibration reads it as roller angles off by about δ) and m
adds ω × m to the speed (read as lever arms). :func:`identify_offsets` fits (δ, m) with
the per-wheel radii and roller angles (so that δ is not confused with them: radius
changes scale a wheel's row of J_B, roller-angle changes its lateral coefficient, δ
alone changes the rows' rotation terms relative to both) on the window residuals of the
calibration (``docs/theory/calibration.md`` (C1)),

    r_w(θ, T) = Δφ_w − J_B(θ) Σ_{k ∈ w} log(T exp(ξ_k) T⁻¹),

ξ_k the marker's per-sample SE(2) steps. :func:`correct_offsets` removes T from the
ground truth (G = M · T⁻¹) so that everything after — comparison, calibration,
``odometry.csv`` — sees the robot's own pose. ``docs/theory/verification-logs.md``.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace

import numpy as np

from mecanum.frames import se2_log
from mecanum.geometry import RobotSpec
from mecanum.verify.measured import MeasuredRun

__all__ = ["Offsets", "correct_offsets", "identify_offsets"]

#: The offsets are applied only when determined to these 1-σ uncertainties (0.2° and
#: 5 mm; a run without rotation cannot see m, one without translation not δ).
SIGMA_HEADING = math.radians(0.2)
SIGMA_MARKER = 0.005
#: An identified offset is corrected when it is this many σ from zero.
SIGNIFICANT = 3.0


@dataclass(frozen=True)
class Offsets:
    """The tracked body's offsets from the robot's frame.

    Attributes
    ----------
    heading_rad : float
        δ, the tracked heading minus the robot's [rad].
    marker_m : (float, float)
        m, the tracked origin in the robot's body frame, from G [m].
    sigma_heading_rad, sigma_marker_m : float
        1-σ uncertainties (the marker's: the larger of its two components).
    identified : bool
        Both are determined (σ below SIGMA_HEADING and SIGMA_MARKER); otherwise the
        run cannot tell them and no correction is made.
    significant : bool
        Identified, and one of them differs from zero by more than SIGNIFICANT σ: only
        then is the ground truth corrected (an offset within its noise is left alone).
    kinematics : dict
        The radii and roller angles fitted with them (not the calibration's result).
    """

    heading_rad: float
    marker_m: tuple[float, float]
    sigma_heading_rad: float
    sigma_marker_m: float
    identified: bool
    kinematics: dict
    significant: bool = False

    def to_dict(self) -> dict:
        """``ground_truth.heading_offset_rad`` and the rest, JSON-ready."""
        return {
            "heading_offset_rad": self.heading_rad,
            "heading_offset_sigma_rad": self.sigma_heading_rad,
            "marker_offset_m": list(self.marker_m),
            "marker_offset_sigma_m": self.sigma_marker_m,
            "offsets_identified": self.identified,
            "offsets_corrected": self.significant,
        }


def _steps(pose: np.ndarray) -> np.ndarray:
    """Per-sample relative poses M_k⁻¹ M_{k+1} (N−1, 3)."""
    d = np.diff(pose, axis=0)
    c, s = np.cos(pose[:-1, 2]), np.sin(pose[:-1, 2])
    return np.column_stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1], d[:, 2]])


def _conjugate(rel: np.ndarray, delta: float, mx: float, my: float) -> np.ndarray:
    """T rel T⁻¹ for T = (m, δ), each row an SE(2) element (x, y, θ).

    (m, R_δ)(t, R_θ)(−R_δᵀ m, R_δᵀ) = (m + R_δ t − R_δ R_θ R_δᵀ m, R_θ), and plane
    rotations commute: the translation is R_δ t + (I − R_θ) m.
    """
    c, s = math.cos(delta), math.sin(delta)
    th = rel[:, 2]
    cb, sb = np.cos(th), np.sin(th)
    x = c * rel[:, 0] - s * rel[:, 1] + mx - (cb * mx - sb * my)
    y = s * rel[:, 0] + c * rel[:, 1] + my - (sb * mx + cb * my)
    return np.column_stack([x, y, th])


def _window_sums(steps: np.ndarray, start: np.ndarray, stop: np.ndarray) -> np.ndarray:
    cum = np.vstack([np.zeros((1, 3)), np.cumsum(steps, axis=0)])
    return cum[stop] - cum[start]


@functools.lru_cache(maxsize=16)
def _layout(robot: RobotSpec) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Wheel headings, x and y (n,) of a robot (cached: the fits ask ~10³ times)."""
    return (
        np.array([w.heading for w in robot.wheels]),
        np.array([w.x for w in robot.wheels]),
        np.array([w.y for w in robot.wheels]),
    )


@functools.lru_cache(maxsize=16)
def _nominal(robot: RobotSpec) -> tuple[np.ndarray, np.ndarray]:
    """Wheel radii and roller angles (n,) of a robot (cached)."""
    return (
        np.array([w.radius for w in robot.wheels]),
        np.array([w.roller_angle for w in robot.wheels]),
    )


def _jacobian(robot: RobotSpec, radii: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """J_B of (K4) with the wheels' radii and roller angles replaced, vectorised.

    The same formula as :func:`mecanum.kinematics.wheel_jacobian` (a test ties the two),
    without building a RobotSpec per evaluation (the fit evaluates it ~10³ times).
    """
    h, x, y = _layout(robot)
    theta = h + angles
    s, c = np.sin(theta), np.cos(theta)
    scale = 1.0 / (radii * np.sin(angles))
    return np.column_stack([s * scale, -c * scale, (-x * c - y * s) * scale])


def identify_offsets(robot: RobotSpec, run: MeasuredRun, increments) -> Offsets:
    """Fit the tracker's heading and marker offsets with the radii and roller angles.

    Parameters
    ----------
    robot : RobotSpec
        The nominal robot (its lever arms are held).
    run : MeasuredRun
        With the ground-truth (marker) pose.
    increments : Increments
        The windows (:func:`~mecanum.verify.compare.window_increments`, screened).

    Returns
    -------
    Offsets
    """
    from scipy.optimize import least_squares

    n = robot.n_wheels
    names = [f"radius_{i}" for i in range(1, n + 1)] + [
        f"roller_angle_{i}" for i in range(1, n + 1)
    ]
    x0 = np.array([w.radius for w in robot.wheels] + [w.roller_angle for w in robot.wheels])
    scale = np.array([w.radius for w in robot.wheels] + [1.0] * n)
    pose = run.pose.copy()
    pose[:, 2] = np.unwrap(pose[:, 2])
    rel = _steps(pose)
    a, b = increments.start, increments.stop
    dphi = increments.wheel_increments
    length = max(float(np.max(np.hypot([w.x for w in robot.wheels], [w.y for w in robot.wheels]))),
                 1e-3)  # fmt: skip
    # The gauge: a common change ε of every roller angle (with the radii scaled by
    # 1/cos) turns every wheel's constraint direction by ε, which is what a heading offset
    # δ = ε does to a layout whose constraint directions are perpendicular to the wheel
    # positions (the usual X layout): the two are the same to first order. The robot's
    # axis is therefore defined as the one in which the roller angles' changes sum to zero
    # (docs/theory/verification-logs.md); Z spans those changes.
    Z = np.linalg.svd(np.eye(n) - np.full((n, n), 1.0 / n))[0][:, : n - 1]
    k = n + (n - 1)  # radii, gauge-fixed roller angles, then δ, mx, my

    def unpack(u):
        x = x0 + scale * np.concatenate([u[:n], Z @ u[n:k]])
        return x, u[k], u[k + 1] * length, u[k + 2] * length

    def residual(u):
        x, delta, mx, my = unpack(u)
        D = _window_sums(se2_log(_conjugate(rel, delta, mx, my)), a, b)
        return (dphi - D @ _jacobian(robot, x[:n], x[n:]).T).ravel()

    # Bounds keep every trial robot possible (radii within ±50 %, roller angles ±0.5 rad,
    # offsets within ±0.5 rad and ±2 lengths): no real offset or error is that large.
    lo = np.concatenate([np.full(n, -0.5), np.full(n - 1, -0.5), [-0.5, -2.0, -2.0]])
    fit = least_squares(residual, np.zeros(k + 3), method="trf", bounds=(lo, -lo),
                        x_scale=1.0, xtol=1e-10, ftol=1e-10, gtol=1e-10)  # fmt: skip
    J = fit.jac
    dof = max(fit.fun.size - J.shape[1], 1)
    s2 = float(fit.fun @ fit.fun) / dof
    cov = np.linalg.pinv(J.T @ J) * s2
    sig = np.sqrt(np.clip(np.diag(cov), 0, None))
    x, delta, mx, my = unpack(fit.x)
    sd = float(sig[k])
    sm = float(max(sig[k + 1], sig[k + 2]) * length)
    ok = bool(sd < SIGMA_HEADING and sm < SIGMA_MARKER)
    big = ok and (abs(delta) > SIGNIFICANT * sd or math.hypot(mx, my) > SIGNIFICANT * sm)
    return Offsets(
        significant=bool(big),
        heading_rad=float(delta),
        marker_m=(float(mx), float(my)),
        sigma_heading_rad=sd,
        sigma_marker_m=sm,
        identified=ok,
        kinematics=dict(zip(names, (float(v) for v in x), strict=True)),
    )


def correct_offsets(run: MeasuredRun, offsets: Offsets) -> MeasuredRun:
    """The run with the ground truth moved from the marker to the robot: G = M · T⁻¹.

    ψ = ψ_M − δ and p = p_M − R(ψ) m. Nothing changes unless ``offsets.significant``.
    """
    if not offsets.significant:
        return run
    pose = run.pose.copy()
    psi = pose[:, 2] - offsets.heading_rad
    mx, my = offsets.marker_m
    c, s = np.cos(psi), np.sin(psi)
    pose = np.column_stack([pose[:, 0] - (c * mx - s * my), pose[:, 1] - (s * mx + c * my), psi])
    return replace(run, pose=pose, meta={**run.meta, "offsets_corrected": offsets.to_dict()})
