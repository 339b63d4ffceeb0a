"""Following benchmark: the tracking controller and WPILib's HolonomicDriveController on the
same plant in the same run, and a trailer reversed along an S-path.

The plans are aggressive rest-to-rest moves through (0, 0, 0) → (2, 1, π/2) → (4, 0, 0)
(x = 4 s, y = sin(π s), ψ = π/2 sin(π s), s a quintic time law), slowed by the allocation to
the smallest duration that meets the competition robot's limits at 12 V and at 10.8 V
(``mecanum allocate --scale-to-limits``: the contract CSV that ``mecanum plan`` writes too).
The plant: +10 % mass, sensor noise (σ 1 mm, 2 mrad, 0.01 m/s), wheels that slip beyond
μ N_i; both controllers at 50 Hz. Targets (issue 15): the 10.8 V plan ≤ 8 mm RMS and ≤ 10
mrad, the 12 V plan ≤ 15 mm; the trailer ≤ 1 cm RMS on the towing dynamics.

WPILib's controller outputs chassis speeds; here they become voltages the way FRC code
does — MecanumDriveKinematics to wheel speeds, SimpleMotorFeedforward (kV from the motor's
back-EMF, kA from the nominal mass) plus a per-wheel velocity P loop. Runs with the others
(``mecanum bench``) or alone: ``python -m mecanum.benchmarks.following [--quick] [--json]``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import tempfile
import time

import numpy as np

from mecanum.benchmarks import Result, Row, benchmark
from mecanum.geometry import preset

#: ω_n of WPILib's x/y PID (kP = 5 /s) and its heading controller (kP = 8 /s, profile 6 rad/s,
#: 30 rad/s²): stiff gains for the FRC examples' style, tuned here so that it neither rings
#: nor saturates on the gentle plan.
WPILIB_XY_KP = 5.0
WPILIB_THETA_KP = 8.0
WPILIB_THETA_LIMITS = (6.0, 30.0)
#: Per-wheel velocity loop of the WPILib setup [V per rad/s].
WPILIB_WHEEL_KP = 0.3

PLAN_T = 2.0  # the move before slowing down [s]


def _time_law(T: float) -> str:
    return f"(10*(t/{T})**3-15*(t/{T})**4+6*(t/{T})**5)"


def make_plan(directory: str, max_voltage: float, name: str) -> str:
    """The contract CSV of the benchmark move at ``max_voltage``, slowed to the limits."""
    from mecanum.jobs import AllocateJob, write_result

    s = _time_law(PLAN_T)
    job = AllocateJob(
        robot=preset("competition"),
        robot_source="competition",
        x=f"4*{s}",
        y=f"sin(pi*{s})",
        psi=f"pi/2*sin(pi*{s})",
        t_end=PLAN_T,
        dt=0.01,
        objective="voltage",
        max_voltage=max_voltage,
        scale_to_limits=True,
        compare=False,
    )
    path = os.path.join(directory, name)
    write_result(job.run(), path, command=["benchmark"])
    return path


class WPILibFollower:
    """WPILib's HolonomicDriveController behind ``command(t, pose, twist_body)`` → volts."""

    def __init__(self, robot, plan, rate: float = 50.0) -> None:
        import wpimath.controller as wc
        import wpimath.geometry as wg
        import wpimath.kinematics as wk
        import wpimath.trajectory as wt

        from mecanum.dynamics.reduced import DynamicModel
        from mecanum.motor import DriveGains

        self._wg, self._wk = wg, wk
        period = 1.0 / rate
        theta = wc.ProfiledPIDControllerRadians(
            WPILIB_THETA_KP,
            0.0,
            0.0,
            wt.TrapezoidProfileRadians.Constraints(*WPILIB_THETA_LIMITS),
            period,
        )
        theta.enableContinuousInput(-math.pi, math.pi)
        self.hdc = wc.HolonomicDriveController(
            wc.PIDController(WPILIB_XY_KP, 0, 0, period),
            wc.PIDController(WPILIB_XY_KP, 0, 0, period),
            theta,
        )
        self.kin = wk.MecanumDriveKinematics(*(wg.Translation2d(w.x, w.y) for w in robot.wheels))
        drive = DriveGains.of(robot)
        model = DynamicModel(robot)
        self.radius = np.array([w.radius for w in robot.wheels])
        self.kv = drive.c / drive.a  # V per rad/s: back-EMF
        n = robot.n_wheels
        self.ka = (model.mass.mass * self.radius**2 / n + model.mass.spin_inertia) / drive.a
        self.kp = WPILIB_WHEEL_KP
        self.plan = plan
        self.period = period
        self.limit = np.array([robot.motor_of(i).nominal_voltage for i in range(n)])
        self.last = None
        self._J = model.kinematics.jacobian

    def command(self, t, pose, twist_body):
        wg = self._wg
        ref = self.plan.sample(t)
        v = ref.velocity_world
        speed = math.hypot(v[0], v[1])
        direction = math.atan2(v[1], v[0]) if speed > 1e-9 else 0.0
        target = wg.Pose2d(ref.pose[0], ref.pose[1], wg.Rotation2d(direction))
        current = wg.Pose2d(float(pose[0]), float(pose[1]), wg.Rotation2d(float(pose[2])))
        cs = self.hdc.calculate(current, target, speed, wg.Rotation2d(ref.pose[2]))
        ws = self.kin.toWheelSpeeds(cs)
        rates = np.array([ws.frontLeft, ws.frontRight, ws.rearLeft, ws.rearRight]) / self.radius
        accel = np.zeros_like(rates) if self.last is None else (rates - self.last) / self.period
        self.last = rates
        measured = self._J @ np.asarray(twist_body, dtype=float)
        volts = self.kv * rates + self.ka * accel + self.kp * (rates - measured)
        return np.clip(volts, -self.limit, self.limit)


