"""WPILib: the constants of ``MecanumDriveKinematics`` and a feedforward, in Python and Java.

WPILib's kinematics works in wheel surface speeds [m/s] with one ``Translation2d`` per wheel
from the centre of rotation; its rows [1, −1, −(x+y)], [1, 1, x−y], [1, 1, x−y],
[1, −1, −(x+y)] are R_i times mecanum's J_B rows for the thesis rollers (45°, −45°, −45°,
45°) and headings 0 (``docs/conventions.md``). mecanum's centre of rotation is G, so the
positions are exported as they are. Order: front-left, front-right, rear-left, rear-right
= mecanum's wheels 1, 2, 3, 4.
"""

from __future__ import annotations

import ast
import math
import re

from mecanum.convert._layout import mecanum_layout
from mecanum.convert._text import num
from mecanum.convert.feedforward import drive_feedforward
from mecanum.errors import ConfigError
from mecanum.geometry import RobotSpec, WheelSpec

__all__ = ["read_wpilib_java", "read_wpilib_python", "to_wpilib_java", "to_wpilib_python"]

_NAMES = ("FRONT_LEFT", "FRONT_RIGHT", "REAR_LEFT", "REAR_RIGHT")
_JAVA = ("kFrontLeft", "kFrontRight", "kRearLeft", "kRearRight")
_CORNER = ("front_left", "front_right", "rear_left", "rear_right")


def _header(robot: RobotSpec, comment: str) -> list[str]:
    from mecanum import __version__

    return [
        f"{comment} WPILib constants of robot {robot.name!r}, exported by mecanum {__version__}",
        f"{comment} (mecanum export --to wpilib). Frames as WPILib's: x forward, y left, CCW",
        f"{comment} positive. Wheel positions are from the centre of mass G [m]; wheel order",
        f"{comment} front-left, front-right, rear-left, rear-right = mecanum wheels 1, 2, 3, 4.",
        f"{comment} Wheel speeds are surface speeds [m/s]: wheel rate [rad/s] = speed / radius.",
    ]


def _feedforward_comment(comment: str, m: dict[str, float] | None) -> list[str]:
    if m is None:
        return [
            f"{comment} No motor constants: a feedforward needs the same motor and radius on",
            f"{comment} every wheel and the robot's [body] (mass, inertia) in the robot file.",
        ]
    return [
        f"{comment} Feedforward from the model (mecanum.convert.feedforward): kV = k_e N / R,",
        f"{comment} kA for driving forward from the mass and inertia (one per wheel when G is",
        f"{comment} off the wheels' centre); kS = 0 because the model has no static friction:",
        f"{comment} measure the voltage at which a wheel starts to turn.",
    ]


