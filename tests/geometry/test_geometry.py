"""Robot specs: validation, presets, immutability; the motor constants of thesis §2.5."""

from __future__ import annotations

import dataclasses
import math

import pytest

from mecanum.errors import ConfigError
from mecanum.geometry import (
    BodySpec,
    RobotSpec,
    WheelSpec,
    kiwi,
    mecanum_robot,
    preset,
    preset_names,
    x_drive,
)
from mecanum.motor import MAXON_DCX16S, MotorSpec

#: Values that are typed in, or a couple of float operations away from them.
EXACT_REL = 1e-12


def wheel(**overrides) -> WheelSpec:
    base = dict(name="fl", x=0.1, y=0.05, radius=0.01, roller_angle=math.pi / 4)
    base.update(overrides)
    return WheelSpec(**base)


def corners(**overrides) -> tuple[WheelSpec, ...]:
    return tuple(
        wheel(name=n, x=x, y=y, **overrides)
        for n, x, y in (("fl", 0.1, 0.05), ("fr", 0.1, -0.05), ("rl", -0.1, 0.05))
    )


# -- WheelSpec validation ------------------------------------------------------------------
@pytest.mark.parametrize("degrees", [0.0, 180.0, -180.0, 360.0, 1e-8])
def test_degenerate_roller_angle_refused(degrees):
    with pytest.raises(ConfigError, match="roller_angle_deg") as info:
        wheel(roller_angle=math.radians(degrees))
    (problem,) = info.value.problems
    assert problem.startswith("fl: ")  # names the wheel
    assert "sin δ = 0" in problem


@pytest.mark.parametrize("degrees", [90.0, 45.0, -45.0, 1.0, 179.0])
def test_driving_roller_angles_accepted(degrees):
    assert wheel(roller_angle=math.radians(degrees)).roller_angle == math.radians(degrees)


@pytest.mark.parametrize("radius", [-0.05, 0.0, math.nan, math.inf])
def test_bad_radius_refused(radius):
    with pytest.raises(ConfigError, match=r"fl: radius_m must be") as info:
        wheel(radius=radius)
    assert len(info.value.problems) == 1


@pytest.mark.parametrize(("field", "key"), [("x", "x_m"), ("y", "y_m")])
@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_position_refused(field, key, value):
    with pytest.raises(ConfigError, match=rf"fl: {key} must be finite"):
        wheel(**{field: value})


def test_negative_radius_message_names_value():
    with pytest.raises(ConfigError) as info:
        wheel(radius=-0.05)
    assert str(info.value) == "fl: radius_m must be > 0, got -0.05"


def test_every_wheel_problem_reported_at_once():
    with pytest.raises(ConfigError) as info:
        wheel(x=math.nan, radius=-1.0, roller_angle=0.0, mass=-2.0)
    problems = info.value.problems
    assert len(problems) == 4
    for key in ("x_m", "radius_m", "roller_angle_deg", "mass_kg"):
        assert sum(key in p for p in problems) == 1, key
    assert all(p.startswith("fl: ") for p in problems)
    assert str(info.value) == "\n".join(problems)


def test_config_error_is_a_value_error():
    with pytest.raises(ValueError):
        wheel(radius=-1.0)


# -- RobotSpec validation ------------------------------------------------------------------
def test_fewer_than_three_wheels_refused():
    with pytest.raises(ConfigError, match=r"at least 3 wheels.*got 2"):
        RobotSpec(name="r", wheels=corners()[:2])


def test_duplicate_names_refused():
    a, b, c = corners()
    with pytest.raises(ConfigError, match="'fl' is used 2 times") as info:
        RobotSpec(name="r", wheels=(a, dataclasses.replace(b, name="fl"), c))
    assert len(info.value.problems) == 1


def test_coincident_wheels_refused():
    a, b, c = corners()
    with pytest.raises(ConfigError, match=r"'fl' and 'rl' are at the same position \(0.1, 0.05\)"):
        RobotSpec(name="r", wheels=(a, b, dataclasses.replace(c, x=a.x, y=a.y)))


def test_every_robot_problem_reported_at_once():
    a = corners()[0]
    with pytest.raises(ConfigError) as info:
        RobotSpec(name="r", wheels=(a, a))
    problems = info.value.problems
    assert len(problems) == 3
    assert any("at least 3 wheels" in p for p in problems)
    assert any("is used 2 times" in p for p in problems)
    assert any("same position" in p for p in problems)


