"""Road Runner 1.0: the ``MecanumDrive.Params`` of a robot, and back.

Road Runner's ``MecanumKinematics(trackWidth, lateralMultiplier)`` gives the wheel surface
speeds in the order leftFront, leftBack, rightBack, rightFront (mecanum wheels 1, 3, 4, 2)::

    leftFront  = vx − L vy − T ω        rightBack  = vx − L vy + T ω
    leftBack   = vx + L vy − T ω        rightFront = vx + L vy + T ω

with T = trackWidth and L = lateralMultiplier. mecanum's (K4) for the pattern
(δ, −δ, −δ, δ) on a rectangle symmetric about G gives R φ̇_1 = vx − cot δ · vy −
(l cot δ + d) ω (and so on), so **L = cot δ and T = l·L + d** reproduce mecanum exactly:
ideal 45° rollers give L = 1 and T = l + d; a lateral multiplier measured on a real robot
(rollers that slip sideways) is the roller angle δ = atan(1/L) of the same model
(``docs/conventions.md``).

``MecanumDrive.Params`` holds the lengths in encoder ticks: ``inPerTick`` (length per
tick), ``lateralInPerTick`` = inPerTick / L, ``trackWidthTicks`` = T / inPerTick, and the
feedforward ``kS``, ``kV``, ``kA`` in volts per tick/s and tick/s²
(``MotorFeedforward(kS, kV / inPerTick, kA / inPerTick)`` in its drive code).
"""

from __future__ import annotations

import math
import re

from mecanum.convert._layout import mecanum_layout
from mecanum.convert._text import num
from mecanum.convert.feedforward import drive_feedforward
from mecanum.errors import ConfigError
from mecanum.geometry import RobotSpec, WheelSpec

__all__ = ["LENGTH_UNITS", "read_roadrunner", "roadrunner_parameters", "to_roadrunner"]

#: The length units Road Runner parameters can be written in: metres per unit.
LENGTH_UNITS = {"in": 0.0254, "m": 1.0, "mm": 0.001, "cm": 0.01}


def roadrunner_parameters(robot: RobotSpec, counts_per_rev: float, units: str = "in"
                          ) -> dict[str, float]:  # fmt: skip
    """The ``MecanumDrive.Params`` values of ``robot`` in ``units``.

    Parameters
    ----------
    robot : RobotSpec
        Four Mecanum wheels (δ, −δ, −δ, δ), headings 0, equal radii, on a rectangle
        centred on G.
    counts_per_rev : float
        Encoder ticks per **motor** revolution, > 0 (a drive encoder on the motor shaft;
        the wheel turns once per ``gear_ratio`` motor turns, 1 without a motor).
    units : {"in", "m", "mm", "cm"}
        The length unit of the parameters (Road Runner's examples use inches).

    Returns
    -------
    dict
        ``inPerTick``, ``lateralInPerTick``, ``trackWidthTicks`` and, with a motor on every
        wheel and a body, ``kS``, ``kV``, ``kA`` [V per tick/s, tick/s²] and ``maxWheelVel``
        [unit/s]; also ``lateralMultiplier`` and ``trackWidth`` [unit] (derived, for
        ``MecanumKinematics``) and ``ticksPerWheelRev``.

    Raises
    ------
    ConfigError
        Every reason the robot is outside Road Runner's model, or a bad count or unit.
    """
    if units not in LENGTH_UNITS:
        raise ConfigError(f"units must be one of {', '.join(LENGTH_UNITS)}, got {units!r}")
    if not (isinstance(counts_per_rev, int | float) and math.isfinite(counts_per_rev)
            and counts_per_rev > 0):  # fmt: skip
        raise ConfigError(f"counts per revolution must be > 0, got {counts_per_rev!r}")
    layout = mecanum_layout(robot, "Road Runner", symmetric=True, roller_angle=None)
    unit = LENGTH_UNITS[units]
    delta = layout.roller_angle
    # cot δ; exactly 1 for the usual 45° (cos and sin of π/4 differ in the last bit).
    lateral = 1.0 if abs(delta - math.pi / 4) < 1e-15 else math.cos(delta) / math.sin(delta)
    if not lateral > 0:
        raise ConfigError(
            f"robot {robot.name!r}: Road Runner needs 0° < δ1 < 90° (a "
            f"positive lateralMultiplier), got {math.degrees(delta):.6g}°"
        )
    motor = robot.motor_of(0)
    ratio = motor.gear_ratio if motor is not None else 1.0
    ticks_per_wheel_rev = counts_per_rev * ratio
    in_per_tick = 2 * math.pi * layout.radius / unit / ticks_per_wheel_rev
    track = (layout.l1 * lateral + layout.d1) / unit
    out = {
        "inPerTick": in_per_tick,
        "lateralInPerTick": in_per_tick / lateral,
        "trackWidthTicks": track / in_per_tick,
        "lateralMultiplier": lateral,
        "trackWidth": track,
        "ticksPerWheelRev": ticks_per_wheel_rev,
    }
    m = drive_feedforward(robot)
    if m is not None:
        # V per (unit/s) of surface speed, times unit per tick: V per tick/s.
        out["kS"] = m["kS"]
        out["kV"] = m["kV"] * unit * in_per_tick
        out["kA"] = m["kA"][0] * unit * in_per_tick  # G central: one kA for every wheel
        out["maxWheelVel"] = m["free_speed"] / unit
    return out


