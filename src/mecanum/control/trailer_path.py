"""A trailer axle path made drivable: the robot motion it needs (flatness), or where it cannot.

For a trailer on conventional wheels with its rod fixed to it (scenario 2 of thesis §2.6, the
classical on-axle trailer: hitch H at distance L = l + c ahead of the axle centre T), the
axle path T(t) is a flat output (``docs/theory/following.md`` (F11)–(F14)): the trailer
heading is the path's direction, θ = atan2(σ ẏ_T, σ ẋ_T) with σ = +1 towing and −1
reversing, the hitch sits at H = T + L e1(θ), and an omnidirectional robot can put its hitch
there with any heading ψ it likes — aligned with the trailer (ψ = θ + offset, the
articulation stays constant) or held fixed. :func:`plan_trailer_path` derives that robot
motion and refuses, saying where, a path that has a cusp (the heading is undefined), that
would jackknife (|θ − ψ| beyond the hitch-angle limit), or that the motors cannot drive with
the trailer in tow (voltage, current, traction — from the towing dynamics with the robot
motion prescribed, (T-D10)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from mecanum.errors import ComputationError, ConfigError
from mecanum.geometry import RobotSpec

__all__ = ["DEFAULT_JACKKNIFE_ANGLE", "TrailerPathRefused", "TrailerPlan", "plan_trailer_path"]

#: The articulation limit when the trailer file gives none [rad]: at 90° the rod lies along
#: the robot's side and pushing it turns the trailer the wrong way (jackknife).
DEFAULT_JACKKNIFE_ANGLE = math.pi / 2

#: Below this fraction of the path's top speed the axle counts as stopped [-].
STOP_FRACTION = 1e-6


class TrailerPathRefused(ComputationError):
    """The trailer path cannot be driven: ``kind`` says why ("cusp", "jackknife", "voltage",
    "current", "traction"), ``t`` where first, ``wheel`` (1-based) for a motor limit."""


@dataclass(frozen=True)
class TrailerPlan:
    """The robot motion that puts a trailer's axle on a path, sampled in time.

    Attributes
    ----------
    t : ndarray (N,)
    axle : ndarray (N, 2)
        T(t) [m], world frame.
    theta, theta_rate : ndarray (N,)
        Trailer heading θ [rad] and θ̇ [rad/s].
    speed : ndarray (N,)
        Signed axle speed along e1(θ) [m/s] (negative reversing).
    curvature : ndarray (N,)
        κ = θ̇ / speed [1/m] (0 where stopped).
    robot_pose, robot_velocity : ndarray (N, 3)
        (x, y, ψ) and (ẋ, ẏ, ψ̇) of the robot's G, world frame.
    articulation : ndarray (N,)
        θ − ψ wrapped [rad] (β = θ for the fixed joint).
    voltages, currents, traction : ndarray (N, n) or None
        What the motors need with the trailer in tow [V], [A], λ [N] (None when not checked).
    robot, trailer
    checks : dict
        JSON-ready: peaks against limits, the largest curvature, and how closely the towing
        dynamics driven by this robot motion reproduce the axle path.
    """

    t: np.ndarray
    axle: np.ndarray
    theta: np.ndarray
    theta_rate: np.ndarray
    speed: np.ndarray
    curvature: np.ndarray
    robot_pose: np.ndarray
    robot_velocity: np.ndarray
    articulation: np.ndarray
    voltages: np.ndarray | None
    currents: np.ndarray | None
    traction: np.ndarray | None
    robot: RobotSpec
    trailer: object
    checks: dict = field(default_factory=dict)

    @property
    def hitch_length(self) -> float:
        """L = l + c, hitch to axle [m]."""
        return self.trailer.rod_length + self.trailer.trailer_hitch

    def sample(self, t: float) -> dict[str, np.ndarray | float]:
        """The plan at t, linearly interpolated (held at the ends)."""
        ts = self.t
        t = min(max(t, ts[0]), ts[-1])
        j = int(np.clip(np.searchsorted(ts, t, side="right") - 1, 0, ts.size - 2))
        w = (t - ts[j]) / (ts[j + 1] - ts[j])

        def lerp(a):
            return None if a is None else (1 - w) * a[j] + w * a[j + 1]

        return {
            "axle": lerp(self.axle),
            "theta": lerp(self.theta),
            "theta_rate": lerp(self.theta_rate),
            "speed": lerp(self.speed),
            "robot_pose": lerp(self.robot_pose),
            "robot_velocity": lerp(self.robot_velocity),
            "voltages": lerp(self.voltages),
        }

    def columns(self) -> dict[str, np.ndarray]:
        """CSV columns: the robot's contract columns first, then the trailer's."""
        n = self.robot.n_wheels
        cols = {
            "t_s": self.t,
            "x_m": self.robot_pose[:, 0],
            "y_m": self.robot_pose[:, 1],
            "psi_rad": self.robot_pose[:, 2],
            "xdot_m_s": self.robot_velocity[:, 0],
            "ydot_m_s": self.robot_velocity[:, 1],
            "psidot_rad_s": self.robot_velocity[:, 2],
        }
        for name, a in (
            ("U{}_V", self.voltages),
            ("I{}_A", self.currents),
            ("lambda{}_N", self.traction),
        ):
            if a is not None:
                for i in range(n):
                    cols[name.format(i + 1)] = a[:, i]
        cols.update(
            {
                "xT_m": self.axle[:, 0],
                "yT_m": self.axle[:, 1],
                "theta_rad": self.theta,
                "thetadot_rad_s": self.theta_rate,
                "axle_speed_m_s": self.speed,
                "curvature_1_m": self.curvature,
                "articulation_rad": self.articulation,
            }
        )
        return cols


def _check_trailer(trailer) -> None:
    if trailer.wheel_type != "conventional" or trailer.joint != "fixed":
        raise ConfigError(
            "steering a trailer along a path needs a trailer on conventional wheels with its "
            f"rod fixed to it (scenario 2); got wheel_type {trailer.wheel_type!r}, joint "
            f"{trailer.joint!r}"
        )


def plan_trailer_path(
    robot: RobotSpec,
    trailer,
    axle_path,
    *,
    t_end: float,
    dt: float = 0.01,
    t_start: float = 0.0,
    reverse: bool = False,
    heading: str = "aligned",
    heading_offset: float = 0.0,
    max_voltage: float | None = None,
    friction_coefficient: float | None = None,
    limits: bool = True,
    step: float = 2e-3,
) -> TrailerPlan:
    """The robot motion that drives the trailer axle along ``axle_path``, (F11)–(F14).

    Parameters
    ----------
    robot : RobotSpec
        Needs ``[body]`` and motors for the limit check.
    trailer : TrailerSpec
        Conventional wheels, fixed joint; ``mass`` and ``inertia`` for the limit check.
    axle_path : Trajectory
        T(t) = (x, y) of the axle centre, world frame (its ψ is ignored); at rest at the ends
        is allowed, a stop in between is a cusp.
    t_end, dt, t_start : float
        Time grid [s].
    reverse : bool
        The trailer is pushed backwards (the axle moves along −e1(θ)).
    heading : {"aligned", "fixed"}
        The robot's heading: ψ = θ + ``heading_offset``, or held at its start value.
    max_voltage, friction_coefficient : float, optional
        Limits; defaults the motors' nominal voltage and the robot file's μ.
    limits : bool
        Check the motor limits on the towing dynamics (needs the masses); False derives the
        motion only.
    step : float
        RK4 step of the towing check [s].

    Raises
    ------
    ConfigError
        A trailer that is not scenario 2, a bad heading mode, a missing mass.
    TrailerPathRefused
        For a cusp, a jackknife or a motor limit, with ``t`` (and ``wheel``).
    """
    from mecanum.trajectory import SplineTrajectory
    from mecanum.trajectory.base import sample_trajectory

    _check_trailer(trailer)
    if heading not in ("aligned", "fixed"):
        raise ConfigError(f"heading must be 'aligned' or 'fixed', got {heading!r}")
    if not (math.isfinite(dt) and dt > 0 and math.isfinite(t_end) and t_end > t_start):
        raise ConfigError(f"need dt > 0 and t_end > t_start, got dt = {dt}, t_end = {t_end}")
    count = round((t_end - t_start) / dt)
    t = np.linspace(t_start, t_end, max(count, 2) + 1)
    pose, vel, acc = sample_trajectory(axle_path, t)
    xy, v, a = pose[:, :2], vel[:, :2], acc[:, :2]
    speed = np.hypot(v[:, 0], v[:, 1])
    moving = speed > STOP_FRACTION * max(float(np.max(speed)), 1e-300)
    if not np.any(moving):
        raise TrailerPathRefused("the axle path does not move", t=float(t[0]), kind="cusp")
    first, last = int(np.argmax(moving)), int(moving.size - 1 - np.argmax(moving[::-1]))
    stops = np.flatnonzero(~moving[first : last + 1])
    if stops.size:
        k = first + int(stops[0])
        raise TrailerPathRefused(
            f"the axle stops at t = {t[k]:.6g} s at ({xy[k, 0]:.4g}, {xy[k, 1]:.4g}) m and goes "
            "on: a cusp, where the trailer heading is undefined; split the path there",
            t=float(t[k]),
            kind="cusp",
        )
    sigma = -1.0 if reverse else 1.0
    theta = np.arctan2(sigma * v[:, 1], sigma * v[:, 0])
    theta[:first], theta[last + 1 :] = theta[first], theta[last]
    theta = np.unwrap(theta)
    cross = v[:, 0] * a[:, 1] - v[:, 1] * a[:, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        theta_rate = np.where(moving, cross / np.where(moving, speed**2, 1.0), 0.0)
        curvature = np.where(moving, cross / np.where(moving, speed**3, 1.0), 0.0)
    L = trailer.rod_length + trailer.trailer_hitch
    psi = (
        theta + heading_offset
        if heading == "aligned"
        else np.full_like(theta, theta[0] + heading_offset)
    )
    articulation = np.remainder(theta - psi + np.pi, 2 * np.pi) - np.pi
    limit = trailer.hitch_angle_limit or DEFAULT_JACKKNIFE_ANGLE
    over = np.flatnonzero(np.abs(articulation) > limit)
    if over.size:
        k = int(over[0])
        raise TrailerPathRefused(
            f"the trailer would jackknife at t = {t[k]:.6g} s (axle at ({xy[k, 0]:.4g}, "
            f"{xy[k, 1]:.4g}) m): the articulation θ − ψ reaches "
            f"{math.degrees(articulation[k]):.4g}°, beyond the limit of "
            f"{math.degrees(limit):.4g}°; steer the robot's heading with the trailer "
            "(heading 'aligned')",
            t=float(t[k]),
            kind="jackknife",
        )
    e1 = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    e2 = np.stack([-np.sin(theta), np.cos(theta)], axis=1)
    hitch = xy + L * e1
    hitch_vel = v + L * theta_rate[:, None] * e2
    hx, hy = trailer.robot_hitch
    cp, sp = np.cos(psi), np.sin(psi)
    g = hitch - np.stack([cp * hx - sp * hy, sp * hx + cp * hy], axis=1)
    psi_rate = theta_rate if heading == "aligned" else np.zeros_like(theta)
    g_vel = hitch_vel - psi_rate[:, None] * np.stack([-sp * hx - cp * hy, cp * hx - sp * hy], 1)
    robot_pose = np.column_stack([g, psi])
    robot_vel = np.column_stack([g_vel, psi_rate])
    signed = sigma * speed
    checks = {
        "max_curvature_1_m": float(np.max(np.abs(curvature))),
        "max_articulation_rad": float(np.max(np.abs(articulation))),
        "hitch_length_m": L,
        "direction": "reverse" if reverse else "forward",
    }
    volts = amps = lam = None
    if limits:
        traj = SplineTrajectory(t, robot_pose, bc_type="not-a-knot")
        volts, amps, lam, extra = _limit_check(
            robot, trailer, traj, t, theta, xy, step, max_voltage, friction_coefficient
        )
        checks.update(extra)
    return TrailerPlan(
        t=t,
        axle=xy,
        theta=theta,
        theta_rate=theta_rate,
        speed=signed,
        curvature=curvature,
        robot_pose=robot_pose,
        robot_velocity=robot_vel,
        articulation=articulation,
        voltages=volts,
        currents=amps,
        traction=lam,
        robot=robot,
        trailer=trailer,
        checks=checks,
    )


def _limit_check(robot, trailer, traj, t, theta, xy, step, max_voltage, mu):
    """Voltages, currents and traction the robot needs with the trailer in tow (T-D10); the
    first sample over a limit is refused."""
    from mecanum.dynamics.traction import static_normal_loads
    from mecanum.trailers import simulate_towing

    if trailer.mass is None or trailer.inertia is None:
        raise ConfigError(
            "the motor-limit check of a trailer path runs the towing dynamics: it needs "
            "trailer.mass_kg and trailer.inertia_kg_m2 (the kinematic model does not)"
        )
    n = robot.n_wheels
    motors = [robot.motor_of(i) for i in range(n)]
    if any(m is None for m in motors):
        raise ConfigError(f"robot {robot.name!r}: the limit check needs a motor on every wheel")
    dt = float(t[1] - t[0])
    run = simulate_towing(
        robot,
        trailer,
        robot_trajectory=traj,
        t_start=float(t[0]),
        t_end=float(t[-1]),
        dt=dt,
        theta0=float(theta[0]),
        method="rk4",
        step=min(step, dt),
    )
    tau = run.torques
    rates = run.wheel_rates[:, :n]
    volts = np.stack([m.voltage_for(tau[:, i], rates[:, i]) for i, m in enumerate(motors)], 1)
    amps = np.stack([m.current(volts[:, i], rates[:, i]) for i, m in enumerate(motors)], 1)
    lam = run.traction[:, :n]
    umax = np.array([m.nominal_voltage if max_voltage is None else max_voltage for m in motors])
    imax = np.array([np.inf if m.max_current is None else m.max_current for m in motors])
    mu = robot.friction_coefficient if mu is None else mu
    lam_max = np.full(n, np.inf) if mu is None else mu * static_normal_loads(robot)
    for kind, value, cap, unit in (
        ("voltage", volts, umax, "V"),
        ("current", amps, imax, "A"),
        ("traction", lam, lam_max, "N"),
    ):
        ratio = np.abs(value) / cap
        bad = np.argwhere(ratio > 1.0 + 1e-9)
        if bad.size:
            k, i = (int(x) for x in bad[0])
            kpk, ipk = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
            raise TrailerPathRefused(
                f"the motors cannot drive this trailer path: wheel {i + 1} "
                f"({robot.wheels[i].name}) needs |{kind}| {abs(value[k, i]):.4g} {unit} > "
                f"{cap[i]:.4g} {unit} at t = {t[k]:.6g} s (axle at ({xy[k, 0]:.4g}, "
                f"{xy[k, 1]:.4g}) m); worst {ratio[kpk, ipk]:.3g}× the limit at t = "
                f"{t[kpk]:.6g} s (wheel {ipk + 1}); slow the path down",
                t=float(t[k]),
                wheel=i + 1,
                kind=kind,
            )
    drift = np.hypot(*(run.trailer_centre - xy).T)
    return (
        volts,
        amps,
        lam,
        {
            "peak_voltage_V": float(np.max(np.abs(volts))),
            "peak_current_A": float(np.max(np.abs(amps))),
            "peak_traction_ratio": float(np.max(np.abs(lam) / lam_max)) if mu is not None else None,
            "open_loop_axle_deviation_m": float(np.max(drift)),
        },
    )