def test_wheels_list_becomes_tuple():
    robot = RobotSpec(name="r", wheels=list(corners()))
    assert isinstance(robot.wheels, tuple)
    assert robot.n_wheels == 3


# -- presets -------------------------------------------------------------------------------
def test_thesis_preset_values():
    # Thesis §2.2: l1 = l2 = 100 mm, d1 = d2 = 50 mm, δ1 = δ4 = 45°, δ2 = δ3 = −45°, R = 10 mm.
    robot = preset("thesis")
    assert [(w.x, w.y) for w in robot.wheels] == [
        (0.1, 0.05),
        (0.1, -0.05),
        (-0.1, 0.05),
        (-0.1, -0.05),
    ]
    assert [w.radius for w in robot.wheels] == [0.01] * 4
    assert [w.heading for w in robot.wheels] == [0.0] * 4
    deltas = [math.degrees(w.roller_angle) for w in robot.wheels]
    assert deltas == pytest.approx([45.0, -45.0, -45.0, 45.0], rel=EXACT_REL)
    assert [w.name for w in robot.wheels] == [
        "front_left",
        "front_right",
        "rear_left",
        "rear_right",
    ]
    assert robot.motor == MAXON_DCX16S  # thesis §2.5
    assert robot.body is not None


def test_preset_names_and_every_preset_builds():
    names = preset_names()
    assert set(names) >= {"thesis", "kiwi", "x-drive", "nexus100"}
    for name in names:
        assert isinstance(preset(name), RobotSpec)


def test_unknown_preset_lists_known_names():
    with pytest.raises(ConfigError, match="'nope'") as info:
        preset("nope")
    for name in preset_names():
        assert name in str(info.value)


def test_omni_presets_geometry():
    # kiwi: wheels at 60°, −60°, 180° on a circle of 0.15 m, tangential (heading α + 90°), δ = 90°
    k = kiwi()
    for w, alpha in zip(k.wheels, (60.0, -60.0, 180.0), strict=True):
        assert math.hypot(w.x, w.y) == pytest.approx(0.15, rel=EXACT_REL)
        assert math.degrees(math.atan2(w.y, w.x)) == pytest.approx(alpha, rel=EXACT_REL)
        assert math.degrees(w.heading) == pytest.approx(alpha + 90.0, rel=EXACT_REL)
        assert w.roller_angle == pytest.approx(math.pi / 2, rel=EXACT_REL)
    x = x_drive()
    assert [(w.x, w.y) for w in x.wheels] == [(0.2, 0.2), (0.2, -0.2), (-0.2, 0.2), (-0.2, -0.2)]
    assert [round(math.degrees(w.heading), 9) for w in x.wheels] == [135.0, 45.0, 225.0, -45.0]


# -- mecanum_robot -------------------------------------------------------------------------
def test_mecanum_robot_positions_asymmetric():
    robot = mecanum_robot(
        l1=0.12, l2=0.08, d1=0.06, d2=0.045, radius=0.03, roller_angles_deg=(30, -40, -35, 50)
    )
    # 1 front-left (+l1, +d1), 2 front-right (+l1, −d2), 3 rear-left (−l2, +d1), 4 rear-right
    assert [(w.x, w.y) for w in robot.wheels] == [
        (0.12, 0.06),
        (0.12, -0.045),
        (-0.08, 0.06),
        (-0.08, -0.045),
    ]
    deltas = [math.degrees(w.roller_angle) for w in robot.wheels]
    assert deltas == pytest.approx([30.0, -40.0, -35.0, 50.0], rel=EXACT_REL)


def test_mecanum_robot_needs_four_roller_angles():
    with pytest.raises(ConfigError, match="4 values, got 3"):
        mecanum_robot(
            l1=0.1, l2=0.1, d1=0.05, d2=0.05, radius=0.01, roller_angles_deg=(45, -45, -45)
        )


def test_mecanum_robot_reports_every_wheel_problem_at_once():
    with pytest.raises(ConfigError) as info:
        mecanum_robot(
            l1=0.1, l2=0.1, d1=0.05, d2=0.05, radius=-0.01, roller_angles_deg=(45, 0, -45, 45)
        )
    problems = info.value.problems
    # the radius is wrong on all four wheels, the roller angle on front_right (δ = 0)
    assert [p.split(":")[0] for p in problems if "radius_m" in p] == [
        "front_left",
        "front_right",
        "rear_left",
        "rear_right",
    ]
    assert sum("front_right: roller_angle_deg" in p for p in problems) == 1
    assert len(problems) == 5


