"""The converter jobs: a robot exported for another tool, and a URDF imported as a robot."""

from __future__ import annotations

import math
from dataclasses import dataclass

from mecanum.jobs.base import Job, JobResult, Naming, Problem, literal
from mecanum.jobs.bases import RobotJob

__all__ = ["ExportJob", "ImportJob"]

_TARGETS = ("wpilib", "roadrunner", "ros2-mecanum", "ros2-omni", "urdf")
_UNITS = ("in", "m", "mm", "cm")
#: The options of ``ImportJob`` that apply to a URDF only.
_URDF_ONLY = ("roller_angles", "wheel_radius")


@dataclass(frozen=True, kw_only=True)
class ExportJob(RobotJob):
    """A robot as another tool's file (``mecanum export``; :func:`mecanum.convert.export_robot`).

    Parameters
    ----------
    robot, robot_source
        The robot (:class:`~mecanum.jobs.bases.RobotJob`).
    target : str
        ``wpilib``, ``roadrunner``, ``ros2-mecanum``, ``ros2-omni`` or ``urdf``.
    language : {"python", "java"}, default "python"
        wpilib only.
    counts_per_rev : float or None
        roadrunner: encoder ticks per motor revolution, required.
    units : str, default "in"
        roadrunner: the length unit.
    base_frame : tuple of 3 float, default (0, 0, 0)
        ros2-mecanum: the ROS base frame's pose in the body frame, from G [m, m, rad].

    The result's value is the text; its summary says what was written.
    """

    kind = "export"
    command = "export"

    target: str
    language: str = "python"
    counts_per_rev: float | None = None
    units: str = "in"
    base_frame: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def problems(self) -> list[Problem]:
        """The target and its options, then every reason the target cannot take the robot."""
        found = self.robot_problems()
        if self.target not in _TARGETS:
            found.append(Problem.about(f"{{target}} must be one of {', '.join(_TARGETS)}, got "
                                       "{target!v}", self))  # fmt: skip
            return found
        if self.language not in ("python", "java"):
            found.append(Problem.about("{language} must be python or java, got {language!v}",
                                       self))  # fmt: skip
        elif self.language != "python" and self.target != "wpilib":
            found.append(Problem.about("{language} applies to {target} wpilib only"))
        if self.target == "roadrunner":
            c = self.counts_per_rev
            if c is None:
                found.append(Problem.about(
                    "{target} roadrunner needs {counts_per_rev} N, the drive encoder's ticks "
                    "per motor revolution"))  # fmt: skip
            elif math.isfinite(c) and not c > 0:
                found.append(Problem.about("{counts_per_rev} must be > 0, got "
                                           "{counts_per_rev!v}", self))  # fmt: skip
            if self.units not in _UNITS:
                found.append(Problem.about(f"{{units}} must be one of {', '.join(_UNITS)}, got "
                                           "{units!v}", self))  # fmt: skip
        else:
            if self.counts_per_rev is not None:
                found.append(Problem.about("{counts_per_rev} applies to {target} roadrunner "
                                           "only"))  # fmt: skip
            if self.units != "in":
                found.append(Problem.about("{units} applies to {target} roadrunner only"))
        if self.target != "ros2-mecanum" and tuple(self.base_frame) != (0.0, 0.0, 0.0):
            found.append(Problem.about("{base_frame} applies to {target} ros2-mecanum only"))
        if found:
            return found
        from mecanum.errors import ConfigError

        try:
            self._text()
        except ConfigError as exc:
            return [Problem(f"{{target}} {literal(self.target)}: {literal(p)}", ("target",))
                    for p in exc.problems]  # fmt: skip
        return []

    def _text(self) -> str:
        from mecanum.convert import export_robot

        return export_robot(self.robot, self.target, language=self.language,
                            counts_per_rev=self.counts_per_rev, units=self.units,
                            base_frame=tuple(self.base_frame))  # fmt: skip

    def _run(self, naming: Naming) -> JobResult:
        text = self._text()
        what = self.target + (f" ({self.language})" if self.target == "wpilib" else "")
        summary = (f"robot {self.robot.name!r} exported for {what}: "
                   f"{len(text.splitlines())} lines",)  # fmt: skip
        return JobResult(job=self, value=text, summary=summary,
                         files={"export": text.encode("utf-8")})  # fmt: skip


