"""URDF export and import (yourdfpy): round trips, hand-written URDFs, bad files."""

from __future__ import annotations

import math

import numpy as np
import pytest
from convert_support import assert_rates_equal, asymmetric_mecanum

from mecanum.convert import from_urdf, to_urdf
from mecanum.errors import InputError
from mecanum.geometry import preset, preset_names
from mecanum.kinematics import KinematicModel

pytest.importorskip("yourdfpy")

#: Masses and inertias go through the URDF's numbers and a few sums.
INERTIA = 1e-12


def _write(tmp_path, text, name="r.urdf"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize("name", [*preset_names(), "asymmetric"])
def test_round_trip_keeps_kinematics_and_inertia(name, tmp_path, twists):
    robot = asymmetric_mecanum() if name == "asymmetric" else preset(name)
    got = from_urdf(_write(tmp_path, to_urdf(robot)))
    back = got.robot
    assert back.name == robot.name
    assert [w.name for w in back.wheels] == [w.name for w in robot.wheels]
    assert_rates_equal(KinematicModel(back).inverse(twists), KinematicModel(robot).inverse(twists),
                       name)  # fmt: skip
    if robot.body is not None:
        assert back.body.mass == pytest.approx(robot.body.mass, rel=INERTIA)
        assert back.body.inertia == pytest.approx(robot.body.inertia, rel=INERTIA)
        for a, b in zip(back.wheels, robot.wheels, strict=True):
            assert a.mass == pytest.approx(b.mass, rel=INERTIA)
            assert a.inertia_axle == pytest.approx(b.inertia_axle, rel=INERTIA, abs=1e-18)
            assert a.inertia_vertical == pytest.approx(b.inertia_vertical, rel=INERTIA,
                                                       abs=1e-18)  # fmt: skip
        assert got.warnings == ()
    else:
        assert "no inertials" in got.warnings[0]


_HAND = """<?xml version="1.0"?>
<robot name="hand">
  <link name="base_footprint"/>
  <joint name="base_joint" type="fixed">
    <parent link="base_footprint"/><child link="chassis"/>
    <origin xyz="0.05 0 0.1" rpy="0 0 0"/>
  </joint>
  <link name="chassis">
    <inertial><origin xyz="0.02 0.01 0"/><mass value="10"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.2"/></inertial>
  </link>
  {wheels}
</robot>
"""
_WHEEL = """
  <joint name="{name}_joint" type="continuous">
    <parent link="chassis"/><child link="{name}"/>
    <origin xyz="{x} {y} -0.05" rpy="{roll} 0 0"/><axis xyz="0 0 {axis}"/>
  </joint>
  <link name="{name}">
    <collision><geometry><cylinder radius="0.05" length="0.03"/></geometry></collision>
  </link>"""


def _hand_urdf(flip_right: bool = True) -> str:
    # wheels turned by roll -90° (z along +y... ) as many CAD exports do: axis z
    wheels = []
    for name, x, y in (("rr", -0.15, -0.2), ("fl", 0.15, 0.2), ("fr", 0.15, -0.2),
                       ("rl", -0.15, 0.2)):  # fmt: skip
        right = y < 0
        axis = -1 if (right and flip_right) else 1
        wheels.append(_WHEEL.format(name=name, x=x, y=y, roll=-math.pi / 2, axis=axis))
    return _HAND.format(wheels="".join(wheels))


def test_hand_written_urdf_without_rollers(tmp_path):
    """Wheel axes given as z of a frame rolled −90° (the axle +y); right wheels flipped; the
    chassis' centre of mass 2 cm ahead of and 1 cm left of its link; no rollers."""
    path = _write(tmp_path, _hand_urdf())
    with pytest.raises(InputError, match="has no roller joints to take the roller angle"):
        from_urdf(path)
    got = from_urdf(path, roller_angles_deg=(45, -45, -45, 45))
    robot = got.robot
    assert got.joints == ("fl_joint", "fr_joint", "rl_joint", "rr_joint")  # mecanum's order
    np.testing.assert_allclose(got.centre_of_mass, [0.07, 0.01], atol=1e-15)
    fl = robot.wheels[0]
    assert (fl.x, fl.y) == pytest.approx((0.15 + 0.05 - 0.07, 0.2 - 0.01), abs=1e-15)
    assert fl.heading == pytest.approx(0.0, abs=1e-15)
    # the flipped right axle: a positive joint rate rolls the wheel backward: heading 180°
    assert abs(robot.wheels[1].heading) == pytest.approx(math.pi, abs=1e-15)
    assert robot.body.mass == 10.0 and robot.body.inertia == pytest.approx(0.2, rel=1e-15)


def test_no_wheel_joints_is_an_input_error_naming_the_file(tmp_path):
    path = _write(tmp_path, _HAND.format(wheels=""))
    with pytest.raises(InputError, match=r"r\.urdf: no wheel joints"):
        from_urdf(path)


def test_wheel_without_geometry_needs_a_radius(tmp_path):
    text = _hand_urdf().replace(
        '<collision><geometry><cylinder radius="0.05" length="0.03"/></geometry></collision>', ""
    )
    path = _write(tmp_path, text)
    with pytest.raises(InputError, match="no cylinder or sphere"):
        from_urdf(path, roller_angles_deg=(45, -45, -45, 45))
    robot = from_urdf(path, roller_angles_deg=(45, -45, -45, 45), wheel_radius=0.05).robot
    assert robot.wheels[0].radius == 0.05


def test_not_a_urdf(tmp_path):
    with pytest.raises(InputError, match="not a URDF"):
        from_urdf(_write(tmp_path, "<robot name='x'><link></robot>"))
    with pytest.raises(InputError, match="no such file"):
        from_urdf(tmp_path / "missing.urdf")


def test_wrong_number_of_roller_angles(tmp_path):
    with pytest.raises(InputError, match="3 roller angles given for 4 wheel joints"):
        from_urdf(_write(tmp_path, _hand_urdf()), roller_angles_deg=(45, -45, 45))
