"""The follow job: a planned trajectory followed closed loop, or a trailer steered along a path.

:class:`FollowJob` (``mecanum follow``) has two modes. With ``plan`` (a contract CSV) the
:class:`~mecanum.control.TrajectoryFollower` drives a plant that differs from the robot file
(model error, sensor noise, wheel slip) at the control rate — the dynamic model or the MuJoCo
roller testbed — and the result is the tracking error over time. With ``trailer`` and an
axle path (expressions in t) the robot motion that puts the axle on the path is derived (or
the path refused, saying where) and the axle steered along it on the kinematic or the towing
model.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from mecanum.jobs._inputs import expression_problems, finite, nonfinite_problems, parse
from mecanum.jobs.base import JobInputError, JobResult, Naming, Problem, literal
from mecanum.jobs.bases import RobotJob
from mecanum.jobs.summary import fmt

__all__ = ["FollowJob"]

_SECONDS = {"unit": "s"}
_MODELS = {"plan": ("dynamic", "testbed"), "trailer": ("dynamic", "kinematic")}
_FEEDFORWARD = ("auto", "plan", "inverse-dynamics", "none")


@dataclass(frozen=True, kw_only=True)
class FollowJob(RobotJob):
    """Closed-loop following (``mecanum follow``).

    Parameters
    ----------
    robot, robot_source
        The robot file the controller is designed on (:class:`~mecanum.jobs.bases.RobotJob`).
    plan : str, optional
        Path of the contract CSV to follow (``mecanum plan`` / ``allocate --out``).
    trailer, trailer_source : TrailerSpec, str, optional
        Trailer mode: the trailer (conventional wheels, fixed joint, with masses for the
        dynamic model) and where it came from.
    axle_x, axle_y : str, optional
        Trailer mode: the axle path T(t) [m], expressions in t.
    t_end : float, optional
        Trailer mode: the path's end time [s].
    reverse : bool
        Trailer mode: push the trailer backwards.
    heading : {"aligned", "fixed"}
        Trailer mode: the robot's heading follows the trailer or stays.
    model : str, optional
        ``dynamic`` (default) or ``testbed`` with a plan; ``dynamic`` or ``kinematic`` for a
        trailer.
    rate : float, default 50
        Control rate [Hz].
    step : float, optional
        RK4 step [s] between ticks; default 1 ms (plan) or 10 ms (trailer).
    settle : float, default 0.5
        Run on after the plan's end [s].
    mass_error, radius_error, motor_error, resistance_error : float, default 1
        The plant's factors (:class:`~mecanum.control.ModelError`; ``motor_error`` scales
        k_t and k_e).
    noise : bool, default True
        Sensor noise (:class:`~mecanum.control.SensorNoise` defaults); ``seed`` seeds it.
    mu : float, optional
        The plant's friction coefficient; default the robot file's.
    slip : bool, default True
        Wheels may slip where traction runs out (False: rigid rolling).
    frequency : tuple of 3 floats, optional
        The follower's ω_n of x, y, ψ [rad/s] (:class:`~mecanum.control.FollowerGains`).
    damping : float, default 1
    max_voltage : float, optional
        The follower's voltage limit [V]; default the motors' nominal voltage.
    feedforward : str, default "auto"
    """

    kind = "follow"
    command = "follow"

    plan: str | None = None
    trailer: Any = None
    trailer_source: str = ""
    axle_x: str | None = None
    axle_y: str | None = None
    t_end: float | None = field(default=None, metadata=_SECONDS)
    reverse: bool = False
    heading: str = "aligned"
    model: str | None = None
    rate: float = 50.0
    step: float | None = field(default=None, metadata=_SECONDS)
    settle: float = field(default=0.5, metadata=_SECONDS)
    mass_error: float = 1.0
    radius_error: float = 1.0
    motor_error: float = 1.0
    resistance_error: float = 1.0
    noise: bool = True
    seed: float = 0.0
    mu: float | None = None
    slip: bool = True
    frequency: tuple[float, ...] | None = None
    damping: float = 1.0
    max_voltage: float | None = None
    feedforward: str = "auto"

    @property
    def mode(self) -> str:
        """``"plan"`` or ``"trailer"``."""
        return "plan" if self.plan is not None else "trailer"

    def problems(self) -> list[Problem]:
        """The mode, the model, the numbers, the robot's motors and mass."""
        found = self.robot_problems() + nonfinite_problems(self)
        trailer_mode = any(v is not None for v in (self.trailer, self.axle_x, self.axle_y))
        if (self.plan is not None) == trailer_mode:
            found.append(
                Problem.about(
                    "give either {plan} (a planned trajectory) or {trailer} with {axle_x}, "
                    "{axle_y} and {t_end} (a trailer path)"
                )
            )
            return found
        if trailer_mode:
            for name in ("axle_x", "axle_y"):
                text = getattr(self, name)
                if text is None:
                    found.append(Problem.about(f"{{{name}}} is required with {{trailer}}"))
                else:
                    found += expression_problems(text, f"{{{name}}}")
            if self.t_end is None:
                found.append(Problem.about("{t_end} is required with {trailer}"))
            elif finite(self.t_end) and not self.t_end > 0:
                found.append(Problem.about("{t_end} must be > 0 s, got {t_end!v}", self))
            if self.heading not in ("aligned", "fixed"):
                found.append(
                    Problem.about("{heading} must be 'aligned' or 'fixed', got {heading!v}", self)
                )
        models = _MODELS[self.mode]
        if self.model is not None and self.model not in models:
            found.append(
                Problem.about(
                    f"{{model}} must be {' or '.join(repr(m) for m in models)} here, got "
                    "{model!v}",
                    self,
                )
            )
        for name in (
            "rate",
            "settle",
            "mass_error",
            "radius_error",
            "motor_error",
            "resistance_error",
            "damping",
            "step",
            "mu",
            "max_voltage",
        ):
            value = getattr(self, name)
            if value is None or not finite(value):
                continue
            if not (value >= 0 if name in ("settle", "damping") else value > 0):
                bound = ">= 0" if name in ("settle", "damping") else "> 0"
                found.append(Problem.about(f"{{{name}}} must be {bound}, got {{{name}!v}}", self))
        if self.frequency is not None and (
            len(self.frequency) != 3 or not all(finite(f) and f >= 0 for f in self.frequency)
        ):
            found.append(
                Problem.about("{frequency} needs three natural frequencies >= 0 rad/s (x, y, psi)")
            )
        if self.feedforward not in _FEEDFORWARD:
            found.append(
                Problem.about(
                    "{feedforward} must be one of " + ", ".join(_FEEDFORWARD) + ", got "
                    "{feedforward!v}",
                    self,
                )
            )
        if finite(self.seed) and not (self.seed == int(self.seed) and self.seed >= 0):
            found.append(Problem.about("{seed} must be a whole number >= 0, got {seed!v}", self))
        robot = self.robot
        if robot is not None:
            if robot.body is None:
                found.append(
                    Problem.about("{robot}: following needs [body] (mass_kg, inertia_kg_m2)")
                )
            missing = [robot.wheels[i].name for i in robot.wheels_without_motor()]
            if missing:
                found.append(
                    Problem.about(
                        "{robot}: following drives motors; wheels "
                        + literal(", ".join(missing))
                        + " have none (add [motor])"
                    )
                )
        return found

    def _run(self, naming: Naming) -> JobResult:
        if self.mode == "plan":
            return _follow_plan(self, naming)
        return _steer_trailer(self, naming)