def _figures(run) -> dict:
    f = run.figures
    return {
        "rms_mm": f["rms_position_error_m"] * 1e3,
        "max_mm": f["max_position_error_m"] * 1e3,
        "rms_mrad": f["rms_heading_error_rad"] * 1e3,
        "max_mrad": f["max_heading_error_rad"] * 1e3,
    }


def trailer_case(quick: bool):
    """The 0.6 m trailer reversed along an S of curvature up to 3.2 1/m."""
    import dataclasses

    from mecanum.control import (
        ModelError,
        TrailerSteering,
        perturbed,
        plan_trailer_path,
        steer_trailer,
    )
    from mecanum.trailers import TrailerSpec
    from mecanum.trajectory import ExpressionTrajectory

    robot = preset("competition")
    trailer = TrailerSpec(
        rod_length=0.6,
        half_track=0.2,
        wheel_radius=0.05,
        wheel_type="conventional",
        joint="fixed",
        robot_hitch=(-0.3, 0.0),
        mass=5.0,
        inertia=0.15,
    )
    T = 10.0
    s = _time_law(T)
    path = ExpressionTrajectory(f"-2*{s}", f"0.324*sin(2*pi*{s})")
    plan = plan_trailer_path(robot, trailer, path, t_end=T, dt=0.02, reverse=True, step=0.02)
    steering = TrailerSteering(plan)
    plant = perturbed(robot, ModelError(mass=1.1))
    heavy = dataclasses.replace(trailer, mass=6.0, inertia=0.18)
    t0 = time.perf_counter()
    dyn = steer_trailer(
        steering,
        model="dynamic",
        plant_robot=plant,
        plant_trailer=heavy,
        step=0.02 if quick else 0.01,
    )
    t_dyn = time.perf_counter() - t0
    kin = steer_trailer(steering, model="kinematic", rate=50.0, step=0.02)
    fast = ExpressionTrajectory(f"-2*{_time_law(2.0)}", f"0.324*sin(2*pi*{_time_law(2.0)})")
    try:
        plan_trailer_path(robot, trailer, fast, t_end=2.0, dt=0.02, reverse=True, step=0.02)
        refusal = "accepted"
    except Exception as exc:  # the refusal is the result
        refusal = str(exc)
    return plan, dyn, kin, t_dyn, refusal


