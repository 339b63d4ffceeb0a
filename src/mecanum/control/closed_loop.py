"""Closed-loop runs: a controller called at its rate, the plant integrated between the calls.

:func:`follow` samples the plant (with sensor noise), asks the controller for voltages,
holds them for one period and integrates the plant over it by fixed-step RK4
(:func:`mecanum.integrate.solve`). Any object with ``command(t, pose, twist_body)`` → (n,)
volts is a controller: :class:`~mecanum.control.follower.TrajectoryFollower`, or WPILib's
HolonomicDriveController behind an adapter (the benchmark's). :class:`FollowRun` carries the
tracking error over time and its figures.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from mecanum.control.plant import SensorNoise, SlipPlant
from mecanum.control.reference import PlannedTrajectory
from mecanum.errors import ConfigError, SimulationError

__all__ = ["FollowRun", "follow", "tracking_figures"]


@dataclass(frozen=True)
class FollowRun:
    """A closed-loop run sampled at the control ticks (time-major arrays).

    Attributes
    ----------
    t : ndarray (N,)
        Tick times [s].
    pose, twist_body : ndarray (N, 3)
        The plant's true pose (x, y, ψ) and body twist.
    reference : ndarray (N, 3)
        The planned pose at t.
    voltages : ndarray (N, n)
        The voltages applied over [t_k, t_k+1) (after the supply's clip) [V].
    commanded : ndarray (N, n)
        What the controller asked for [V].
    wheel_rates, currents, traction, slip_speed : ndarray (N, n)
        φ̇ [rad/s], I [A], λ [N] (ground force along the roller axis), slip speed [m/s].
    slipping : ndarray (N, n) of bool
        Wheels at the friction limit.
    figures : dict
        :func:`tracking_figures` of the run.
    settings : dict
        JSON-ready settings: rate, step, noise, seed, friction.
    """

    t: np.ndarray
    pose: np.ndarray
    twist_body: np.ndarray
    reference: np.ndarray
    voltages: np.ndarray
    commanded: np.ndarray
    wheel_rates: np.ndarray
    currents: np.ndarray
    traction: np.ndarray
    slip_speed: np.ndarray
    slipping: np.ndarray
    figures: dict = field(default_factory=dict)
    settings: dict = field(default_factory=dict)

    @property
    def position_error(self) -> np.ndarray:
        """|p − p_ref| (N,) [m]."""
        return np.hypot(*(self.pose[:, :2] - self.reference[:, :2]).T)

    @property
    def heading_error(self) -> np.ndarray:
        """ψ − ψ_ref wrapped to (−π, π] (N,) [rad]."""
        return np.remainder(self.pose[:, 2] - self.reference[:, 2] + np.pi, 2 * np.pi) - np.pi

    def columns(self) -> dict[str, np.ndarray]:
        """The CSV columns (``docs/formats.md``, ``mecanum follow``)."""
        n = self.voltages.shape[1]
        cols = {
            "t_s": self.t,
            "x_m": self.pose[:, 0],
            "y_m": self.pose[:, 1],
            "psi_rad": self.pose[:, 2],
            "x_ref_m": self.reference[:, 0],
            "y_ref_m": self.reference[:, 1],
            "psi_ref_rad": self.reference[:, 2],
            "position_error_m": self.position_error,
            "heading_error_rad": self.heading_error,
            "vx_m_s": self.twist_body[:, 0],
            "vy_m_s": self.twist_body[:, 1],
            "omega_rad_s": self.twist_body[:, 2],
        }
        for name, a in (
            ("phidot{}_rad_s", self.wheel_rates),
            ("U{}_V", self.voltages),
            ("I{}_A", self.currents),
            ("lambda{}_N", self.traction),
            ("slip{}_m_s", self.slip_speed),
        ):
            for i in range(n):
                cols[name.format(i + 1)] = a[:, i]
        return cols


def tracking_figures(t, pose, reference, voltages=None, limit=None, t_end=None) -> dict:
    """RMS and peak position [m] and heading [rad] errors; the share of saturated ticks.

    Measured over the ticks up to ``t_end`` (the plan's end; default all ticks) and, as
    ``final_*``, at the last tick.
    """
    keep = np.ones(t.size, dtype=bool) if t_end is None else t <= t_end + 1e-12
    dp = np.hypot(*(pose[:, :2] - reference[:, :2]).T)
    dh = np.remainder(pose[:, 2] - reference[:, 2] + np.pi, 2 * np.pi) - np.pi
    out = {
        "rms_position_error_m": float(np.sqrt(np.mean(dp[keep] ** 2))),
        "max_position_error_m": float(np.max(dp[keep])),
        "rms_heading_error_rad": float(np.sqrt(np.mean(dh[keep] ** 2))),
        "max_heading_error_rad": float(np.max(np.abs(dh[keep]))),
        "final_position_error_m": float(dp[-1]),
        "final_heading_error_rad": float(abs(dh[-1])),
    }
    if voltages is not None and limit is not None:
        at = np.max(np.abs(voltages) / limit, axis=1) >= 1.0 - 1e-9
        out["saturated_fraction"] = float(np.mean(at[keep]))
    return out


def follow(
    controller,
    plant: SlipPlant,
    plan: PlannedTrajectory,
    *,
    rate: float = 50.0,
    step: float = 1e-3,
    t_end: float | None = None,
    settle: float = 0.5,
    noise: SensorNoise | None = None,
    seed: int = 0,
    initial_pose=None,
) -> FollowRun:
    """Run ``controller`` on ``plant`` along ``plan``, closed loop at ``rate``.

    Parameters
    ----------
    controller : object with ``command(t, pose, twist_body)`` → ndarray (n,) [V]
    plant : SlipPlant
    plan : PlannedTrajectory
        For the reference pose of the error (the controller has its own copy).
    rate : float, default 50
        Control rate [Hz]; voltages are held between the ticks.
    step : float, default 1e-3
        Largest RK4 step [s] between ticks (a whole number of steps per period).
    t_end : float, optional
        End [s]; default the plan's end plus ``settle``.
    noise : SensorNoise, optional
        Measurement noise; None measures exactly.
    seed : int
        Seeds the noise.
    initial_pose : 3 floats, optional
        Default the plan's first pose (at rest).

    Raises
    ------
    ConfigError
        A rate or step that is not > 0.
    SimulationError
        If the plant's state becomes non-finite (``t`` and ``state`` say where).
    """
    from mecanum.integrate import RK4, FiniteDerivative, solve

    if not (math.isfinite(rate) and rate > 0):
        raise ConfigError(f"rate must be > 0 Hz, got {rate}")
    if not (math.isfinite(step) and step > 0):
        raise ConfigError(f"step must be > 0 s, got {step}")
    period = 1.0 / rate
    end = plan.t_end + settle if t_end is None else float(t_end)
    ticks = plan.t_start + period * np.arange(math.floor((end - plan.t_start) / period + 1e-9) + 1)
    n = plant.n
    rng = np.random.default_rng(seed)
    pose0 = plan.pose[0] if initial_pose is None else np.asarray(initial_pose, dtype=float)
    y = plant.initial_state(pose0)
    rows = {
        k: np.empty((ticks.size, w))
        for k, w in (
            ("pose", 3),
            ("twist", 3),
            ("u", n),
            ("cmd", n),
            ("rates", n),
            ("amps", n),
            ("lam", n),
            ("slip", n),
        )
    }
    slipping = np.zeros((ticks.size, n), dtype=bool)
    solver = RK4(step)
    for k, tk in enumerate(ticks):
        pose, nu = y[:3].copy(), y[3 + n : 6 + n].copy()
        if noise is not None:
            m_pose, m_nu = noise.measure(rng, pose, nu)
        else:
            m_pose, m_nu = pose, nu
        cmd = np.asarray(controller.command(float(tk), m_pose, m_nu), dtype=float)
        u = plant.clip(cmd)
        out = plant.outputs(y, u)
        rows["pose"][k], rows["twist"][k], rows["u"][k], rows["cmd"][k] = pose, nu, u, cmd
        rows["rates"][k], rows["amps"][k] = y[6 + n :], out["currents"]
        rows["lam"][k], rows["slip"][k] = out["traction"], out["slip_speed"]
        slipping[k] = out["slipping"]
        if k + 1 < ticks.size:
            sol = solve(
                plant.rhs,
                y,
                np.array([tk, ticks[k + 1]]),
                solver=solver,
                args=(u,),
                guards=(FiniteDerivative(),),
            )
            y = sol.y[-1]
            if not np.all(np.isfinite(y)):
                raise SimulationError(
                    f"the plant's state became non-finite at t = {ticks[k + 1]:.6g} s",
                    t=float(ticks[k + 1]),
                    state=pose,
                    kind="non-finite",
                )
    reference = plan.poses_at(ticks)
    figures = tracking_figures(
        ticks, rows["pose"], reference, rows["u"], plant.max_voltage, t_end=plan.t_end
    )
    settings = {
        "rate_Hz": rate,
        "step_s": step,
        "t_end_s": float(ticks[-1]),
        "noise": None if noise is None else {"pose": list(noise.pose), "twist": list(noise.twist)},
        "seed": seed,
        "friction_coefficient": plant.friction_coefficient,
        "relaxation_s": plant.relaxation,
    }
    return FollowRun(
        t=ticks,
        pose=rows["pose"],
        twist_body=rows["twist"],
        reference=reference,
        voltages=rows["u"],
        commanded=rows["cmd"],
        wheel_rates=rows["rates"],
        currents=rows["amps"],
        traction=rows["lam"],
        slip_speed=rows["slip"],
        slipping=slipping,
        figures=figures,
        settings=settings,
    )