def to_roadrunner(robot: RobotSpec, counts_per_rev: float, units: str = "in") -> str:
    """Java field declarations for Road Runner 1.0's ``MecanumDrive.Params``.

    Raises
    ------
    ConfigError
        As :func:`roadrunner_parameters`.
    """
    from mecanum import __version__

    p = roadrunner_parameters(robot, counts_per_rev, units)
    lines = [
        f"// Road Runner 1.0 MecanumDrive.Params of robot {robot.name!r}, exported by mecanum "
        f"{__version__}",
        f"// (mecanum export --to roadrunner). Lengths in {units}; ticks of the drive encoders "
        f"({num(counts_per_rev)}",
        f"// per motor turn, {num(p['ticksPerWheelRev'])} per wheel turn). Paste into "
        "MecanumDrive.Params.",
        f"// MecanumKinematics(trackWidth = {num(p['trackWidth'])} {units}, "
        f"lateralMultiplier = {num(p['lateralMultiplier'])}):",
        "// lateralMultiplier = cot(roller angle), trackWidth = l * lateralMultiplier + d.",
        f"public double inPerTick = {num(p['inPerTick'])};",
        f"public double lateralInPerTick = {num(p['lateralInPerTick'])};",
        f"public double trackWidthTicks = {num(p['trackWidthTicks'])};",
    ]
    if "kV" in p:
        lines += [
            "// Feedforward from the model (volts per tick/s and tick/s^2); kS = 0: the model",
            "// has no static friction, measure it. kA for driving forward.",
            f"public double kS = {num(p['kS'])};",
            f"public double kV = {num(p['kV'])};",
            f"public double kA = {num(p['kA'])};",
            f"public double maxWheelVel = {num(p['maxWheelVel'])}; // free speed, {units}/s",
        ]
    else:
        lines.append("// No feedforward: it needs a motor on every wheel and the robot's [body].")
    return "\n".join(lines) + "\n"


def read_roadrunner(text: str, *, ticks_per_wheel_rev: float, units: str = "in",
                    name: str = "roadrunner") -> RobotSpec:  # fmt: skip
    """The kinematic robot of ``MecanumDrive.Params`` text (``public double x = v;``).

    Road Runner's parameters fix only T = l·L + d, not l and d apart: the robot read back
    has l = d. Every wheel rate is the same for any split of T (Road Runner's formulas
    above), so its kinematics equal those of the robot that was exported.

    Raises
    ------
    ConfigError
        Naming the parameters that are missing.
    """
    if units not in LENGTH_UNITS:
        raise ConfigError(f"units must be one of {', '.join(LENGTH_UNITS)}, got {units!r}")
    values = {k: float(v) for k, v in
              re.findall(r"public\s+double\s+(\w+)\s*=\s*([-+0-9.eE]+)\s*;", text)}  # fmt: skip
    missing = [k for k in ("inPerTick", "lateralInPerTick", "trackWidthTicks") if k not in values]
    if missing:
        raise ConfigError(f"Road Runner parameters: {', '.join(missing)} missing")
    unit = LENGTH_UNITS[units]
    in_per_tick = values["inPerTick"]
    lateral = in_per_tick / values["lateralInPerTick"]
    track = values["trackWidthTicks"] * in_per_tick * unit  # T [m]
    radius = in_per_tick * ticks_per_wheel_rev / (2 * math.pi) * unit
    delta = math.atan2(1.0, lateral)
    half = track / (lateral + 1.0)  # l = d: T = l (L + 1)
    wheels = tuple(
        WheelSpec(name=n, x=sx * half, y=sy * half, radius=radius, roller_angle=s * delta)
        for n, sx, sy, s in (("front_left", 1, 1, 1), ("front_right", 1, -1, -1),
                             ("rear_left", -1, 1, -1), ("rear_right", -1, -1, 1)))  # fmt: skip
    return RobotSpec(name=name, wheels=wheels)