@benchmark
def following(quick: bool) -> Result:
    """Tracking error of the follower and of WPILib's controller; the trailer S-path."""
    from mecanum.control import (
        ModelError,
        SensorNoise,
        SlipPlant,
        TrajectoryFollower,
        follow,
        follow_on_testbed,
        perturbed,
    )

    robot = preset("competition")
    plant_robot = perturbed(robot, ModelError(mass=1.1))
    rows, metrics, notes = [], {}, []
    with tempfile.TemporaryDirectory() as tmp:
        plans = {
            "10.8 V": make_plan(tmp, 10.8, "p108.csv"),
            "12 V": make_plan(tmp, 12.0, "p12.csv"),
        }
        for label, path in plans.items():
            key = label.replace(" ", "").replace(".", "")
            ours = TrajectoryFollower.from_csv(robot, path)
            t0 = time.perf_counter()
            run = follow(ours, SlipPlant(plant_robot), ours.plan, noise=SensorNoise(), seed=1)
            elapsed = time.perf_counter() - t0
            f = _figures(run)
            dur = ours.plan.t_end
            rows += [
                Row(
                    f"{label} plan ({dur:.3f} s): mecanum follower, RMS position error",
                    f["rms_mm"],
                    "mm",
                    f"max {f['max_mm']:.3g} mm; heading RMS "
                    f"{f['rms_mrad']:.3g} mrad, max {f['max_mrad']:.3g} mrad; "
                    f"saturated {100 * run.figures['saturated_fraction']:.3g} % of ticks",
                ),
            ]
            metrics.update(
                {
                    f"follow_{key}_rms_mm": f["rms_mm"],
                    f"follow_{key}_rms_heading_mrad": f["rms_mrad"],
                    f"follow_{key}_plan_s": dur,
                }
            )
            try:
                wp = WPILibFollower(robot, ours.plan)
            except ImportError:
                wp = None
            if wp is not None:
                wrun = follow(wp, SlipPlant(plant_robot), ours.plan, noise=SensorNoise(), seed=1)
                w = _figures(wrun)
                rows.append(
                    Row(
                        f"{label} plan: WPILib HolonomicDriveController, RMS position error",
                        w["rms_mm"],
                        "mm",
                        f"max {w['max_mm']:.3g} mm; heading RMS {w['rms_mrad']:.3g} "
                        f"mrad, max {w['max_mrad']:.3g} mrad",
                    )
                )
                metrics[f"wpilib_{key}_rms_mm"] = w["rms_mm"]
                metrics[f"wpilib_{key}_rms_heading_mrad"] = w["rms_mrad"]
            else:
                metrics[f"wpilib_{key}_rms_mm"] = None
            metrics[f"follow_{key}_run_s"] = elapsed
        # The MuJoCo roller testbed as the plant (rollers, soft contacts; no noise).
        try:
            ours = TrajectoryFollower.from_csv(robot, plans["10.8 V"])
            trun = follow_on_testbed(ours, plant_robot, ours.plan, rollers=8)
            tf = _figures(trun)
            rows.append(
                Row(
                    "10.8 V plan on the MuJoCo testbed (8 rollers): RMS position error",
                    tf["rms_mm"],
                    "mm",
                    f"heading RMS {tf['rms_mrad']:.3g} mrad",
                )
            )
            metrics["testbed_108V_rms_mm"] = tf["rms_mm"]
        except ImportError:
            metrics["testbed_108V_rms_mm"] = None
    plan, dyn, kin, t_dyn, refusal = trailer_case(quick)
    rows += [
        Row(
            "trailer 0.6 m reversed along an S (κ ≤ "
            f"{plan.checks['max_curvature_1_m']:.2f} 1/m): RMS axle error, towing dynamics",
            dyn.figures["rms_axle_error_m"] * 1e3,
            "mm",
            f"max {dyn.figures['max_axle_error_m'] * 1e3:.3g} mm; peak "
            f"{dyn.figures['peak_voltage_V']:.3g} V; +10 % robot, +20 % trailer mass",
        ),
        Row("the same on the kinematic model", kin.figures["rms_axle_error_m"] * 1e3, "mm"),
        Row("closed-loop towing run, wall time", t_dyn, "s", f"{dyn.t.size} ticks at 50 Hz"),
    ]
    metrics.update(
        {
            "trailer_rms_axle_mm": dyn.figures["rms_axle_error_m"] * 1e3,
            "trailer_kinematic_rms_axle_mm": kin.figures["rms_axle_error_m"] * 1e3,
        }
    )
    notes.append(f"The same S in 2 s instead of 10 s: {refusal}")
    return Result(
        "following", "Following a plan; a trailer reversed along a path", rows, metrics, notes
    )


def main(argv=None) -> int:
    """``python -m mecanum.benchmarks.following [--quick] [--json]``."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true")
    p.add_argument("--json", action="store_true")
    a = p.parse_args(argv)
    res = following(a.quick)
    if a.json:
        print(json.dumps(res.metrics))
    else:
        for r in res.rows:
            print(
                f"{r.label}: {r.value if r.value is None else f'{r.value:.4g}'} {r.unit}"
                f"{'  (' + r.note + ')' if r.note else ''}"
            )
        for n in res.notes:
            print(n)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
