"""Steering a trailer along its planned path, closed loop, on the kinematic and towing models.

:class:`TrailerSteering` treats the trailer as what it is for an omnidirectional robot — a
unicycle whose speed v and turn rate ω the robot sets directly by moving the hitch,
Ḣ = v e1(θ) + L ω e2(θ) — and tracks the axle path with the unicycle law of Kanayama et al.,
made valid in reverse by the |v_r| on the heading term (``docs/theory/following.md``
(F15)–(F17)). The robot's heading follows the plan's with a proportional correction. On the
towing dynamics the wanted robot twist becomes voltages as in the follower (F1): the plan's
feedforward (with the trailer in tow) plus a velocity loop.

:func:`steer_trailer` runs it at a control rate on
:func:`mecanum.trailers.simulate_trailer` (the robot's wheel rates held per period) or
:func:`mecanum.trailers.simulate_towing` (voltages held), restarting each period from the
state reached.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from mecanum.control.follower import scale_to_limit
from mecanum.control.trailer_path import TrailerPlan
from mecanum.errors import ConfigError

__all__ = ["TrailerFollowRun", "TrailerSteering", "steer_trailer"]


def _wrap(a: float) -> float:
    return math.remainder(a, 2.0 * math.pi)


class TrailerSteering:
    """The trailer-axle tracking controller of a :class:`TrailerPlan`.

    Parameters
    ----------
    plan : TrailerPlan
    path_frequency : float, default 4
        ω_s [1/m]: the lateral axle error decays along the path like a critically damped
        second-order system in arc length, e_y'' + 2 ζ ω_s e_y' + ω_s² e_y = 0 (F16).
    along_gain : float, default 3
        k_x [1/s] on the error along the trailer axis.
    heading_gain : float, default 5
        k_ψ [1/s] on the robot's heading error.
    velocity_gain : float, default 20
        K_v [1/s] of the robot's velocity loop (voltage drive).
    damping : float, default 1
    """

    def __init__(
        self,
        plan: TrailerPlan,
        *,
        path_frequency: float = 4.0,
        along_gain: float = 3.0,
        heading_gain: float = 5.0,
        velocity_gain: float = 20.0,
        damping: float = 1.0,
    ) -> None:
        for name, v in (
            ("path_frequency", path_frequency),
            ("along_gain", along_gain),
            ("heading_gain", heading_gain),
            ("velocity_gain", velocity_gain),
            ("damping", damping),
        ):
            if not (math.isfinite(v) and v >= 0):
                raise ConfigError(f"{name} must be >= 0, got {v}")
        self.plan = plan
        self.ky = path_frequency**2
        self.ktheta = 2.0 * damping * path_frequency
        self.kx = along_gain
        self.kpsi = heading_gain
        self.kv = velocity_gain
        self.L = plan.hitch_length
        self.hitch = np.asarray(plan.trailer.robot_hitch, dtype=float)
        robot = plan.robot
        self._model = self._drive = None
        if all(robot.motor_of(i) is not None for i in range(robot.n_wheels)) and robot.body:
            from mecanum.dynamics.reduced import DynamicModel
            from mecanum.motor import DriveGains

            self._model = DynamicModel(robot)
            self._drive = DriveGains.of(robot)
            self._J = self._model.kinematics.jacobian
            self._split = np.linalg.pinv(self._J.T)
            self.max_voltage = np.array(
                [robot.motor_of(i).nominal_voltage for i in range(robot.n_wheels)]
            )

    def axle(self, robot_pose, theta) -> np.ndarray:
        """T (2,) [m] from the robot pose and the trailer heading (the rod is rigid)."""
        x, y, psi = robot_pose
        c, s = math.cos(psi), math.sin(psi)
        hx, hy = self.hitch
        h = np.array([x + c * hx - s * hy, y + s * hx + c * hy])
        return h - self.L * np.array([math.cos(theta), math.sin(theta)])

    def twist(self, t: float, robot_pose, theta: float) -> np.ndarray:
        """The robot twist (vx, vy, ω) (3,), body frame, that steers the axle, (F15)–(F17)."""
        ref = self.plan.sample(t)
        axle = self.axle(robot_pose, theta)
        c, s = math.cos(theta), math.sin(theta)
        d = ref["axle"] - axle
        ex, ey = c * d[0] + s * d[1], -s * d[0] + c * d[1]
        eth = _wrap(ref["theta"] - theta)
        vr, wr = ref["speed"], ref["theta_rate"]
        v = vr * math.cos(eth) + self.kx * ex
        w = wr + vr * self.ky * ey + self.ktheta * abs(vr) * math.sin(eth)
        hitch_vel = v * np.array([c, s]) + self.L * w * np.array([-s, c])
        psi = float(robot_pose[2])
        psi_rate = ref["robot_velocity"][2] + self.kpsi * _wrap(ref["robot_pose"][2] - psi)
        cp, sp = math.cos(psi), math.sin(psi)
        hx, hy = self.hitch
        g_vel = hitch_vel - psi_rate * np.array([-sp * hx - cp * hy, cp * hx - sp * hy])
        return np.array([cp * g_vel[0] + sp * g_vel[1], -sp * g_vel[0] + cp * g_vel[1], psi_rate])

    def command(
        self, t: float, robot_pose, twist_body, theta: float, period: float = 0.02
    ) -> np.ndarray:
        """Motor voltages (n,) [V]: the plan's (trailer in tow) plus the velocity loop (F1).

        ``period`` [s] is the hold: the feedforward is the plan's at t + period/2 (F2).
        """
        if self._model is None:
            raise ConfigError("voltage steering needs [body] and motors in the robot file")
        nu_d = self.twist(t, robot_pose, theta)
        nu = np.asarray(twist_body, dtype=float)
        ref = self.plan.sample(t + 0.5 * period)
        vw = ref["robot_velocity"]
        pr = ref["robot_pose"][2]
        cr, sr = math.cos(pr), math.sin(pr)
        nu_ref = np.array([cr * vw[0] + sr * vw[1], -sr * vw[0] + cr * vw[1], vw[2]])
        u_ff = ref["voltages"] if ref["voltages"] is not None else np.zeros(self._J.shape[0])
        dtau = self._split @ (self._model.reduced_mass @ (self.kv * (nu_d - nu)))
        dtau = dtau + self._drive.c * (self._J @ (nu - nu_ref))
        return scale_to_limit(u_ff + dtau / self._drive.a, self.max_voltage)[0]


@dataclass(frozen=True)
class TrailerFollowRun:
    """A closed-loop trailer run at the control ticks.

    Attributes
    ----------
    t : ndarray (N,)
    model : str
        "kinematic" or "dynamic".
    robot_pose : ndarray (N, 3)
    theta, theta_ref : ndarray (N,)
    axle, axle_ref : ndarray (N, 2)
    voltages : ndarray (N, n) or None
        Dynamic runs: the voltages applied [V].
    figures : dict
        RMS and peak axle error [m] and trailer heading error [rad], peak voltage.
    """

    t: np.ndarray
    model: str
    robot_pose: np.ndarray
    theta: np.ndarray
    theta_ref: np.ndarray
    axle: np.ndarray
    axle_ref: np.ndarray
    voltages: np.ndarray | None
    figures: dict = field(default_factory=dict)

    @property
    def axle_error(self) -> np.ndarray:
        """|T − T_ref| (N,) [m]."""
        return np.hypot(*(self.axle - self.axle_ref).T)

    def columns(self) -> dict[str, np.ndarray]:
        """CSV columns (``docs/formats.md``)."""
        cols = {
            "t_s": self.t,
            "x_m": self.robot_pose[:, 0],
            "y_m": self.robot_pose[:, 1],
            "psi_rad": self.robot_pose[:, 2],
            "xT_m": self.axle[:, 0],
            "yT_m": self.axle[:, 1],
            "theta_rad": self.theta,
            "xT_ref_m": self.axle_ref[:, 0],
            "yT_ref_m": self.axle_ref[:, 1],
            "theta_ref_rad": self.theta_ref,
            "axle_error_m": self.axle_error,
        }
        if self.voltages is not None:
            for i in range(self.voltages.shape[1]):
                cols[f"U{i + 1}_V"] = self.voltages[:, i]
        return cols


def steer_trailer(
    steering: TrailerSteering,
    *,
    model: str = "dynamic",
    rate: float = 50.0,
    step: float = 0.01,
    settle: float = 0.5,
    initial_offset=(0.0, 0.0, 0.0),
    plant_robot=None,
    plant_trailer=None,
) -> TrailerFollowRun:
    """Steer the trailer along ``steering.plan`` closed loop at ``rate``.

    Parameters
    ----------
    steering : TrailerSteering
    model : {"kinematic", "dynamic"}
        :func:`~mecanum.trailers.simulate_trailer` driven by the robot's wheel rates, or
        :func:`~mecanum.trailers.simulate_towing` driven by voltages (needs the masses).
    rate : float
        Control rate [Hz].
    step : float
        RK4 step [s] within a period.
    settle : float
        Time after the plan's end [s].
    initial_offset : 3 floats
        (dx, dy, dψ) added to the robot's planned start pose (the trailer starts at the
        plan's heading): a start off the path.
    plant_robot, plant_trailer : RobotSpec, TrailerSpec, optional
        What the run simulates, when it differs from the plan's (model error, e.g.
        :func:`~mecanum.control.plant.perturbed` and a heavier trailer); the hitch geometry
        must be the plan's.
    """
    from mecanum.trailers import simulate_towing, simulate_trailer

    if model not in ("kinematic", "dynamic"):
        raise ConfigError(f"model must be 'kinematic' or 'dynamic', got {model!r}")
    if not (math.isfinite(rate) and rate > 0):
        raise ConfigError(f"rate must be > 0 Hz, got {rate}")
    plan = steering.plan
    robot = plan.robot if plant_robot is None else plant_robot
    trailer = plan.trailer if plant_trailer is None else plant_trailer
    if (trailer.rod_length, trailer.trailer_hitch, tuple(trailer.robot_hitch)) != (
        plan.trailer.rod_length,
        plan.trailer.trailer_hitch,
        tuple(plan.trailer.robot_hitch),
    ):
        raise ConfigError("the plant trailer must have the plan's rod length and hitches")
    period = 1.0 / rate
    count = math.floor((plan.t[-1] + settle - plan.t[0]) / period + 1e-9)
    ticks = plan.t[0] + period * np.arange(count + 1)
    pose = plan.robot_pose[0] + np.asarray(initial_offset, dtype=float)
    theta = float(plan.theta[0])
    vel = np.zeros(3)
    n = robot.n_wheels
    poses, thetas = np.empty((ticks.size, 3)), np.empty(ticks.size)
    volts = np.empty((ticks.size, n)) if model == "dynamic" else None
    J = None
    if model == "kinematic":
        from mecanum.kinematics import KinematicModel

        J = KinematicModel.of(robot).jacobian
    known = tuple(range(3))
    for k, tk in enumerate(ticks):
        poses[k], thetas[k] = pose, theta
        t0, t1 = float(tk), float(tk + period)
        if model == "kinematic":
            rates = J @ steering.twist(t0, pose, theta)
            if k + 1 == ticks.size:
                break
            run = simulate_trailer(
                robot,
                trailer,
                [lambda t, r=r: r for r in rates[:3]],
                known=known,
                t_start=t0,
                t_end=t1,
                dt=period,
                initial_pose=pose,
                theta0=theta,
                method="rk4",
                step=step,
            )
        else:
            c, s = math.cos(pose[2]), math.sin(pose[2])
            nu = np.array([c * vel[0] + s * vel[1], -s * vel[0] + c * vel[1], vel[2]])
            u = steering.command(t0, pose, nu, theta, period)
            volts[k] = u
            if k + 1 == ticks.size:
                break
            run = simulate_towing(
                robot,
                trailer,
                voltages=[lambda t, v=v: v for v in u],
                t_start=t0,
                t_end=t1,
                dt=period,
                initial_pose=pose,
                theta0=theta,
                initial_velocity_world=vel,
                method="rk4",
                step=step,
            )
            vel = run.velocity_world[-1].copy()
        pose, theta = run.pose[-1].copy(), float(run.theta[-1])
    axle = np.array([steering.axle(p, th) for p, th in zip(poses, thetas, strict=True)])
    axle_ref = np.stack([np.interp(ticks, plan.t, plan.axle[:, j]) for j in range(2)], 1)
    theta_ref = np.interp(ticks, plan.t, plan.theta)
    err = np.hypot(*(axle - axle_ref).T)
    keep = ticks <= plan.t[-1] + 1e-12
    dth = np.remainder(thetas - theta_ref + np.pi, 2 * np.pi) - np.pi
    figures = {
        "rms_axle_error_m": float(np.sqrt(np.mean(err[keep] ** 2))),
        "max_axle_error_m": float(np.max(err[keep])),
        "rms_trailer_heading_error_rad": float(np.sqrt(np.mean(dth[keep] ** 2))),
        "max_trailer_heading_error_rad": float(np.max(np.abs(dth[keep]))),
        "final_axle_error_m": float(err[-1]),
    }
    if volts is not None:
        figures["peak_voltage_V"] = float(np.max(np.abs(volts)))
    return TrailerFollowRun(
        t=ticks,
        model=model,
        robot_pose=poses,
        theta=thetas,
        theta_ref=theta_ref,
        axle=axle,
        axle_ref=axle_ref,
        voltages=volts,
        figures=figures,
    )