def to_wpilib_python(robot: RobotSpec) -> str:
    """Python (robotpy-wpimath) constants: the wheel locations, kinematics, radius, feedforward.

    Raises
    ------
    ConfigError
        When the robot is not four Mecanum wheels in the thesis pattern (every reason).
    """
    layout = mecanum_layout(robot, "WPILib", rectangle=False, equal_radii=False)
    m = drive_feedforward(robot)
    lines = ['"""' + _header(robot, "")[0].strip(), *(x.strip() for x in _header(robot, "")[1:])]
    lines[-1] += '\n"""'
    lines += ["", "from wpimath.geometry import Translation2d",
              "from wpimath.kinematics import MecanumDriveKinematics"]  # fmt: skip
    if m is not None:
        lines.append("from wpimath.controller import SimpleMotorFeedforwardMeters")
    lines.append("")
    for name, (x, y) in zip(_NAMES, layout.positions, strict=True):
        lines.append(f"{name}_LOCATION = Translation2d({num(x)}, {num(y)})  # m, from G")
    lines += ["KINEMATICS = MecanumDriveKinematics(",
              "    " + ", ".join(f"{n}_LOCATION" for n in _NAMES) + ",", ")", ""]  # fmt: skip
    radii = layout.radii
    if len(set(radii)) == 1:
        lines.append(f"WHEEL_RADIUS_M = {num(radii[0])}")
    else:
        lines.append("WHEEL_RADIUS_M = (" + ", ".join(num(r) for r in radii) + ")  # per wheel")
    lines += [""] + ["# " + x.strip() for x in _feedforward_comment("", m)]
    if m is not None:
        lines += [
            f"GEAR_RATIO = {num(m['gear_ratio'])}  # motor turns per wheel turn",
            f"NOMINAL_VOLTAGE_V = {num(m['nominal_voltage'])}",
            f"MAX_WHEEL_SPEED_M_S = {num(m['free_speed'])}  # free speed at the wheel surface",
            f"KS_V = {num(m['kS'])}",
            f"KV_V_S_PER_M = {num(m['kV'])}",
        ]
        ka = m["kA"]
        if len(set(ka)) == 1:
            lines += [f"KA_V_S2_PER_M = {num(ka[0])}",
                      "FEEDFORWARD = SimpleMotorFeedforwardMeters(KS_V, KV_V_S_PER_M, "
                      "KA_V_S2_PER_M)"]  # fmt: skip
        else:
            for name, a in zip(_NAMES, ka, strict=True):
                lines += [f"{name}_KA_V_S2_PER_M = {num(a)}",
                          f"{name}_FEEDFORWARD = SimpleMotorFeedforwardMeters(KS_V, "
                          f"KV_V_S_PER_M, {name}_KA_V_S2_PER_M)"]  # fmt: skip
    return "\n".join(lines) + "\n"


def to_wpilib_java(robot: RobotSpec, class_name: str = "MecanumConstants") -> str:
    """Java constants (WPILib's Java API), the same values as :func:`to_wpilib_python`.

    Raises
    ------
    ConfigError
        As :func:`to_wpilib_python`; or for a class name that is not a Java identifier.
    """
    if not re.fullmatch(r"[A-Za-z_$][A-Za-z0-9_$]*", class_name):
        raise ConfigError(f"class name {class_name!r} is not a Java identifier")
    layout = mecanum_layout(robot, "WPILib", rectangle=False, equal_radii=False)
    m = drive_feedforward(robot)
    lines = ["import edu.wpi.first.math.geometry.Translation2d;",
             "import edu.wpi.first.math.kinematics.MecanumDriveKinematics;"]  # fmt: skip
    if m is not None:
        lines.append("import edu.wpi.first.math.controller.SimpleMotorFeedforward;")
    lines += ["", *_header(robot, "//"), f"public final class {class_name} {{",
              f"  private {class_name}() {{}}", ""]  # fmt: skip
    for name, (x, y) in zip(_JAVA, layout.positions, strict=True):
        lines.append(f"  public static final Translation2d {name}Location = "
                     f"new Translation2d({num(x)}, {num(y)}); // m, from G")  # fmt: skip
    lines += ["  public static final MecanumDriveKinematics kKinematics =",
              "      new MecanumDriveKinematics(" + ", ".join(f"{n}Location" for n in _JAVA)
              + ");", ""]  # fmt: skip
    radii = layout.radii
    if len(set(radii)) == 1:
        lines.append(f"  public static final double kWheelRadiusMeters = {num(radii[0])};")
    else:
        lines.append("  public static final double[] kWheelRadiusMeters = {"
                     + ", ".join(num(r) for r in radii) + "}; // per wheel")  # fmt: skip
    lines += ["", *("  " + x for x in _feedforward_comment("//", m))]
    if m is not None:
        lines += [
            f"  public static final double kGearRatio = {num(m['gear_ratio'])};"
            " // motor turns per wheel turn",
            f"  public static final double kNominalVoltage = {num(m['nominal_voltage'])};",
            f"  public static final double kMaxWheelSpeedMetersPerSecond = {num(m['free_speed'])};",
            f"  public static final double kS = {num(m['kS'])}; // V",
            f"  public static final double kV = {num(m['kV'])}; // V·s/m",
        ]
        ka = m["kA"]
        if len(set(ka)) == 1:
            lines += [f"  public static final double kA = {num(ka[0])}; // V·s²/m",
                      "  public static final SimpleMotorFeedforward kFeedforward =",
                      "      new SimpleMotorFeedforward(kS, kV, kA);"]  # fmt: skip
        else:
            for name, a in zip(_JAVA, ka, strict=True):
                lines += [f"  public static final double {name}kA = {num(a)}; // V·s²/m",
                          f"  public static final SimpleMotorFeedforward {name}Feedforward =",
                          f"      new SimpleMotorFeedforward(kS, kV, {name}kA);"]  # fmt: skip
    lines.append("}")
    return "\n".join(lines) + "\n"


