"""The model against a measured run: odometry, segment statistics, slip and the voltage drive.

:func:`compare` drives the kinematic model with the measured wheel angles (odometry,
started at the ground truth's first pose) and measures it against the ground truth:

* the position and heading error over time, their RMSE, final and largest values, and
  the drift per metre travelled (final position error over the ground-truth path length);
* statistics per segment: the run is cut into windows of ``window`` seconds, each
  classified by its ground-truth body displacement as ``forward`` (forward or backward),
  ``strafe`` (sideways), ``rotation``, ``mixed`` or ``still``; per class, the ratio of
  achieved to model motion along its dominant component (the strafe ratio is the strafe
  efficiency η, the forward ratio the effective-radius ratio);
* the slip signal: the component of the measured wheel rates outside the range of the
  wheel Jacobian J_B, w·φ̇ for each compatibility relation w of (K8) (one scalar for a
  four-wheel Mecanum robot). Rigid rolling keeps it at zero; slip, or a model whose
  radii or roller angles are off, does not;
* where voltages are logged and the robot has a ``[body]`` and motors: the dynamic model
  driven by the measured voltages (:func:`simulate_voltage_drive`), against the measured
  wheel rates and the ground-truth pose.

The window increments (:func:`window_increments`) are also the data of the calibration
(:mod:`mecanum.verify.calibrate`); ``docs/verification.md`` explains every metric.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from mecanum.dynamics.reduced import DynamicModel
from mecanum.errors import ComputationError, ConfigError, DataFormatError, SimulationError
from mecanum.frames import wrap_angle
from mecanum.geometry import RobotSpec
from mecanum.kinematics import KinematicModel
from mecanum.simulate.kinematic import odometry
from mecanum.verify.measured import MeasuredRun

__all__ = [
    "COULOMB_SMOOTHING",
    "DEFAULT_WINDOW",
    "Comparison",
    "DriveFriction",
    "Increments",
    "VoltageDriveRun",
    "body_steps",
    "classify_windows",
    "compare",
    "drive_torques",
    "path_length",
    "se2_log",
    "simulate_voltage_drive",
    "window_increments",
]

#: Default window length [s] of the segment statistics and the calibration: long enough
#: that the body moves many ground-truth noise levels (0.2 m/s × 0.25 s = 50 mm against
#: a motion-capture noise of ~1 mm), short enough that a 20 s run gives ~80 windows.
DEFAULT_WINDOW = 0.25
#: The ground-truth path length is measured on samples this far apart [s]: finer
#: sampling adds the ground truth's own noise to the length (√2 σ per step).
PATH_SAMPLING = 0.1
#: A window belongs to one motion class when that component carries at least this
#: fraction of its speed (cos 25.8°); otherwise it is ``mixed``.
DOMINANCE = 0.9
#: A window whose speed is below this fraction of the run's 95th-percentile speed is
#: ``still`` (the robot waits between segments).
STILL_FRACTION = 0.05
#: Default smoothing rate ω_s [rad/s] of the Coulomb friction tanh(φ̇/ω_s): the friction
#: torque reaches 76 % of its value at 1 rad/s, a few encoder counts per second.
COULOMB_SMOOTHING = 1.0
#: RK4 substeps per sample interval of the voltage drive (see simulate_voltage_drive).
_SUBSTEPS = 4

SEGMENT_CLASSES = ("forward", "strafe", "rotation", "mixed", "still")
_COMPONENT = {"forward": 0, "strafe": 1, "rotation": 2}


# -- window increments ---------------------------------------------------------------------


def se2_log(increment) -> np.ndarray:
    """The body twist × time that :func:`mecanum.frames.se2_exp` maps to a pose change.

    Parameters
    ----------
    increment : array_like, shape (..., 3)
        Pose change (Δx [m], Δy [m], Δθ [rad]) in the frame at the start of the step.

    Returns
    -------
    ndarray, shape (..., 3)
        (Δx_B [m], Δy_B [m], Δθ [rad]) with ``se2_exp(se2_log(p)) == p``.

    Examples
    --------
    >>> from mecanum.frames import se2_exp
    >>> se2_log(se2_exp([0.3, -0.1, 0.7])).round(12)
    array([ 0.3, -0.1,  0.7])
    """
    p = np.asarray(increment, dtype=float)
    th = p[..., 2]
    small = np.abs(th) < 1e-4
    safe = np.where(small, 1.0, th)
    th2 = th * th
    a = np.where(small, 1.0 - th2 / 6.0 + th2 * th2 / 120.0, np.sin(safe) / safe)
    b = np.where(small, th / 2.0 - th * th2 / 24.0, 2.0 * np.sin(0.5 * safe) ** 2 / safe)
    det = a * a + b * b
    out = np.empty_like(p)
    out[..., 0] = (a * p[..., 0] + b * p[..., 1]) / det
    out[..., 1] = (-b * p[..., 0] + a * p[..., 1]) / det
    out[..., 2] = th
    return out


@dataclass(frozen=True, slots=True)
class Increments:
    """A run cut into windows that share no sample (so their noise is independent).

    Attributes
    ----------
    start, stop : ndarray of int, shape (K,)
        First and last sample of each window (0-based, inclusive).
    duration : ndarray, shape (K,)
        t[stop] − t[start] [s].
    displacement_body : ndarray, shape (K, 3)
        ∫ν dt over the window from the ground truth [m, m, rad]: the sum of the
        per-sample SE(2) logarithms of the relative poses (exact for a twist held
        constant between samples).
    wheel_increments : ndarray, shape (K, n)
        φ(stop) − φ(start) [rad] from the encoders.
    """

    start: np.ndarray
    stop: np.ndarray
    duration: np.ndarray
    displacement_body: np.ndarray
    wheel_increments: np.ndarray

    @property
    def count(self) -> int:
        """Number of windows K."""
        return int(self.start.size)


def _require_pose(run: MeasuredRun) -> np.ndarray:
    """The ground-truth pose, its heading unwrapped (a log may wrap ψ to (−π, π])."""
    if run.pose is None:
        raise DataFormatError(
            f"{run.source}: comparison and calibration need the ground-truth pose "
            "(columns x_m, y_m, psi_rad)"
        )
    pose = run.pose.copy()
    pose[:, 2] = np.unwrap(pose[:, 2])
    return pose


def _check_wheels(robot: RobotSpec, run: MeasuredRun) -> None:
    if run.n_wheels != robot.n_wheels:
        raise DataFormatError(
            f"{run.source}: the log has {run.n_wheels} wheels, robot {robot.name!r} has "
            f"{robot.n_wheels}"
        )


def body_steps(pose) -> np.ndarray:
    """Per-sample body-frame twist × Δt (N − 1, 3) from a pose series (N, 3): SE(2) logs."""
    p = np.asarray(pose, dtype=float)
    d = np.diff(p, axis=0)
    c, s = np.cos(p[:-1, 2]), np.sin(p[:-1, 2])
    rel = np.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1], d[:, 2]], axis=-1)
    return se2_log(rel)


def window_increments(run: MeasuredRun, window: float = DEFAULT_WINDOW) -> Increments:
    """Cut ``run`` into windows of about ``window`` seconds; ground-truth and wheel increments.

    Consecutive windows are separated by one sample interval, so no sample (and no
    sample's noise) belongs to two windows.

    Parameters
    ----------
    run : MeasuredRun
        With ground-truth pose and wheel angles or rates.
    window : float
        Window length [s], > 0; at least one sample interval is used.

    Returns
    -------
    Increments

    Raises
    ------
    DataFormatError
        Without ground-truth pose, or when the run is shorter than one window.
    ConfigError
        For a window that is not > 0.

    Examples
    --------
    >>> t = np.arange(11) * 0.1
    >>> run = MeasuredRun(t=t, phi=np.outer(t, [1.0, 1, 1, 1]),
    ...                   pose=np.stack([t, 0 * t, 0 * t], 1))
    >>> inc = window_increments(run, 0.4)
    >>> inc.start.tolist(), inc.stop.tolist(), inc.displacement_body[:, 0].round(12).tolist()
    ([0, 5], [4, 9], [0.4, 0.4])
    """
    if not (isinstance(window, int | float) and math.isfinite(window) and window > 0):
        raise ConfigError(f"window must be > 0 s, got {window!r}")
    pose = _require_pose(run)
    t = run.t
    steps = body_steps(pose)
    cum = np.concatenate([np.zeros((1, 3)), np.cumsum(steps, axis=0)])
    phi = run.wheel_angles()
    starts, stops = [], []
    k = 0
    n = t.size
    while k < n - 1:
        stop = int(np.searchsorted(t, t[k] + window * (1 - 1e-9), side="left"))
        stop = max(stop, k + 1)
        if stop > n - 1:
            break
        starts.append(k)
        stops.append(stop)
        k = stop + 1
    if not starts:
        raise DataFormatError(
            f"{run.source}: the run ({run.duration:g} s) is shorter than one window ({window:g} s)"
        )
    a, b = np.array(starts), np.array(stops)
    return Increments(
        start=a,
        stop=b,
        duration=t[b] - t[a],
        displacement_body=cum[b] - cum[a],
        wheel_increments=phi[b] - phi[a],
    )


# -- the voltage drive (dynamics with motor and friction) ------------------------------------


@dataclass(frozen=True, slots=True)
class DriveFriction:
    """Friction at each wheel: smoothed Coulomb plus viscous.

    τ_f(φ̇) = τ_c tanh(φ̇ / ω_s) + b φ̇, opposing the wheel's rotation; subtracted from
    the motor's wheel torque. The dynamics of :mod:`mecanum.dynamics` have no friction
    term; this is how the verification adds it (``docs/theory/calibration.md``).

    Parameters
    ----------
    coulomb : float
        τ_c [N·m], >= 0.
    viscous : float
        b [N·m·s/rad], >= 0.
    smoothing : float
        ω_s [rad/s], > 0.

    Examples
    --------
    >>> DriveFriction(coulomb=0.01, viscous=0.001).torque(np.array([-100.0, 0.0])).round(6)
    array([-0.11,  0.  ])
    """

    coulomb: float = 0.0
    viscous: float = 0.0
    smoothing: float = COULOMB_SMOOTHING

    def __post_init__(self) -> None:
        problems = []
        for key in ("coulomb", "viscous"):
            v = getattr(self, key)
            if not (math.isfinite(v) and v >= 0):
                problems.append(f"friction {key} must be >= 0, got {v}")
        if not (math.isfinite(self.smoothing) and self.smoothing > 0):
            problems.append(f"friction smoothing must be > 0 rad/s, got {self.smoothing}")
        if problems:
            raise ConfigError(problems=problems)

    def torque(self, rates) -> np.ndarray:
        """τ_f [N·m] at wheel rates φ̇ [rad/s] (any shape)."""
        r = np.asarray(rates, dtype=float)
        return self.coulomb * np.tanh(r / self.smoothing) + self.viscous * r


def _motor_gains(robot: RobotSpec) -> tuple[np.ndarray, np.ndarray]:
    """Per wheel (a, c) of τ = a U − c φ̇: a = η N C_u [N·m/V], c = η N² C_v [N·m·s/rad]."""
    motors = [robot.motor_of(i) for i in range(robot.n_wheels)]
    missing = [robot.wheels[i].name for i, m in enumerate(motors) if m is None]
    if missing:
        raise ConfigError(
            f"robot {robot.name!r}: the voltage drive needs a motor for every wheel; "
            f"wheels {', '.join(missing)} have none (add [motor] to the robot file)"
        )
    a = np.array([m.efficiency * m.gear_ratio * m.torque_constant_per_volt for m in motors])
    c = np.array([m.efficiency * m.gear_ratio**2 * m.speed_constant for m in motors])
    return a, c


def drive_torques(robot: RobotSpec, voltages, rates, friction: DriveFriction | None = None):
    """Wheel torques [N·m] τ = η N (C_u U − C_v N φ̇) − τ_f(φ̇), shape (..., n).

    Parameters
    ----------
    voltages, rates : array_like, shape (..., n)
        U [V] and φ̇ [rad/s].
    friction : DriveFriction, optional
    """
    a, c = _motor_gains(robot)
    u = np.asarray(voltages, dtype=float)
    r = np.asarray(rates, dtype=float)
    tau = a * u - c * r
    if friction is not None:
        tau = tau - friction.torque(r)
    return tau


@dataclass(frozen=True, slots=True)
class VoltageDriveRun:
    """The dynamic model driven by sampled voltages (time-major arrays).

    Attributes
    ----------
    t : ndarray (N,)
    pose : ndarray (N, 3)
        (x [m], y [m], ψ [rad]).
    twist_body : ndarray (N, 3)
        (vx [m/s], vy [m/s], ω [rad/s]).
    wheel_rates, wheel_angles : ndarray (N, n)
    kinetic_energy : ndarray (N,)
        ½ νᵀ M_r ν [J].
    motor_work, friction_work : ndarray (N,)
        ∫ τ_motor·φ̇ dt and ∫ τ_f·φ̇ dt [J]; T − T0 = motor_work − friction_work.
    """

    t: np.ndarray
    pose: np.ndarray
    twist_body: np.ndarray
    wheel_rates: np.ndarray
    wheel_angles: np.ndarray
    kinetic_energy: np.ndarray
    motor_work: np.ndarray
    friction_work: np.ndarray


def simulate_voltage_drive(
    robot: RobotSpec,
    t,
    voltages,
    *,
    initial_pose=(0.0, 0.0, 0.0),
    initial_twist_body=(0.0, 0.0, 0.0),
    friction: DriveFriction | None = None,
    substeps: int = _SUBSTEPS,
) -> VoltageDriveRun:
    """Integrate the reduced dynamics (D7) under sampled motor voltages, with wheel friction.

    M_r ν̇ + c(ν) = J_Bᵀ τ,  τ = η N (C_u U − C_v N φ̇) − τ_c tanh(φ̇/ω_s) − b φ̇,  φ̇ = J_B ν.

    The voltage of sample k is held until sample k + 1 (zero-order hold, as a motor
    controller applies its command). The right-hand side therefore jumps at every
    sample, which would make an adaptive integrator restart at each one; the classical
    RK4 with ``substeps`` equal steps per interval integrates each smooth piece instead
    (error O(h⁴), checked against :func:`mecanum.simulate.simulate_dynamics` in the tests).

    Parameters
    ----------
    robot : RobotSpec
        Needs ``[body]`` and a motor for every wheel.
    t : array_like (N,)
        Sample times [s], increasing.
    voltages : array_like (N, n)
        U_i [V] at each sample.
    initial_pose : 3 floats
    initial_twist_body : 3 floats
        ν at t[0] (vx [m/s], vy [m/s], ω [rad/s]).
    friction : DriveFriction, optional
    substeps : int

    Returns
    -------
    VoltageDriveRun

    Raises
    ------
    SimulationError
        If the state becomes non-finite, with the time reached.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> t = np.linspace(0.0, 0.2, 3)
    >>> run = simulate_voltage_drive(preset("thesis"), t, np.zeros((3, 4)))
    >>> run.pose[-1].tolist()
    [0.0, 0.0, 0.0]
    """
    model = DynamicModel(robot)
    J = model.kinematics.jacobian
    Minv = model.reduced_mass_inv
    a, c = _motor_gains(robot)
    tt = np.asarray(t, dtype=float)
    u = np.asarray(voltages, dtype=float)
    n = robot.n_wheels
    if u.shape != (tt.size, n):
        raise DataFormatError(f"voltages must have shape ({tt.size}, {n}), got {u.shape}")
    fr = friction

    def accel(nu, volts):
        rates = J @ nu
        tau = a * volts - c * rates
        if fr is not None:
            tau = tau - fr.torque(rates)
        return Minv @ (J.T @ tau - model.bias(nu)), rates, tau

    def rhs(y, volts):
        nu = y[3:6]
        nud, rates, tau = accel(nu, volts)
        cp, sp = math.cos(y[2]), math.sin(y[2])
        f_tau = fr.torque(rates) if fr is not None else np.zeros(n)
        return np.concatenate(
            [
                [cp * nu[0] - sp * nu[1], sp * nu[0] + cp * nu[1], nu[2]],
                nud,
                rates,
                [float((tau + f_tau) @ rates), float(f_tau @ rates)],
            ]
        )

    y = np.concatenate(
        [
            np.asarray(initial_pose, float),
            np.asarray(initial_twist_body, float),
            np.zeros(n),
            [0.0, 0.0],
        ]
    )
    out = np.empty((tt.size, y.size))
    out[0] = y
    for k in range(tt.size - 1):
        h = (tt[k + 1] - tt[k]) / substeps
        volts = u[k]
        for _ in range(substeps):
            k1 = rhs(y, volts)
            k2 = rhs(y + 0.5 * h * k1, volts)
            k3 = rhs(y + 0.5 * h * k2, volts)
            k4 = rhs(y + h * k3, volts)
            y = y + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        if not np.all(np.isfinite(y)):
            raise SimulationError(
                f"the voltage-driven model became non-finite at t = {tt[k + 1]:.9g} s"
            )
        out[k + 1] = y
    nu = out[:, 3:6]
    return VoltageDriveRun(
        t=tt,
        pose=out[:, :3],
        twist_body=nu,
        wheel_rates=nu @ J.T,
        wheel_angles=out[:, 6 : 6 + n],
        kinetic_energy=model.kinetic_energy(nu),
        motor_work=out[:, 6 + n],
        friction_work=out[:, 7 + n],
    )


# -- the comparison ------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Comparison:
    """The kinematic model (odometry) against a measured run's ground truth.

    Attributes
    ----------
    robot : RobotSpec
    source : str
        Where the run came from.
    t : ndarray (N,)
    ground_truth, odometry_pose : ndarray (N, 3)
        (x [m], y [m], ψ [rad]); the odometry starts at the ground truth's first pose.
    position_error : ndarray (N,)
        |p_odometry − p_truth| [m].
    heading_error : ndarray (N,)
        ψ_odometry − ψ_truth, wrapped to [−π, π) [rad].
    position_rmse_m, heading_rmse_rad : float
        Root mean square of the errors over all samples.
    final_position_error_m, final_heading_error_rad : float
    max_position_error_m : float
    path_length_m : float
        Ground-truth path length (sampled every PATH_SAMPLING s).
    rotation_rad : float
        Σ |Δψ| of the ground truth.
    drift_per_metre : float
        final_position_error_m / path_length_m [m/m]; NaN for a run that does not travel.
    heading_drift_rad_per_m : float
        |final heading error| / path_length_m [rad/m].
    increments : Increments
        The windows of the segment statistics.
    window_class : tuple of str
        Class of each window (``forward``, ``strafe``, ``rotation``, ``mixed``, ``still``).
    segments : dict
        Per class: ``windows``, ``duration_s``, ``distance_m``, ``rotation_rad``,
        ``speed_ratio`` (achieved / model along the class's component, least squares;
        None for mixed and still), ``component``.
    slip : ndarray (N, n − 3)
        w·φ̇ [rad/s] of each compatibility relation w (orthonormal rows); (N, 0) without
        redundant wheels.
    compatibility : ndarray (n − 3, n)
        The relations w.
    dynamic : dict or None
        The voltage-driven model against the run (``wheel_rate_rmse_rad_s``,
        ``position_rmse_m``, ``heading_rmse_rad``, ``final_position_error_m``), or
        ``{"error": ...}`` if it failed; None when no voltages are logged or the robot
        lacks ``[body]`` or motors (``dynamic_note`` says why).
    dynamic_run : VoltageDriveRun or None
        The voltage-driven model's run, on the log's time grid.
    dynamic_note : str
        Why the dynamic model did not run (or its failure), else empty.
    friction : DriveFriction or None
        The wheel friction the voltage-driven model used.
    """

    robot: RobotSpec
    source: str
    t: np.ndarray
    ground_truth: np.ndarray
    odometry_pose: np.ndarray
    position_error: np.ndarray
    heading_error: np.ndarray
    position_rmse_m: float
    heading_rmse_rad: float
    final_position_error_m: float
    final_heading_error_rad: float
    max_position_error_m: float
    path_length_m: float
    rotation_rad: float
    drift_per_metre: float
    heading_drift_rad_per_m: float
    increments: Increments
    window_class: tuple[str, ...]
    segments: dict
    slip: np.ndarray
    compatibility: np.ndarray
    dynamic: dict | None = None
    dynamic_run: VoltageDriveRun | None = None
    dynamic_note: str = ""
    friction: DriveFriction | None = field(default=None)

    @property
    def sample_class(self) -> np.ndarray:
        """Class of each sample (N,), from its window; samples between windows are ``""``."""
        out = np.full(self.t.size, "", dtype=object)
        for a, b, c in zip(
            self.increments.start, self.increments.stop, self.window_class, strict=True
        ):
            out[a : b + 1] = c
        return out

    def to_dict(self) -> dict:
        """The metrics, JSON-ready (floats, lists, None for undefined values)."""
        slip = None
        if self.slip.shape[1]:
            slip = {
                "relations": [[_f(v) for v in w] for w in self.compatibility],
                "rms_rad_s": [_f(v) for v in np.sqrt(np.mean(self.slip**2, axis=0))],
                "max_abs_rad_s": [_f(v) for v in np.max(np.abs(self.slip), axis=0)],
            }
        return {
            "robot": self.robot.name,
            "source": self.source,
            "samples": int(self.t.size),
            "duration_s": _f(self.t[-1] - self.t[0]),
            "path_length_m": _f(self.path_length_m),
            "rotation_rad": _f(self.rotation_rad),
            "position_rmse_m": _f(self.position_rmse_m),
            "heading_rmse_rad": _f(self.heading_rmse_rad),
            "final_position_error_m": _f(self.final_position_error_m),
            "final_heading_error_rad": _f(self.final_heading_error_rad),
            "max_position_error_m": _f(self.max_position_error_m),
            "drift_per_metre": _f(self.drift_per_metre),
            "heading_drift_rad_per_m": _f(self.heading_drift_rad_per_m),
            "window_s": _f(float(np.median(self.increments.duration))),
            "segments": self.segments,
            "slip": slip,
            "dynamic": self.dynamic,
            "dynamic_note": self.dynamic_note or None,
        }


def _f(v) -> float | None:
    v = float(v)
    return v + 0.0 if math.isfinite(v) else None


def path_length(t: np.ndarray, pose: np.ndarray) -> float:
    """Length [m] of the path through ``pose[:, :2]``, on samples PATH_SAMPLING s apart."""
    keep = [0]
    for k in range(1, t.size):
        if t[k] - t[keep[-1]] >= PATH_SAMPLING * (1 - 1e-9):
            keep.append(k)
    if keep[-1] != t.size - 1:
        keep.append(t.size - 1)
    p = pose[keep, :2]
    return float(np.sum(np.hypot(*np.diff(p, axis=0).T)))


def classify_windows(increments: Increments, length_scale: float) -> tuple[str, ...]:
    """Motion class of each window from its ground-truth body displacement.

    The speed vector (Δx_B, Δy_B, L Δψ) / Δt (L the robot's length scale) is
    ``forward``, ``strafe`` or ``rotation`` when that component carries at least
    DOMINANCE of its norm, ``still`` below STILL_FRACTION of the run's 95th-percentile
    speed, else ``mixed``.
    """
    d = increments.displacement_body * np.array([1.0, 1.0, length_scale])
    v = d / increments.duration[:, None]
    speed = np.linalg.norm(v, axis=1)
    ref = float(np.percentile(speed, 95)) if speed.size else 0.0
    out = []
    for vk, sk in zip(v, speed, strict=True):
        if ref == 0.0 or sk < STILL_FRACTION * ref:
            out.append("still")
            continue
        j = int(np.argmax(np.abs(vk)))
        if abs(vk[j]) >= DOMINANCE * sk:
            out.append(("forward", "strafe", "rotation")[j])
        else:
            out.append("mixed")
    return tuple(out)


def _segments(inc: Increments, classes, model_disp: np.ndarray) -> dict:
    out = {}
    cls = np.array(classes)
    for name in SEGMENT_CLASSES:
        pick = cls == name
        if not pick.any():
            continue
        d = inc.displacement_body[pick]
        entry = {
            "windows": int(pick.sum()),
            "duration_s": _f(inc.duration[pick].sum()),
            "distance_m": _f(np.hypot(d[:, 0], d[:, 1]).sum()),
            "rotation_rad": _f(np.abs(d[:, 2]).sum()),
            "component": None,
            "speed_ratio": None,
        }
        j = _COMPONENT.get(name)
        if j is not None:
            m = model_disp[pick, j]
            den = float(m @ m)
            entry["component"] = ("vx", "vy", "omega")[j]
            entry["speed_ratio"] = _f(float(d[:, j] @ m) / den) if den > 0 else None
        out[name] = entry
    return out


def _dynamic(robot, run, odo_twist0, friction) -> tuple[dict | None, VoltageDriveRun | None, str]:
    if run.voltage is None:
        return None, None, "no voltages logged"
    if robot.body is None:
        return None, None, f"robot {robot.name!r} has no [body]: the dynamic model needs it"
    if any(robot.motor_of(i) is None for i in range(robot.n_wheels)):
        return None, None, f"robot {robot.name!r} has no motor for every wheel"
    try:
        sim = simulate_voltage_drive(
            robot,
            run.t,
            run.voltage,
            initial_pose=run.pose[0],
            initial_twist_body=odo_twist0,
            friction=friction,
        )
    except ComputationError as exc:
        return {"error": str(exc)}, None, str(exc)
    rates = run.wheel_rates()
    dp = np.hypot(*(sim.pose[:, :2] - run.pose[:, :2]).T)
    dpsi = wrap_angle(sim.pose[:, 2] - run.pose[:, 2])
    return (
        {
            "wheel_rate_rmse_rad_s": _f(np.sqrt(np.mean((sim.wheel_rates - rates) ** 2))),
            "position_rmse_m": _f(np.sqrt(np.mean(dp**2))),
            "heading_rmse_rad": _f(np.sqrt(np.mean(dpsi**2))),
            "final_position_error_m": _f(dp[-1]),
            "friction": None
            if friction is None
            else {
                "coulomb_Nm": friction.coulomb,
                "viscous_Nm_s_rad": friction.viscous,
                "smoothing_rad_s": friction.smoothing,
            },
        },
        sim,
        "",
    )


def compare(
    robot: RobotSpec,
    run: MeasuredRun,
    *,
    window: float = DEFAULT_WINDOW,
    friction: DriveFriction | None = None,
) -> Comparison:
    """The model driven by the measured wheels against the ground truth.

    Parameters
    ----------
    robot : RobotSpec
        The model (nominal or calibrated).
    run : MeasuredRun
        Needs the ground-truth pose and wheel angles or rates.
    window : float
        Window length [s] of the segment statistics.
    friction : DriveFriction, optional
        Wheel friction of the voltage-driven model (e.g. from a calibration).

    Returns
    -------
    Comparison

    Raises
    ------
    DataFormatError
        Without ground truth, or when the log's wheels do not match the robot.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> t = np.linspace(0.0, 2.0, 41)
    >>> phi = np.outer(t, [10.0, 10.0, 10.0, 10.0])           # 0.1 m/s forward, R = 0.01 m
    >>> truth = np.stack([0.1 * t, 0 * t, 0 * t], axis=1)
    >>> c = compare(preset("thesis"), MeasuredRun(t=t, phi=phi, pose=truth))
    >>> round(c.position_rmse_m, 12), c.segments["forward"]["speed_ratio"]
    (0.0, 1.0)
    """
    _check_wheels(robot, run)
    pose = _require_pose(run)
    model = KinematicModel.of(robot)
    t = run.t
    odo = odometry(robot, t, run.wheel_angles(), initial_pose=pose[0])
    dxy = odo.pose[:, :2] - pose[:, :2]
    pos_err = np.hypot(dxy[:, 0], dxy[:, 1])
    head_err = wrap_angle(odo.pose[:, 2] - pose[:, 2])
    length = path_length(t, pose)
    inc = window_increments(run, window)
    classes = classify_windows(inc, model.length_scale)
    P = model.solver(tuple(range(model.n_wheels)))
    model_disp = inc.wheel_increments @ P.T
    comp = model.compatibility
    slip = run.wheel_rates() @ comp.T
    twist0 = P @ run.wheel_rates()[0]
    dyn, dyn_run, note = _dynamic(robot, run, twist0, friction)
    drift = pos_err[-1] / length if length > 0 else math.nan
    return Comparison(
        robot=robot,
        source=run.source,
        t=t,
        ground_truth=pose,
        odometry_pose=odo.pose,
        position_error=pos_err,
        heading_error=head_err,
        position_rmse_m=float(np.sqrt(np.mean(pos_err**2))),
        heading_rmse_rad=float(np.sqrt(np.mean(head_err**2))),
        final_position_error_m=float(pos_err[-1]),
        final_heading_error_rad=float(head_err[-1]),
        max_position_error_m=float(pos_err.max()),
        path_length_m=length,
        rotation_rad=float(np.sum(np.abs(np.diff(pose[:, 2])))),
        drift_per_metre=float(drift),
        heading_drift_rad_per_m=float(abs(head_err[-1]) / length) if length > 0 else math.nan,
        increments=inc,
        window_class=classes,
        segments=_segments(inc, classes, model_disp),
        slip=slip,
        compatibility=np.asarray(comp),
        dynamic=dyn,
        dynamic_run=dyn_run,
        dynamic_note=note,
        friction=friction,
    )
