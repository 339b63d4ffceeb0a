"""The chassis' mass properties from the whole robot's, as a user can measure them.

mecanum's G is the centre of mass of the *chassis* (``[body]`` excludes the wheels,
``docs/theory/dynamics.md`` §1): the wheel positions are measured from it and
``[body] inertia_kg_m2`` is the chassis' yaw inertia about it. On the bench one measures
the *whole* robot: four wheel scales give its mass M and its centre of mass c (loads N_i
under the wheel contacts p_i: M g = Σ N_i, c = Σ N_i p_i / Σ N_i), a bifilar pendulum its
yaw inertia J_c about c. With light or symmetric wheels the two centres coincide; with heavy
wheels placed off-centre they do not, and the dynamics notices.

From the wheel masses m_i, their positions p_i (any origin) and their vertical inertias
J_w22,i, the chassis follows exactly (the first moments and the parallel-axis theorem):

    m_G = M − Σ m_i,    g = (M c − Σ m_i p_i) / m_G,    r_i = p_i − g,
    J_Gzz = J_c − Σ (J_w22,i + m_i |p_i − c|²) − m_G |g − c|².

:func:`chassis_from_whole_robot` applies it to a robot whose wheel positions are measured
from any origin; :func:`whole_robot_mass_properties` is its inverse (what the scales and the
pendulum would read); :func:`centre_from_scales` is the scales' formula.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

from mecanum.errors import ConfigError
from mecanum.geometry import BodySpec, RobotSpec

__all__ = ["centre_from_scales", "chassis_from_whole_robot", "whole_robot_mass_properties"]


def centre_from_scales(
    positions: Sequence[tuple[float, float]], loads: Sequence[float]
) -> tuple[tuple[float, float], float]:
    """The whole robot's centre of mass and mass from one scale under each wheel.

    Parameters
    ----------
    positions : sequence of (float, float)
        The contact point of each wheel [m], from any origin, body axes.
    loads : sequence of float
        What each scale reads [kg] (a scale shows N_i / g).

    Returns
    -------
    ((float, float), float)
        The centre c = Σ N_i p_i / Σ N_i [m], in the frame of ``positions``, and the
        mass M = Σ N_i / g [kg].

    Examples
    --------
    >>> centre_from_scales([(0.2, 0.2), (0.2, -0.2), (-0.2, 0.2), (-0.2, -0.2)],
    ...                    [12.0, 10.0, 10.0, 8.0])
    ((0.02, 0.02), 40.0)
    """
    if len(positions) != len(loads) or not loads:
        raise ConfigError(
            f"give one load per wheel position: {len(positions)} position(s), {len(loads)} load(s)"
        )
    total = float(sum(loads))
    if not total > 0:
        raise ConfigError(f"the loads must add up to more than 0 kg, got {total:g}")
    cx = sum(n * p[0] for p, n in zip(positions, loads, strict=True)) / total
    cy = sum(n * p[1] for p, n in zip(positions, loads, strict=True)) / total
    return (cx + 0.0, cy + 0.0), total


def chassis_from_whole_robot(
    robot: RobotSpec,
    *,
    mass: float,
    centre: tuple[float, float] = (0.0, 0.0),
    inertia: float,
) -> RobotSpec:
    """The robot with its chassis' ``body`` and its wheels measured from the chassis' G.

    Parameters
    ----------
    robot : RobotSpec
        The robot with its wheels (positions [m] from any origin, body axes; masses and
        vertical inertias); its ``body``, if any, is replaced.
    mass : float
        M, the whole robot's mass, wheels included [kg].
    centre : (float, float), default (0, 0)
        c, the whole robot's centre of mass [m], in the frame of the wheel positions
        (default: the positions are measured from it).
    inertia : float
        J_c, the whole robot's yaw inertia about the vertical through c [kg·m²].

    Returns
    -------
    RobotSpec
        Wheels at r_i = p_i − g (from the chassis' centre of mass g), ``body`` =
        ``BodySpec(mass=m_G, inertia=J_Gzz)``; everything else as ``robot``.

    Raises
    ------
    ConfigError
        If the wheels weigh as much as the whole robot or more, or the whole robot's
        inertia is less than its wheels' and chassis' parallel-axis terms (the
        measurements disagree).

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> robot = preset("competition")
    >>> m, c, j = whole_robot_mass_properties(robot)
    >>> back = chassis_from_whole_robot(robot, mass=m, centre=c, inertia=j)
    >>> round(back.body.mass, 12) == robot.body.mass, round(back.body.inertia, 12) == round(
    ...     robot.body.inertia, 12)
    (True, True)
    """
    wheels_mass = sum(w.mass for w in robot.wheels)
    m_g = mass - wheels_mass
    if not (math.isfinite(m_g) and m_g > 0):
        raise ConfigError(
            f"the whole robot's mass ({mass:g} kg) must be more than its wheels' "
            f"({wheels_mass:g} kg): the chassis is what remains"
        )
    cx, cy = centre
    gx = (mass * cx - sum(w.mass * w.x for w in robot.wheels)) / m_g
    gy = (mass * cy - sum(w.mass * w.y for w in robot.wheels)) / m_g
    wheel_terms = sum(
        w.inertia_vertical + w.mass * ((w.x - cx) ** 2 + (w.y - cy) ** 2) for w in robot.wheels
    )
    j_g = inertia - wheel_terms - m_g * ((gx - cx) ** 2 + (gy - cy) ** 2)
    if not (math.isfinite(j_g) and j_g > 0):
        raise ConfigError(
            f"the whole robot's yaw inertia ({inertia:g} kg·m²) must be more than the wheels' "
            f"and the chassis' offset terms about its centre of mass "
            f"({inertia - j_g:g} kg·m²): check the inertia, the masses and the positions"
        )
    wheels = tuple(dataclasses.replace(w, x=w.x - gx, y=w.y - gy) for w in robot.wheels)
    return dataclasses.replace(robot, wheels=wheels, body=BodySpec(mass=m_g, inertia=j_g))


def whole_robot_mass_properties(robot: RobotSpec) -> tuple[float, tuple[float, float], float]:
    """What the scales and the pendulum read: the whole robot's mass, centre and inertia.

    Parameters
    ----------
    robot : RobotSpec
        With ``body`` (the chassis at G, the origin of the wheel positions).

    Returns
    -------
    (float, (float, float), float)
        M [kg]; c [m] from G, body frame; J_c about the vertical through c [kg·m²]
        (the I_G of ``docs/theory/dynamics.md`` §1 moved to c).

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> m, c, j = whole_robot_mass_properties(preset("thesis"))
    >>> round(m, 12), c                  # the thesis' wheels sit symmetrically about G
    (0.88, (0.0, 0.0))
    """
    if robot.body is None:
        raise ConfigError(f"robot {robot.name!r} has no [body]: no mass properties to add")
    mass = robot.body.mass + sum(w.mass for w in robot.wheels)
    cx = sum(w.mass * w.x for w in robot.wheels) / mass
    cy = sum(w.mass * w.y for w in robot.wheels) / mass
    about_g = robot.body.inertia + sum(
        w.inertia_vertical + w.mass * (w.x**2 + w.y**2) for w in robot.wheels
    )
    return mass, (cx + 0.0, cy + 0.0), about_g - mass * (cx**2 + cy**2)