def _robot(name: str, positions, radii) -> RobotSpec:
    wheels = tuple(
        WheelSpec(name=corner, x=x, y=y, radius=r, roller_angle=sign * math.pi / 4)
        for corner, (x, y), r, sign in zip(_CORNER, positions, radii, (1, -1, -1, 1),
                                           strict=True))  # fmt: skip
    return RobotSpec(name=name, wheels=wheels)


def read_wpilib_python(text: str, name: str = "wpilib") -> RobotSpec:
    """The kinematic robot of constants written by :func:`to_wpilib_python` (or by hand).

    Reads ``FRONT_LEFT_LOCATION = Translation2d(x, y)`` (and the three others) and
    ``WHEEL_RADIUS_M`` (a number or four), with :mod:`ast`: nothing is executed.

    Raises
    ------
    ConfigError
        Naming what is missing.
    """
    values: dict[str, object] = {}
    for node in ast.parse(text).body:
        if isinstance(node, ast.Assign) and len(node.targets) == 1:
            target = node.targets[0]
            if not isinstance(target, ast.Name):
                continue
            value = node.value
            if isinstance(value, ast.Call) and getattr(value.func, "id", "") == "Translation2d":
                values[target.id] = tuple(ast.literal_eval(a) for a in value.args)
            else:
                try:
                    values[target.id] = ast.literal_eval(value)
                except ValueError:
                    continue
    missing = [f"{n}_LOCATION" for n in _NAMES if f"{n}_LOCATION" not in values]
    if "WHEEL_RADIUS_M" not in values:
        missing.append("WHEEL_RADIUS_M")
    if missing:
        raise ConfigError(f"WPILib constants: {', '.join(missing)} missing")
    radius = values["WHEEL_RADIUS_M"]
    radii = tuple(radius) if isinstance(radius, tuple) else (radius,) * 4
    return _robot(name, [values[f"{n}_LOCATION"] for n in _NAMES], radii)


def read_wpilib_java(text: str, name: str = "wpilib") -> RobotSpec:
    """The kinematic robot of Java constants written by :func:`to_wpilib_java`.

    Raises
    ------
    ConfigError
        Naming what is missing.
    """
    found = {}
    for n in _JAVA:
        match = re.search(rf"{n}Location\s*=\s*new Translation2d\(\s*([^,]+),\s*([^)]+)\)", text)
        if match:
            found[n] = (float(match.group(1)), float(match.group(2)))
    scalar = re.search(r"double kWheelRadiusMeters\s*=\s*([^;]+);", text)
    array = re.search(r"double\[\] kWheelRadiusMeters\s*=\s*\{([^}]+)\}", text)
    missing = [f"{n}Location" for n in _JAVA if n not in found]
    if not (scalar or array):
        missing.append("kWheelRadiusMeters")
    if missing:
        raise ConfigError(f"WPILib Java constants: {', '.join(missing)} missing")
    radii = (tuple(float(v) for v in array.group(1).split(",")) if array
             else (float(scalar.group(1)),) * 4)  # fmt: skip
    return _robot(name, [found[n] for n in _JAVA], radii)