@dataclass(frozen=True, kw_only=True)
class ImportJob(Job):
    """Another tool's file as a robot file (``mecanum import``).

    A URDF's wheel joints (``convert.from_urdf``), or the parameters an export writes, read
    back: WPILib constants (Python or Java), Road Runner ``MecanumDrive.Params``,
    ros2_controllers ``mecanum_drive_controller`` or ``omni_wheel_drive_controller`` YAML
    (kinematics only: those formats carry no masses).

    Parameters
    ----------
    source : str
        The file.
    fmt : str, default "urdf"
        The format of ``source``: ``urdf``, ``wpilib``, ``roadrunner``, ``ros2-mecanum``,
        ``ros2-omni``.
    counts_per_rev : float or None
        roadrunner: encoder ticks per motor revolution (with ``gear_ratio``, default 1, the
        ticks per wheel turn), required.
    units : str, default "in"
        roadrunner: the length unit of the parameters.
    roller_angles : tuple of float or None
        δ per wheel [deg], in wheel order, for a URDF without roller joints.
    wheel_radius : float or None
        R [m] for wheel links without a cylinder or sphere.
    motor : str or None
        A motor preset (``mecanum.motor.catalog``) for the ``[motor]`` table.
    gear_ratio : float or None
        The motor's gear ratio (with ``motor``).
    name : str or None
        The robot's name (default the URDF's).

    The result's value is the :class:`~mecanum.convert.UrdfImport`; ``files["robot"]`` the
    robot file's text.
    """

    kind = "import"
    command = "import"

    source: str
    fmt: str = "urdf"
    counts_per_rev: float | None = None
    units: str = "in"
    roller_angles: tuple[float, ...] | None = None
    wheel_radius: float | None = None
    motor: str | None = None
    gear_ratio: float | None = None
    name: str | None = None

    def problems(self) -> list[Problem]:
        """Format, numbers and motor; the file itself is read when the job runs."""
        found = []
        if self.fmt not in _TARGETS:
            found.append(Problem.about(f"{{fmt}} must be one of {', '.join(_TARGETS)}, got "
                                       "{fmt!v}", self))  # fmt: skip
        elif self.fmt != "urdf":
            for name in _URDF_ONLY:
                if getattr(self, name) is not None:
                    found.append(Problem.about(f"{{{name}}} applies to {{fmt}} urdf only"))
        if self.fmt == "roadrunner":
            c = self.counts_per_rev
            if c is None:
                found.append(Problem.about(
                    "{fmt} roadrunner needs {counts_per_rev} N, the drive encoder's ticks per "
                    "motor revolution"))  # fmt: skip
            elif math.isfinite(c) and not c > 0:
                found.append(Problem.about("{counts_per_rev} must be > 0, got "
                                           "{counts_per_rev!v}", self))  # fmt: skip
            if self.units not in _UNITS:
                found.append(Problem.about(f"{{units}} must be one of {', '.join(_UNITS)}, got "
                                           "{units!v}", self))  # fmt: skip
        elif self.fmt in _TARGETS:
            if self.counts_per_rev is not None:
                found.append(Problem.about("{counts_per_rev} applies to {fmt} roadrunner only"))
            if self.units != "in":
                found.append(Problem.about("{units} applies to {fmt} roadrunner only"))
        if self.roller_angles is not None:
            for i, a in enumerate(self.roller_angles):
                if math.isfinite(a) and abs(math.sin(math.radians(a))) < 1e-9:
                    found.append(Problem.about(
                        f"{{roller_angles}}[{i + 1}] = {a:g} makes a wheel that cannot drive "
                        "(sin δ = 0)"))  # fmt: skip
        if self.wheel_radius is not None and math.isfinite(self.wheel_radius):
            if not self.wheel_radius > 0:
                found.append(Problem.about("{wheel_radius} must be > 0 m, got {wheel_radius!v}",
                                           self))  # fmt: skip
        if self.motor is not None:
            from mecanum.motor.catalog import MOTOR_PRESETS, unknown_preset_message

            if self.motor not in MOTOR_PRESETS:
                found.append(Problem(f"{{motor}}: {literal(unknown_preset_message(self.motor))}",
                                     ("motor",)))  # fmt: skip
        if self.gear_ratio is not None:
            if self.motor is None and self.fmt != "roadrunner":
                found.append(Problem.about("{gear_ratio} needs {motor}"))
            elif math.isfinite(self.gear_ratio) and not self.gear_ratio > 0:
                found.append(Problem.about("{gear_ratio} must be > 0, got {gear_ratio!v}", self))
        return found

    def _run(self, naming: Naming) -> JobResult:
        import dataclasses

        from mecanum.convert import from_urdf
        from mecanum.io.robot_file import robot_to_toml

        if self.fmt == "urdf":
            imported = from_urdf(self.source, roller_angles_deg=self.roller_angles,
                                 wheel_radius=self.wheel_radius, name=self.name)  # fmt: skip
        else:
            imported = self._read_parameters()
        robot = imported.robot
        if self.motor is not None:
            from mecanum.motor.catalog import motor_preset

            motor = motor_preset(self.motor)
            if self.gear_ratio is not None:
                motor = dataclasses.replace(motor, gear_ratio=self.gear_ratio)
            robot = dataclasses.replace(robot, motor=motor)
            imported = dataclasses.replace(imported, robot=robot)
        text = robot_to_toml(robot)
        cx, cy = imported.centre_of_mass
        summary = (
            f"robot {robot.name!r}: {robot.n_wheels} wheels from joints "
            f"{', '.join(imported.joints)}; G at ({cx:.6g}, {cy:.6g}) m in the {self.fmt} "
            f"base frame" + ("" if robot.body is None else f"; chassis {robot.body.mass:.6g} kg"),
        )
        return JobResult(job=self, value=imported, summary=summary, warnings=imported.warnings,
                         files={"robot": text.encode("utf-8")})  # fmt: skip

    def _read_parameters(self):
        """The robot of an exported parameter file (kinematics only), as an ``UrdfImport``."""
        import dataclasses
        from pathlib import Path

        import numpy as np

        from mecanum import convert
        from mecanum.errors import ConfigError

        path = Path(self.source)
        try:
            text = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise ConfigError(f"{path}: cannot read: {exc}") from None
        name = self.name or path.stem
        try:
            if self.fmt == "wpilib":
                java = "MecanumDriveKinematics(" in text and "new Translation2d" in text
                robot = (convert.read_wpilib_java if java else convert.read_wpilib_python)(
                    text, name=name
                )
            elif self.fmt == "roadrunner":
                ratio = 1.0 if self.gear_ratio is None else self.gear_ratio
                robot = convert.read_roadrunner(
                    text, ticks_per_wheel_rev=self.counts_per_rev * ratio, units=self.units,
                    name=name)  # fmt: skip
            elif self.fmt == "ros2-mecanum":
                robot = convert.read_ros2_mecanum(text, name=name)
            else:
                robot = convert.read_ros2_omni(text, name=name)
        except (ConfigError, SyntaxError, ValueError) as exc:
            lines = exc.problems if isinstance(exc, ConfigError) else (str(exc),)
            raise ConfigError(problems=[f"{path}: {p}" for p in lines]) from None
        robot = dataclasses.replace(robot, description=f"imported from {path.name}")
        return convert.UrdfImport(robot=robot, joints=tuple(w.name for w in robot.wheels),
                                  centre_of_mass=np.zeros(2))  # fmt: skip
