"""Helpers of the converter tests: the rate comparison and a robot off every symmetry."""

from __future__ import annotations

import dataclasses

import numpy as np

from mecanum.geometry import BodySpec, mecanum_robot
from mecanum.motor import REV_NEO

__all__ = ["assert_rates_equal", "asymmetric_mecanum"]


def assert_rates_equal(got, expected, what=""):
    """Equal to 1e-12 of the largest wheel rate (float64 round-off of a few operations)."""
    got, expected = np.asarray(got), np.asarray(expected)
    scale = np.abs(expected).max()
    err = np.abs(got - expected).max()
    assert err <= 1e-12 * scale, f"{what}: max error {err:.3g} of {scale:.3g}"


def asymmetric_mecanum(radii=(0.05, 0.05, 0.05, 0.05), delta=45.0):
    """G off the wheels' centre (l1 ≠ l2, d1 ≠ d2), a NEO per wheel at 10:1, a body."""
    robot = mecanum_robot(l1=0.23, l2=0.17, d1=0.21, d2=0.19, radius=radii[0],
                          roller_angles_deg=(delta, -delta, -delta, delta),
                          body=BodySpec(mass=20.0, inertia=0.6), wheel_mass=0.4,
                          wheel_inertia_axle=4e-4, wheel_inertia_vertical=2.5e-4,
                          name="asymmetric")  # fmt: skip
    wheels = tuple(dataclasses.replace(w, radius=r) for w, r in zip(robot.wheels, radii,
                                                                     strict=True))  # fmt: skip
    return dataclasses.replace(
        robot, wheels=wheels, motor=dataclasses.replace(REV_NEO, gear_ratio=10.0)
    )