# -- the two modes, outside the class (each a page of its own) --------------------------------


def _plant_robot(job: FollowJob):
    from mecanum.control import ModelError, perturbed

    return perturbed(
        job.robot,
        ModelError(
            mass=job.mass_error,
            wheel_radius=job.radius_error,
            torque_constant=job.motor_error,
            back_emf_constant=job.motor_error,
            resistance=job.resistance_error,
        ),
    )


def _error_sidecar(job: FollowJob) -> dict[str, float]:
    return {
        "mass": job.mass_error,
        "wheel_radius": job.radius_error,
        "torque_constant": job.motor_error,
        "back_emf_constant": job.motor_error,
        "resistance": job.resistance_error,
    }


def _follow_plan(job: FollowJob, naming: Naming) -> JobResult:
    from mecanum.control import (
        FollowerGains,
        PlannedTrajectory,
        SensorNoise,
        SlipPlant,
        TrajectoryFollower,
        follow,
        follow_on_testbed,
    )
    from mecanum.errors import InputError

    try:
        plan = PlannedTrajectory.from_csv(job.plan, job.robot.n_wheels)
        gains = (
            FollowerGains()
            if job.frequency is None
            else FollowerGains(tuple(job.frequency), job.damping)
        )
        if job.frequency is None and job.damping != 1.0:
            gains = FollowerGains(damping=job.damping)
        follower = TrajectoryFollower(
            job.robot,
            plan,
            gains=gains,
            max_voltage=job.max_voltage,
            feedforward=job.feedforward,
            rate=job.rate,
        )
    except InputError as exc:
        raise JobInputError(
            [
                Problem("{plan}: " + literal(line))
                if not str(line).startswith(str(job.plan))
                else Problem(literal(line))
                for line in str(exc).splitlines()
            ],
            naming,
        ) from None
    plant_robot = _plant_robot(job)
    noise = SensorNoise() if job.noise else None
    model = job.model or "dynamic"
    if model == "testbed":
        try:
            run = follow_on_testbed(
                follower,
                plant_robot,
                plan,
                rate=job.rate,
                settle=job.settle,
                noise=noise,
                seed=int(job.seed),
                friction_coefficient=job.mu,
            )
        except ImportError as exc:
            raise JobInputError([Problem("testbed: " + literal(str(exc)))], naming) from None
    else:
        plant = SlipPlant(plant_robot, friction_coefficient=job.mu, slip=job.slip)
        run = follow(
            follower,
            plant,
            plan,
            rate=job.rate,
            step=job.step or 1e-3,
            settle=job.settle,
            noise=noise,
            seed=int(job.seed),
        )
    fig = run.figures
    sidecar = {
        **job.start_sidecar(),
        "plan": job.plan,
        "plan_duration_s": plan.t_end - plan.t_start,
        "plant": {
            "model": model,
            "model_error": _error_sidecar(job),
            "slip": job.slip if model == "dynamic" else "mujoco contacts",
            **run.settings,
        },
        "controller": {
            "natural_frequency_rad_s": list(follower.gains.kp**0.5),
            "damping": follower.gains.damping,
            "rate_Hz": job.rate,
            "feedforward": "plan voltages" if follower.use_plan_voltages else job.feedforward,
            "max_voltage_V": list(follower.max_voltage),
        },
        "tracking": fig,
        "slipping_fraction": float(run.slipping.any(axis=1).mean()),
    }
    summary = (
        f"followed {literal(str(job.plan))} at {fmt(job.rate)} Hz on the {model} plant: "
        f"position error RMS {fmt(fig['rms_position_error_m'] * 1e3)} mm (max "
        f"{fmt(fig['max_position_error_m'] * 1e3)} mm), heading RMS "
        f"{fmt(fig['rms_heading_error_rad'] * 1e3)} mrad (max "
        f"{fmt(fig['max_heading_error_rad'] * 1e3)} mrad); at the voltage limit "
        f"{fmt(100 * fig.get('saturated_fraction', 0.0))} % of the ticks, a wheel slipping "
        f"{fmt(100 * sidecar['slipping_fraction'])} %",
    )
    return JobResult(job=job, value=run, columns=run.columns(), sidecar=sidecar, summary=summary)


