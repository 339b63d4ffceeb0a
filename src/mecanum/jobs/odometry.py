"""The odometry job: dead reckoning and estimation over an encoder log (``mecanum odometry``)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from mecanum.jobs._inputs import finite, nonfinite_problems
from mecanum.jobs.base import JobResult, Naming, Problem
from mecanum.jobs.bases import RobotJob
from mecanum.jobs.summary import fmt

__all__ = ["OdometryJob"]


@dataclass(frozen=True, kw_only=True)
class OdometryJob(RobotJob):
    """The pose along an encoder log, from the wheels, a gyro and fixes (``mecanum odometry``).

    Parameters
    ----------
    robot, robot_source
        The robot (:class:`~mecanum.jobs.bases.RobotJob`).
    log : MeasuredRun
        The log, read (:func:`mecanum.io.measured.load_measured_run`); it needs wheel angles
        or rates. A ground-truth pose in it, if any, gives the start pose and the errors.
    log_source : str, default ""
    gyro : ndarray (N,) or None
        The gyro's yaw angle [rad] on the log's samples
        (:func:`mecanum.io.encoder_log.gyro_angles`).
    gyro_source : str, default ""
    fixes : ndarray (k, 4 | 5 | 8) or None
        Absolute fixes (:func:`mecanum.io.encoder_log.read_fixes`).
    fixes_source : str, default ""
    x0, y0, psi0 : float, optional
        The start pose [m, m, rad]; default the log's first ground-truth pose, else 0.
    state_std, fix_std : 3 floats
        σ of the odometry and of a fix (x [m], y [m], ψ [rad]), for the fusion.
    gate : float or None, default 4
        Fixes further than this many σ from the estimate are rejected; None: none are.
    slip : bool, default True
        Detect slip and leave the named wheel out of the odometry.
    encoder_std : float, optional
        σ of one encoder reading [rad]; default the quantisation seen in the log.
    gyro_std : float, default 1e-3
        σ of one gyro reading [rad].
    process_std : 3 floats, optional
        The Kalman form: the odometry's process noise (m/√m, m/√s, rad/√s); ``state_std``
        is then the σ of the start pose.
    """

    kind = "odometry"
    command = "odometry"

    log: Any
    log_source: str = ""
    gyro: Any = None
    gyro_source: str = ""
    fixes: Any = None
    fixes_source: str = ""
    x0: float | None = field(default=None, metadata={"unit": "m"})
    y0: float | None = field(default=None, metadata={"unit": "m"})
    psi0: float | None = field(default=None, metadata={"unit": "rad"})
    state_std: tuple[float, float, float] = (0.01, 0.01, 0.005)
    fix_std: tuple[float, float, float] = (0.05, 0.05, 0.05)
    gate: float | None = 4.0
    slip: bool = True
    encoder_std: float | None = field(default=None, metadata={"unit": "rad"})
    gyro_std: float = field(default=1e-3, metadata={"unit": "rad"})
    process_std: tuple[float, float, float] | None = None

    def problems(self) -> list[Problem]:
        """Standard deviations and the gate (and that the robot or the log is missing)."""
        found = self.robot_problems() + nonfinite_problems(self)
        if self.log is None:
            found.append(Problem.about("{log}: no log (it could not be read)"))
        elif self.robot is not None and self.log.n_wheels != self.robot.n_wheels:
            found.append(
                Problem.about(
                    "{log}: the log has {n} wheels, robot {name} has {m}",
                    n=self.log.n_wheels,
                    name=repr(self.robot.name),
                    m=self.robot.n_wheels,
                )
            )
        for name in ("state_std", "fix_std", "process_std"):
            values = getattr(self, name)
            if values is None:
                continue
            if len(values) != 3:
                found.append(
                    Problem.about(
                        f"{{{name}}} takes 3 values (x [m], y [m], psi [rad]), got {{{name}!v}}",
                        self,
                    )
                )
            elif not all(finite(v) and v > 0 for v in values):
                found.append(Problem.about(f"{{{name}}} must be > 0, got {{{name}!v}}", self))
        for name in ("encoder_std", "gyro_std", "gate"):
            v = getattr(self, name)
            if v is not None and finite(v) and not v > 0:
                found.append(Problem.about(f"{{{name}}} must be > 0, got {{{name}!v}}", self))
        return found

    def _run(self, naming: Naming) -> JobResult:
        import numpy as np

        from mecanum.estimation import estimate_log

        log = self.log
        truth = log.pose
        start = [0.0, 0.0, 0.0] if truth is None else [float(v) for v in truth[0]]
        for i, v in enumerate((self.x0, self.y0, self.psi0)):
            if v is not None:
                start[i] = v
        result = estimate_log(
            self.robot,
            log.t,
            log.wheel_angles(),
            gyro_angle=self.gyro,
            fixes=self.fixes,
            pose=start,
            state_std=self.state_std,
            measurement_std=self.fix_std,
            gate=self.gate,
            slip=self.slip,
            encoder_std=self.encoder_std,
            gyro_std=self.gyro_std,
            process_std=self.process_std,
        )
        columns: dict[str, Any] = {
            "t_s": result.t,
            "x_m": result.pose[:, 0],
            "y_m": result.pose[:, 1],
            "psi_rad": result.pose[:, 2],
        }
        if self.fixes is not None:
            columns.update(
                x_odom_m=result.odometry[:, 0],
                y_odom_m=result.odometry[:, 1],
                psi_odom_rad=result.odometry[:, 2],
            )
        if self.slip:
            columns["slip"] = result.slip.astype(float)
            columns["slip_wheel"] = result.slip_wheel.astype(float)
        errors = None
        if truth is not None:
            columns.update(x_true_m=truth[:, 0], y_true_m=truth[:, 1], psi_true_rad=truth[:, 2])
            e = np.hypot(*(result.pose[:, :2] - truth[:, :2]).T)
            errors = {"rms_m": float(np.sqrt(np.mean(e**2))), "max_m": float(e.max()),
                      "final_m": float(e[-1])}  # fmt: skip
        episodes = [[a, b] for a, b in result.episodes]
        sidecar = {
            **self.start_sidecar(),
            "log": self.log_source,
            "estimation": {
                "start_pose": start,
                "gyro": self.gyro_source or None,
                "fixes": self.fixes_source or None,
                "fixes_used": result.fixes_used,
                "fixes_rejected": result.fixes_rejected,
                "fixes_too_old": result.fixes_too_old,
                "filter": "wpilib" if self.process_std is None else "kalman",
                "process_std": None if self.process_std is None else list(self.process_std),
                "state_std": list(self.state_std),
                "fix_std": list(self.fix_std),
                "gate_sigma": self.gate,
                "slip_detection": self.slip,
                "slip_episodes_s": episodes,
                "distance_m": result.distance,
                "errors_against_ground_truth": errors,
            },
        }
        end = result.pose[-1]
        how = "wheels" + (f" + gyro ({self.gyro_source})" if self.gyro is not None else "")
        if self.fixes is not None:
            how += (f" + {result.fixes_used} fixes" + (f" ({result.fixes_rejected} rejected)"
                    if result.fixes_rejected else ""))  # fmt: skip
        summary = [
            f"{how}: {fmt(result.distance)} m travelled in {fmt(log.duration)} s; final pose "
            f"x = {fmt(end[0])} m, y = {fmt(end[1])} m, psi = {fmt(end[2])} rad"
        ]
        if self.slip:
            if episodes:
                named = sorted({int(w) for w in result.slip_wheel if w})
                shown = ", ".join(
                    f"{fmt(a)}–{'end' if b is None else fmt(b)} s" for a, b in episodes[:5]
                )
                summary.append(
                    f"slip: {len(episodes)} episode(s), {shown}"
                    + (", ..." if len(episodes) > 5 else "")
                    + (f"; wheel(s) {', '.join(map(str, named))} named" if named else "")
                )
            else:
                summary.append("slip: none detected")
        if errors is not None:
            summary.append(
                f"against the log's ground truth: {fmt(errors['rms_m'])} m RMS, "
                f"{fmt(errors['max_m'])} m max"
            )
        warnings = []
        if result.fixes_too_old:
            warnings.append(
                f"{result.fixes_too_old} fix(es) arrived more than 1.5 s after they were valid "
                "and were not used"
            )
        if self.gyro is None and self.slip and self.robot.n_wheels == 4:
            warnings.append("no gyro in the log: slip is detected but no wheel can be named")
        return JobResult(job=self, value=result, columns=columns, sidecar=sidecar,
                         summary=tuple(summary), warnings=tuple(warnings))  # fmt: skip
