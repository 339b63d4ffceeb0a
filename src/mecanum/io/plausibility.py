"""Plausibility warnings for a robot file: values that are allowed but look like unit slips.

A robot file gives lengths in metres, masses in kilograms and angles in degrees. A value
typed in another unit (``radius_m = 50`` meant as millimetres, ``mass_kg = 3000`` as grams,
``roller_angle_deg = 1.047`` as radians) is a valid number and loads; the run then answers
for a different robot, silently. :func:`plausibility_warnings` names such values, each
with the file, the key, what is unusual and the likely slip. The values stay allowed: a
warning is not an error (a 3 t industrial platform exists, a 50 m wheel does not, but
neither breaks the model).

The ranges are deliberately wide — they hold every robot of the presets, the examples and
the robots of ANCHORS (FRC, hobby, industrial platforms up to ~1 t) — so that a warning
is worth reading.
"""

from __future__ import annotations

import math

from mecanum.geometry import RobotSpec

__all__ = ["plausibility_warnings"]

#: A wheel radius above this [m] is more likely millimetres than metres (the largest
#: industrial Mecanum wheels are ~0.3 m in radius).
MAX_RADIUS_M = 1.0
#: A wheel centre farther than this from G [m] is more likely millimetres.
MAX_OFFSET_M = 10.0
#: A chassis mass above this [kg] is more likely grams (heavy industrial platforms aside).
MAX_BODY_MASS_KG = 1000.0
#: A wheel mass above this [kg] is more likely grams.
MAX_WHEEL_MASS_KG = 100.0
#: A roller angle smaller than this [deg] is more likely radians: the wheel would need
#: 1/sin δ > 11 times the rates of an omni wheel for the same motion.
MIN_ROLLER_DEG = 5.0
#: A heading within this [deg] of a multiple of 15° when read as radians, while not a
#: whole number of degrees itself, is more likely radians (1.5708 for 90°).
RADIAN_MATCH_DEG = 0.05


def _where(index: int, name: str) -> str:
    return f"wheels[{index}] ({name})"


def _g(value: float) -> str:
    return f"{value:.6g}"


def _radians_typed(value_deg: float) -> float | None:
    """The degrees a heading written in radians meant, or None if it does not look so."""
    if value_deg == 0 or float(value_deg).is_integer() or abs(value_deg) > 2 * math.pi + 0.01:
        return None
    meant = math.degrees(value_deg)
    nearest = 15.0 * round(meant / 15.0)
    if nearest != 0 and abs(meant - nearest) < RADIAN_MATCH_DEG:
        return nearest
    return None


def plausibility_warnings(robot: RobotSpec, source: str) -> list[str]:
    """Lines naming the values of a robot that look like unit slips (``[]`` if none).

    Parameters
    ----------
    robot : RobotSpec
        The robot as loaded (SI units, angles in radians).
    source : str
        The file it came from; every line starts with it.

    Returns
    -------
    list of str
        One line per value: ``FILE: KEY = VALUE is ...; if it is in UNIT, write ...``.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> plausibility_warnings(preset("competition"), "competition.toml")
    []
    >>> import dataclasses, math
    >>> r = preset("thesis")
    >>> w = dataclasses.replace(r.wheels[0], roller_angle=math.radians(1.047))
    >>> r = dataclasses.replace(r, wheels=(w, *r.wheels[1:]))
    >>> print(plausibility_warnings(r, "my.toml")[0])  # doctest: +NORMALIZE_WHITESPACE
    my.toml: wheels[1] (front_left): roller_angle_deg = 1.047 is a roller angle of 1.047°,
    which needs wheel rates 54.7 times those of an omni wheel; if it is in radians
    (1.047 rad = 59.9887°), write roller_angle_deg = 60
    """
    out: list[str] = []
    for i, w in enumerate(robot.wheels, 1):
        where = f"{source}: {_where(i, w.name)}"
        if w.radius > MAX_RADIUS_M:
            out.append(
                f"{where}: radius_m = {_g(w.radius)} is a wheel of {_g(2 * w.radius)} m "
                f"diameter; if it is in millimetres, write radius_m = {_g(w.radius / 1000)}"
            )
        for key, value in (("x_m", w.x), ("y_m", w.y)):
            if abs(value) > MAX_OFFSET_M:
                out.append(
                    f"{where}: {key} = {_g(value)} puts the wheel {_g(abs(value))} m from G; "
                    f"if it is in millimetres, write {key} = {_g(value / 1000)}"
                )
        delta = math.degrees(w.roller_angle)
        if 0 < abs(delta) < MIN_ROLLER_DEG:
            factor = 1.0 / abs(math.sin(w.roller_angle))
            meant = _radians_typed(round(delta, 9))
            suggest = _g(math.degrees(delta)) if meant is None else _g(meant)
            out.append(
                f"{where}: roller_angle_deg = {_g(delta)} is a roller angle of {_g(delta)}°, "
                f"which needs wheel rates {factor:.3g} times those of an omni wheel; if it is "
                f"in radians ({_g(delta)} rad = {_g(math.degrees(delta))}°), write "
                f"roller_angle_deg = {suggest}"
            )
        heading = math.degrees(w.heading)
        meant = _radians_typed(round(heading, 9))
        if meant is not None:
            out.append(
                f"{where}: heading_deg = {_g(heading)} is a heading of {_g(heading)}°, read "
                f"as radians {_g(math.degrees(heading))}°; if it is in radians, write "
                f"heading_deg = {_g(meant)}"
            )
        if w.mass > MAX_WHEEL_MASS_KG:
            out.append(
                f"{where}: mass_kg = {_g(w.mass)} is a wheel of {_g(w.mass)} kg; if it is in "
                f"grams, write mass_kg = {_g(w.mass / 1000)}"
            )
    body = robot.body
    if body is not None:
        if body.mass > MAX_BODY_MASS_KG:
            out.append(
                f"{source}: body: mass_kg = {_g(body.mass)} is a chassis of {_g(body.mass / 1000)} "
                f"t; if it is in grams, write mass_kg = {_g(body.mass / 1000)}"
            )
        heavy = [i for i, w in enumerate(robot.wheels, 1) if w.mass > body.mass]
        if heavy and body.mass <= MAX_BODY_MASS_KG:
            names = ", ".join(f"wheels[{i}]" for i in heavy)
            out.append(
                f"{source}: {names}: mass_kg is more than the chassis' body mass_kg = "
                f"{_g(body.mass)}; is one of them in grams? ([body] is the chassis without "
                "its wheels)"
            )
    return out
