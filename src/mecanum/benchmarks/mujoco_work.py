"""Our dynamics beside MuJoCo's roller-level testbed at equal work: one robot, one motion, one time.

Both sides simulate the same robot (``nexus100``, the testbed's reference robot: 100 mm
Mecanum wheels, a DC motor per wheel) from rest under the same constant motor voltages for
the same simulated time with the same 1 ms physics step and the same 10 ms samples:

- ours: :func:`mecanum.simulate.simulate_dynamics` with ``voltages=`` and ``method="rk4"``,
  the whole call (set-up, input sampling, kernel, per-row results) timed;
- MuJoCo: :class:`mecanum.verify.testbed.Testbed` (8 passive rollers per wheel, soft
  contacts) driven by velocity actuators whose law τ = kv (u − φ̇) *is* the motor's
  τ = a U − c φ̇ when kv = c and u = a U / c; :meth:`Testbed.run` timed whole, its 0.2 s of
  settling counted as simulated time (they are physics steps MuJoCo makes).

The two models differ in physics, and the benchmark states by how much: the testbed's
wheels touch the floor through discrete rollers, so a K-roller wheel strafes at
sin(π/K)/(π/K) of the ideal wheel's speed (:func:`~mecanum.verify.testbed.roller_strafe_factor`,
0.974 for K = 8), and its soft contacts creep; ours has ideal rolling. Ours run on a robot
whose roller angles carry that strafe factor (tan δ' = η tan δ) shows how much of the
difference the strafe efficiency explains.
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from mecanum.geometry import RobotSpec, preset

__all__ = ["EQUAL_WORK_ROBOT", "equal_work", "strafe_corrected", "voltages_for"]

#: The robot both sides simulate: the testbed's reference robot (docs/testbed.md).
EQUAL_WORK_ROBOT = "nexus100"
#: Rollers per wheel of the testbed.
ROLLERS = 8
#: Simulated time [s] (full, quick), physics step [s] of both sides, sample interval [s].
SIM_SECONDS = {False: 10.0, True: 2.0}
STEP = 1e-3
OUTPUT_DT = 0.01
#: Repeats of the MuJoCo run (each seconds long) and runs of ours beside each (milliseconds).
MUJOCO_REPEAT = {False: 3, True: 2}
OURS_PER_MUJOCO = 10
#: The body twist (v_x [m/s], v_y [m/s], ω [rad/s]) the constant voltages would reach without
#: load: a forward-strafe-turn mix, so the strafe direction (where the models differ) counts.
TWIST = (0.3, 0.15, 0.5)
#: Relative tolerance of ours' adaptive reference (DOP853): ours' own integration error.
REFERENCE_RTOL = 1e-12


def voltages_for(robot: RobotSpec, twist=TWIST) -> np.ndarray:
    """Constant motor voltages U (n,) [V] whose no-load wheel rates drive ``twist`` (body frame).

    At no load τ = a U − c φ̇ = 0, so φ̇ = a U / c; U = (c / a) J_B ν.
    """
    from mecanum.kinematics import KinematicModel
    from mecanum.motor import DriveGains

    gains = DriveGains.of(robot)
    rates = KinematicModel.of(robot).inverse(np.asarray(twist, dtype=float))
    return rates * gains.c / gains.a


def strafe_corrected(robot: RobotSpec, rollers: int) -> RobotSpec:
    """``robot`` with every roller angle δ replaced by δ' = atan(η tan δ), η the strafe factor.

    η = sin(π/K)/(π/K) is how much slower a K-roller wheel strafes than the ideal wheel
    (:func:`mecanum.verify.testbed.roller_strafe_factor`); the ideal-wheel model of δ' strafes
    as fast as the testbed's wheels do on average.
    """
    from mecanum.verify.testbed import roller_strafe_factor

    eta = roller_strafe_factor(rollers)
    wheels = tuple(
        dataclasses.replace(w, roller_angle=math.atan(eta * math.tan(w.roller_angle)))
        for w in robot.wheels
    )
    return dataclasses.replace(robot, wheels=wheels)


def _ours(robot: RobotSpec, volts: np.ndarray, t_end: float, **solver):
    from mecanum.simulate import simulate_dynamics

    inputs = [lambda t, u=float(u): np.full(np.shape(t), u) for u in volts]
    return simulate_dynamics(robot, voltages=inputs, t_end=t_end, dt=OUTPUT_DT, **solver)


def _path_length(xy: np.ndarray) -> float:
    return float(np.sum(np.hypot(*np.diff(xy, axis=0).T)))


def _agreement(pose: np.ndarray, ref: np.ndarray) -> dict[str, float]:
    """Largest difference over the run: position / path length of ``ref``, heading [rad] and
    heading / total turn of ``ref``."""
    dpos = float(np.max(np.hypot(*(pose[:, :2] - ref[:, :2]).T)))
    dpsi = float(np.max(np.abs(pose[:, 2] - ref[:, 2])))
    turn = float(np.max(np.abs(ref[:, 2] - ref[0, 2])))
    return {
        "position_rel": dpos / _path_length(ref[:, :2]),
        "heading_rad": dpsi,
        "heading_rel": dpsi / turn if turn > 0 else math.nan,
    }


def equal_work(quick: bool) -> tuple[dict[str, float | None], str]:
    """Time ours and the testbed on the same work; metrics (None without MuJoCo) and a note.

    Metrics: ``mujoco_realtime_factor`` and ``ours_equal_work_realtime_factor`` (simulated
    seconds per wall second, minimum-time runs), ``ours_over_mujoco_realtime`` (their ratio),
    the same from the calling thread's CPU time (``*_cpu``, which a descheduled process does
    not accrue), and the agreement of the trajectories (``equal_work_*``).
    """
    names = ("mujoco_realtime_factor", "ours_equal_work_realtime_factor",
             "ours_over_mujoco_realtime", "mujoco_realtime_factor_cpu",
             "ours_equal_work_realtime_factor_cpu", "ours_over_mujoco_realtime_cpu",
             "equal_work_position_rel", "equal_work_heading_rel",
             "equal_work_strafe_corrected_position_rel",
             "equal_work_strafe_corrected_heading_rel", "equal_work_ours_vs_reference_rel",
             "equal_work_sim_s")  # fmt: skip
    empty: dict[str, float | None] = dict.fromkeys(names)
    try:
        import mujoco  # noqa: F401  (the peer itself, before the testbed that wraps it)
    except ImportError:
        return empty, "MuJoCo is not installed (pip install mecanum[mujoco])"
    try:
        from mecanum.motor import DriveGains
        from mecanum.verify.testbed import Testbed, TestbedSettings
    except ImportError as exc:
        return empty, f"the virtual testbed (mecanum.verify.testbed) is missing: {exc}"

    robot = preset(EQUAL_WORK_ROBOT)
    t_end = SIM_SECONDS[quick]
    volts = voltages_for(robot)
    gains = DriveGains.of(robot)
    if not np.allclose(gains.c, gains.c[0]):
        raise ValueError("the testbed's rate gain is one number: the motors must be alike")
    settings = TestbedSettings(rate_gain=float(gains.c[0]), timestep=STEP)
    try:
        bed = Testbed(robot, rollers=ROLLERS, drive="rate", settings=settings)
        commands = [float(v) for v in volts * gains.a / gains.c]  # u = a U / c
        mj_sim = t_end + settings.settle_time
        ours_run = _ours(robot, volts, t_end, method="rk4", step=STEP)  # loads the kernel
        best = dict.fromkeys(("mj_wall", "mj_cpu", "ours_wall", "ours_cpu"), math.inf)
        for _ in range(MUJOCO_REPEAT[quick]):
            w0, c0 = time.perf_counter(), time.thread_time()
            bed_run = bed.run(commands, t_end=t_end, dt=OUTPUT_DT)
            w1, c1 = time.perf_counter(), time.thread_time()
            best["mj_wall"] = min(best["mj_wall"], w1 - w0)
            best["mj_cpu"] = min(best["mj_cpu"], c1 - c0)
            for _ in range(OURS_PER_MUJOCO):
                w0, c0 = time.perf_counter(), time.thread_time()
                ours_run = _ours(robot, volts, t_end, method="rk4", step=STEP)
                w1, c1 = time.perf_counter(), time.thread_time()
                best["ours_wall"] = min(best["ours_wall"], w1 - w0)
                best["ours_cpu"] = min(best["ours_cpu"], c1 - c0)
    except Exception as exc:  # a benchmark of a peer: say what failed, keep the run
        return empty, f"the MuJoCo testbed failed: {type(exc).__name__}: {exc}"
    limit = robot.motor_of(0).stall_torque * robot.motor_of(0).gear_ratio
    torque = np.asarray(bed_run.meta["torque_Nm"])
    if np.max(np.abs(torque)) >= 0.999 * limit:
        raise AssertionError("the testbed's torque limit bound: the drives are not the motor law")
    if ours_run.t.shape != bed_run.t.shape:
        raise AssertionError("ours and the testbed sampled different times")
    corrected = _ours(strafe_corrected(robot, ROLLERS), volts, t_end, method="rk4", step=STEP)
    reference = _ours(robot, volts, t_end, method="adaptive", rtol=REFERENCE_RTOL)
    plain = _agreement(ours_run.pose, bed_run.pose)
    fixed = _agreement(corrected.pose, bed_run.pose)
    own = _agreement(ours_run.pose, reference.pose)
    m: dict[str, float | None] = {
        "mujoco_realtime_factor": mj_sim / best["mj_wall"],
        "ours_equal_work_realtime_factor": t_end / best["ours_wall"],
        "mujoco_realtime_factor_cpu": mj_sim / best["mj_cpu"],
        "ours_equal_work_realtime_factor_cpu": t_end / best["ours_cpu"],
        "equal_work_position_rel": plain["position_rel"],
        "equal_work_heading_rel": plain["heading_rel"],
        "equal_work_strafe_corrected_position_rel": fixed["position_rel"],
        "equal_work_strafe_corrected_heading_rel": fixed["heading_rel"],
        "equal_work_ours_vs_reference_rel": max(own["position_rel"], own["heading_rel"]),
        "equal_work_sim_s": t_end,
    }
    m["ours_over_mujoco_realtime"] = (
        m["ours_equal_work_realtime_factor"] / m["mujoco_realtime_factor"]
    )
    m["ours_over_mujoco_realtime_cpu"] = (
        m["ours_equal_work_realtime_factor_cpu"] / m["mujoco_realtime_factor_cpu"]
    )
    path = _path_length(bed_run.pose[:, :2])
    turn = float(abs(bed_run.pose[-1, 2] - bed_run.pose[0, 2]))
    note = (
        f"Equal work: {EQUAL_WORK_ROBOT} from rest under constant motor voltages "
        f"U = ({', '.join(f'{u:.3g}' for u in volts)}) V (no-load twist {TWIST}), "
        f"{t_end:g} s simulated, {STEP * 1e3:g} ms physics step and {OUTPUT_DT * 1e3:g} ms "
        f"samples on both sides; the testbed ({ROLLERS} rollers per wheel) drives each wheel "
        "through a velocity actuator with kv = η N² C_v and command a U / c, which is the "
        "motor's τ = a U − c φ̇. The testbed travels "
        f"{path:.2f} m and turns {turn:.2f} rad. Timed: ours' whole simulate_dynamics call "
        f"(minimum of {MUJOCO_REPEAT[quick] * OURS_PER_MUJOCO}), the testbed's whole "
        f"Testbed.run (minimum of {MUJOCO_REPEAT[quick]}; its {settings.settle_time:g} s of "
        "settling counted as simulated time), interleaved."
    )
    return m, note