# -- immutability and hashing --------------------------------------------------------------
def test_specs_are_frozen():
    robot = preset("thesis")
    with pytest.raises(dataclasses.FrozenInstanceError):
        robot.name = "other"
    with pytest.raises(dataclasses.FrozenInstanceError):
        robot.wheels[0].radius = 1.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        MAXON_DCX16S.stall_torque = 1.0
    with pytest.raises(TypeError):
        robot.wheels[0] = robot.wheels[1]  # a tuple


def test_specs_are_hashable_value_objects():
    a, b = preset("thesis"), preset("thesis")
    assert a is not b and a == b and hash(a) == hash(b)
    assert {a: 1}[b] == 1
    # the description is free text, not part of the identity
    assert dataclasses.replace(a, description="other words") == a
    moved = dataclasses.replace(a, wheels=(dataclasses.replace(a.wheels[0], x=0.11), *a.wheels[1:]))
    assert moved != a


def test_body_spec_validation():
    with pytest.raises(ConfigError) as info:
        BodySpec(mass=0.0, inertia=-1.0)
    assert len(info.value.problems) == 2


def test_motor_of_prefers_the_wheel_motor():
    own = MotorSpec(nominal_voltage=12, nominal_torque=0.1, nominal_speed=30, stall_torque=0.5)
    robot = RobotSpec(name="r", wheels=(corners()[0], *corners(motor=own)[1:]), motor=MAXON_DCX16S)
    assert robot.motor_of(0) is MAXON_DCX16S
    assert robot.motor_of(1) is own


# -- motor: thesis §2.5 with the units corrected (ERRATA S7) ---------------------------------
#: The corrected C_v is quoted to 5 significant digits: half a unit in the last place.
FIVE_DIGITS = 0.5e-4


def test_maxon_datasheet_values():
    # thesis §2.5: U_n = 6 V, M_n = 4.04 mN·m, ω_n = 506.8 rad/s, M_1 = 10.5 mN·m
    m = MAXON_DCX16S
    assert (m.nominal_voltage, m.nominal_torque, m.nominal_speed, m.stall_torque) == (
        6.0,
        4.04e-3,
        506.8,
        10.5e-3,
    )


def test_maxon_constants():
    # C_u = M_1/U_n = 10.5 mN·m / 6 V; C_v = (M_1 − M_n)/ω_n = 6.46 mN·m / 506.8 rad/s
    assert MAXON_DCX16S.torque_constant_per_volt == pytest.approx(1.75e-3, rel=EXACT_REL)
    assert MAXON_DCX16S.speed_constant == pytest.approx(1.2747e-5, rel=FIVE_DIGITS)


def test_maxon_constants_return_the_nominal_torque():
    # M = C_u U − C_v ω at the nominal point (6 V, 506.8 rad/s) must be M_n = 4.04 mN·m
    m = MAXON_DCX16S
    torque = m.torque_constant_per_volt * 6.0 - m.speed_constant * 506.8
    assert torque == pytest.approx(4.04e-3, rel=EXACT_REL)
    # and the stall torque at standstill
    assert m.torque_constant_per_volt * 6.0 == pytest.approx(10.5e-3, rel=EXACT_REL)


def test_printed_motor_constants_fail_the_nominal_point():
    # Thesis §2.5 prints C_u = 1.75 N/V and C_v = 0.013 N·s: read as N·m/V and N·m·s/rad they
    # give 10.5 − 6.5884 = 3.9116 N·m at the nominal point, about a thousand times
    # M_n = 4.04e-3 N·m: the unit error of ERRATA S7.
    printed = 1.75 * 6.0 - 0.013 * 506.8
    assert printed == pytest.approx(3.9116, rel=EXACT_REL)
    assert printed / 4.04e-3 > 900


def test_motor_validation():
    with pytest.raises(ConfigError, match="stall_torque_Nm must be > nominal_torque_Nm"):
        MotorSpec(nominal_voltage=6, nominal_torque=0.01, nominal_speed=500, stall_torque=0.005)
    with pytest.raises(ConfigError) as info:
        MotorSpec(nominal_voltage=-6, nominal_torque=0.0, nominal_speed=500, stall_torque=0.01)
    assert len(info.value.problems) == 2
    with pytest.raises(ConfigError, match="efficiency must be <= 1"):
        MotorSpec(
            nominal_voltage=6,
            nominal_torque=0.004,
            nominal_speed=500,
            stall_torque=0.01,
            efficiency=1.5,
        )