def _steer_trailer(job: FollowJob, naming: Naming) -> JobResult:
    from mecanum.control import TrailerSteering, plan_trailer_path, steer_trailer
    from mecanum.errors import InputError
    from mecanum.trajectory import ExpressionTrajectory

    x = parse(job.axle_x, naming("{axle_x}"))
    y = parse(job.axle_y, naming("{axle_y}"))
    model = job.model or "dynamic"
    try:
        plan = plan_trailer_path(
            job.robot,
            job.trailer,
            ExpressionTrajectory(x, y),
            t_end=job.t_end,
            dt=0.02,
            reverse=job.reverse,
            heading=job.heading,
            max_voltage=job.max_voltage,
            friction_coefficient=job.mu,
            limits=model == "dynamic" or job.trailer.mass is not None,
        )
    except InputError as exc:
        raise JobInputError(
            [Problem("{trailer}: " + literal(line)) for line in str(exc).splitlines()], naming
        ) from None
    steering = TrailerSteering(plan)
    plant_robot = _plant_robot(job)
    run = steer_trailer(
        steering,
        model=model,
        rate=job.rate,
        step=job.step or 0.01,
        settle=job.settle,
        plant_robot=plant_robot,
    )
    fig = run.figures
    sidecar = {
        **job.start_sidecar(),
        "trailer_source": job.trailer_source,
        "axle_path": {
            "x": job.axle_x,
            "y": job.axle_y,
            "t_end_s": job.t_end,
            "direction": "reverse" if job.reverse else "forward",
            "heading": job.heading,
        },
        "plan_checks": plan.checks,
        "plant": {
            "model": model,
            "model_error": _error_sidecar(job),
            "rate_Hz": job.rate,
            "step_s": job.step or 0.01,
        },
        "tracking": fig,
    }
    way = "reversed" if job.reverse else "towed"
    summary = (
        f"trailer {way} along the path on the {model} model at {fmt(job.rate)} Hz: axle "
        f"error RMS {fmt(fig['rms_axle_error_m'] * 1e3)} mm (max "
        f"{fmt(fig['max_axle_error_m'] * 1e3)} mm), trailer heading RMS "
        f"{fmt(fig['rms_trailer_heading_error_rad'] * 1e3)} mrad; largest curvature "
        f"{fmt(plan.checks['max_curvature_1_m'])} 1/m",
    )
    return JobResult(job=job, value=run, columns=run.columns(), sidecar=sidecar, summary=summary)
