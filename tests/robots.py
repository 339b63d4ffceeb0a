"""The test robots that more than one test module uses, each defined once.

Made-up robots with SI values of order one, chosen so that no term of the physics
vanishes by symmetry: the centre of mass G off the wheels' centre (l1 ≠ l2, d1 ≠ d2),
unequal roller angles, wheel masses and inertias. They differ in their numbers, and each
test keeps the robot it was written with (its tolerances were sized on it), so they are
separate functions with the numbers in their docstrings. The thesis robot is the
``thesis`` fixture of tests/conftest.py (``preset("thesis")``).

Geometry (thesis §2.2, ``mecanum_robot``): wheel 1 front left at (l1, d1), wheel 2 front
right at (l1, −d2), wheel 3 rear left at (−l2, d1), wheel 4 rear right at (−l2, −d2) [m].
"""

from __future__ import annotations

from mecanum.geometry import BodySpec, RobotSpec, kiwi, mecanum_robot
from mecanum.motor import MAXON_DCX16S, MotorSpec

__all__ = [
    "asymmetric_robot",
    "driven_off_centre_robot",
    "light_off_centre_robot",
    "massive_kiwi",
    "off_centre_robot",
    "printed_asymmetric_robot",
]


def off_centre_robot(motor: MotorSpec | None = None) -> RobotSpec:
    """Off-centre G (β ≠ 0, so M depends on ψ), unequal rollers, heavy wheels.

    l1, l2, d1, d2 = 0.12, 0.08, 0.06, 0.04 m, R = 0.03 m, δ = (40, −50, −45, 45)°;
    (m_G, J_G, m_w, J_w,vertical, J_w,axle) = (2, 3, 0.5, 0.2, 0.3) SI; ``motor`` on every
    wheel (none by default). Used by the dynamics, batch and benchmark tests.
    """
    return mecanum_robot(
        l1=0.12, l2=0.08, d1=0.06, d2=0.04, radius=0.03, roller_angles_deg=(40, -50, -45, 45),
        body=BodySpec(mass=2.0, inertia=3.0), wheel_mass=0.5, wheel_inertia_vertical=0.2,
        wheel_inertia_axle=0.3, motor=motor,
    )  # fmt: skip


def driven_off_centre_robot(motor: MotorSpec | None = MAXON_DCX16S) -> RobotSpec:
    """:func:`off_centre_robot` with, by default, the Maxon DCX 16 S (thesis §2.5) on every
    wheel. Used by the batch tests, which drive it by torques and by voltages."""
    return off_centre_robot(motor)


def light_off_centre_robot(motor: MotorSpec | None = MAXON_DCX16S) -> RobotSpec:
    """The layout and rollers of :func:`off_centre_robot` with light wheels and a motor.

    l1, l2, d1, d2 = 0.12, 0.08, 0.06, 0.04 m, R = 0.03 m, δ = (40, −50, −45, 45)°;
    (m_G, J_G, m_w, J_w,vertical, J_w,axle) = (2, 0.03, 0.2, 1e-4, 2e-4) SI; by default the
    Maxon DCX 16 S (thesis §2.5) on every wheel. Used by the allocation tests.
    """
    return mecanum_robot(
        l1=0.12,
        l2=0.08,
        d1=0.06,
        d2=0.04,
        radius=0.03,
        roller_angles_deg=(40, -50, -45, 45),
        body=BodySpec(mass=2.0, inertia=0.03),
        wheel_mass=0.2,
        wheel_inertia_vertical=1e-4,
        wheel_inertia_axle=2e-4,
        motor=motor,
    )


def asymmetric_robot() -> RobotSpec:
    """Off-centre G and four different roller angles, named ``"asymmetric"``.

    l1, l2, d1, d2 = 0.12, 0.08, 0.06, 0.045 m, R = 0.03 m, δ = (30, −40, −35, 50)°;
    (m_G, J_G, m_w, J_w,axle, J_w,vertical) = (2, 0.3, 0.5, 0.2, 0.3) SI. Used by the
    symbolic-derivation and reduced/KKT tests.
    """
    return mecanum_robot(
        l1=0.12,
        l2=0.08,
        d1=0.06,
        d2=0.045,
        radius=0.03,
        roller_angles_deg=(30.0, -40.0, -35.0, 50.0),
        name="asymmetric",
        body=BodySpec(mass=2.0, inertia=0.3),
        wheel_mass=0.5,
        wheel_inertia_axle=0.2,
        wheel_inertia_vertical=0.3,
    )


def printed_asymmetric_robot(**inertia: float) -> RobotSpec:
    """Off-centre G with unusual roller angles, for the thesis' printed equations.

    l1, l2, d1, d2 = 0.12, 0.08, 0.06, 0.04 m, R = 0.03 m, δ = (40, −50, −35, 55)°;
    by default (m_G, J_G, m_w, J_w,vertical, J_w,axle) = (2, 3, 0.5, 0.2, 0.3) SI, each
    replaceable by keyword: ``body_mass``, ``body_inertia``, ``wheel_mass``,
    ``wheel_inertia_vertical``, ``wheel_inertia_axle``.
    """
    values = dict(
        body_mass=2.0,
        body_inertia=3.0,
        wheel_mass=0.5,
        wheel_inertia_vertical=0.2,
        wheel_inertia_axle=0.3,
    )
    values.update(inertia)
    return mecanum_robot(
        l1=0.12,
        l2=0.08,
        d1=0.06,
        d2=0.04,
        radius=0.03,
        roller_angles_deg=(40, -50, -35, 55),
        body=BodySpec(mass=values["body_mass"], inertia=values["body_inertia"]),
        wheel_mass=values["wheel_mass"],
        wheel_inertia_axle=values["wheel_inertia_axle"],
        wheel_inertia_vertical=values["wheel_inertia_vertical"],
    )


def massive_kiwi() -> RobotSpec:
    """The kiwi preset's three omni wheels (with headings) given masses.

    (m_G, J_G, m_w, J_w,axle, J_w,vertical) = (1.5, 0.02, 0.2, 1e-4, 6e-5) SI.
    """
    return kiwi(
        body=BodySpec(mass=1.5, inertia=0.02),
        wheel_mass=0.2,
        wheel_inertia_axle=1e-4,
        wheel_inertia_vertical=6e-5,
    )
