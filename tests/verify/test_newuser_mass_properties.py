"""Issue 17, item 6: the whole robot as weighed, the chassis as the model takes it."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from mecanum.dynamics.reduced import DynamicModel
from mecanum.errors import ConfigError
from mecanum.verify.mass_properties import (
    centre_from_scales,
    chassis_from_whole_robot,
    whole_robot_mass_properties,
)
from robots import off_centre_robot

#: Sums of a few products of numbers of order 1: round-off.
ROUND_OFF = 1e-12
#: Where the user's tape measure started: an origin that is not G.
ORIGIN = np.array([0.031, -0.017])


def _rotation_inertia(robot, centre) -> float:
    """J about the vertical through ``centre`` (body frame, from G) from the dynamics' own
    rigid mass matrix: 2T/ω² for a rotation about that point (ν = ω (c_y, −c_x, 1))."""
    model = DynamicModel(robot)
    m = model.mass
    beta = model.beta
    rigid = np.array(
        [[m.mass, 0, beta[0]], [0, m.mass, beta[1]], [beta[0], beta[1], m.yaw_inertia]]
    )
    nu = np.array([centre[1], -centre[0], 1.0])
    return float(nu @ rigid @ nu)


def test_heavy_off_centre_wheels_round_trip():
    """Wheels of 0.5 kg around a 2 kg chassis: the whole robot's centre is 1.3 cm from G."""
    robot = off_centre_robot()
    mass, centre, inertia = whole_robot_mass_properties(robot)
    assert np.hypot(*centre) > 0.01  # the premise: the two centres differ
    assert inertia == pytest.approx(_rotation_inertia(robot, centre), abs=ROUND_OFF)
    # The bench: positions measured from ORIGIN (G is at −ORIGIN there), centre likewise.
    measured = dataclasses.replace(
        robot,
        body=None,
        wheels=tuple(
            dataclasses.replace(w, x=w.x + ORIGIN[0], y=w.y + ORIGIN[1]) for w in robot.wheels
        ),
    )
    back = chassis_from_whole_robot(
        measured, mass=mass, centre=tuple(np.add(centre, ORIGIN)), inertia=inertia
    )
    assert back.body.mass == pytest.approx(robot.body.mass, abs=ROUND_OFF)
    assert back.body.inertia == pytest.approx(robot.body.inertia, abs=ROUND_OFF)
    for a, b in zip(back.wheels, robot.wheels, strict=True):
        assert (a.x, a.y) == pytest.approx((b.x, b.y), abs=ROUND_OFF)


def test_scales_give_the_load_weighted_centre():
    # Static loads of a rigid body on four supports meet Σ N = M and Σ N p = M c (moment
    # balance). The planar loads N = M/4 + a x + b y of c = (0.05, −0.02), M = 10 kg on a
    # 0.4 × 0.3 m rectangle: a = M c_x / Σx² = 3.125, b = M c_y / Σy² = −20/9.
    p = [(0.2, 0.15), (0.2, -0.15), (-0.2, 0.15), (-0.2, -0.15)]
    loads = [2.5 + 3.125 * x - 20 / 9 * y for x, y in p]
    (cx, cy), m = centre_from_scales(p, loads)
    assert m == pytest.approx(10.0) and (cx, cy) == pytest.approx((0.05, -0.02), abs=ROUND_OFF)


def test_inconsistent_measurements_are_refused():
    robot = off_centre_robot()
    with pytest.raises(ConfigError, match="more than its wheels'"):
        chassis_from_whole_robot(robot, mass=1.5, inertia=1.0)
    with pytest.raises(ConfigError, match="yaw inertia"):
        chassis_from_whole_robot(robot, mass=4.0, inertia=0.01)
