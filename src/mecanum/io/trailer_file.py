"""Trailer files: the TOML format of DESIGN §5 (``docs/formats.md``) and :class:`TrailerSpec`.

A trailer file (schema 1)::

    schema_version = 1
    [trailer]
    rod_length_m = 0.30            # l: from the robot hitch to the trailer joint (= T by default)
    half_track_m = 0.10            # p: wheel 5 at T + p·e2(θ), wheel 6 at T − p·e2(θ)
    wheel_radius_m = 0.0645        # R_t
    wheel_type = "conventional"    # or "mecanum"
    roller_angle_deg = [45, -45]   # δ5, δ6: required for "mecanum", an error for "conventional"
    joint = "free"                 # rod–trailer joint: "free", or "fixed" (β = θ)
    # optional:
    robot_hitch_x_m = 0.0          # the hitch H on the robot, body frame, from G (default 0, 0)
    robot_hitch_y_m = 0.0
    trailer_hitch_m = 0.0          # the joint J = T + c·e1(θ) on the trailer axis (default 0)
    hitch_angle_limit_deg = 80     # largest |β − ψ| and, for a free joint, |β − θ| (default none)
    rod_mass_kg = 0.0              # dynamics: rod mass and inertia about its midpoint
    rod_inertia_kg_m2 = 0.0
    mass_kg = 0.5                  # dynamics: trailer mass (at T) and inertia about T
    inertia_kg_m2 = 4e-3
    wheel_inertia_axle_kg_m2 = 0.0 # dynamics: each trailer wheel about its axle

Every problem of a file is collected and raised once, as a :class:`ConfigError` whose
``problems`` name the file and the key, e.g.
``trailer.toml: trailer.rod_length_m must be > 0, got -0.3``. Range checks belong to
:class:`TrailerSpec`; this module checks the structure (known and required keys, types)
and places the spec's messages in the file.

``roller_angle_deg`` on a conventional trailer is an error, not ignored: a conventional
wheel has no rollers, so the key can only be a left-over or a wrong ``wheel_type``.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Mapping
from typing import Any

from mecanum.articulated import TrailerSpec, scenario_of
from mecanum.errors import ConfigError
from mecanum.io._toml import exact_degrees as _exact_degrees
from mecanum.io._toml import read_text_file, read_toml
from mecanum.io._toml import show as _show
from mecanum.io._toml import toml_value as _toml_value
from mecanum.io._toml import unknown_keys as _unknown_keys

__all__ = [
    "SCENARIO_WORDS",
    "SCHEMA_VERSION",
    "check_scenario",
    "load_trailer",
    "parse_trailer_toml",
    "scenario_of",
    "trailer_from_dict",
    "trailer_to_dict",
    "trailer_to_toml",
]

#: The trailer-file schema this module reads and writes.
SCHEMA_VERSION = 1

# key -> (spec field, meaning shown when the key is missing)
_REQUIRED_NUMBERS = {
    "rod_length_m": ("rod_length", "l, from the robot hitch to the trailer centre T [m]"),
    "half_track_m": ("half_track", "p, half the distance between the trailer wheels [m]"),
    "wheel_radius_m": ("wheel_radius", "R_t, the trailer wheels' rolling radius [m]"),
}
_CHOICES = {
    "wheel_type": ("wheel_type", ("conventional", "mecanum")),
    "joint": ("joint", ("free", "fixed")),
}
_OPTIONAL_NUMBERS = {
    "trailer_hitch_m": "trailer_hitch",
    "hitch_angle_limit_deg": "hitch_angle_limit",
    "rod_mass_kg": "rod_mass",
    "rod_inertia_kg_m2": "rod_inertia",
    "mass_kg": "mass",
    "inertia_kg_m2": "inertia",
    "wheel_inertia_axle_kg_m2": "wheel_inertia_axle",
}
_HITCH_KEYS = ("robot_hitch_x_m", "robot_hitch_y_m")
_TRAILER_KEYS = (
    *_REQUIRED_NUMBERS,
    "wheel_type",
    "roller_angle_deg",
    "joint",
    *_HITCH_KEYS,
    *_OPTIONAL_NUMBERS,
)
_TOP_KEYS = ("schema_version", "trailer")
#: Values that pass every TrailerSpec check, standing in for missing or invalid keys.
_PLACEHOLDERS = {"rod_length": 1.0, "half_track": 1.0, "wheel_radius": 1.0,
                 "wheel_type": "conventional", "joint": "free"}  # fmt: skip


# -- reading --------------------------------------------------------------------------------


def load_trailer(path: str | os.PathLike) -> TrailerSpec:
    """The trailer described by a trailer file.

    Parameters
    ----------
    path : str or path
        A trailer TOML file (``docs/formats.md``).

    Returns
    -------
    TrailerSpec

    Raises
    ------
    ConfigError
        Listing every problem of the file, each naming the file and the key.

    Examples
    --------
    >>> load_trailer("no-such-trailer.toml")
    Traceback (most recent call last):
    ...
    mecanum.errors.ConfigError: no-such-trailer.toml: no such trailer file
    """
    source = str(path)
    text = read_text_file(path, "trailer")
    return parse_trailer_toml(text, source=source)


def parse_trailer_toml(text: str, *, source: str) -> TrailerSpec:
    """A :class:`TrailerSpec` from the text of a trailer file.

    Parameters
    ----------
    text : str
        TOML text in the format of ``docs/formats.md``.
    source : str
        The file name (or another label) that every message starts with.

    Raises
    ------
    ConfigError
        With every problem found, one line each.

    Examples
    --------
    >>> spec = parse_trailer_toml('''
    ... schema_version = 1
    ... [trailer]
    ... rod_length_m = 0.3
    ... half_track_m = 0.1
    ... wheel_radius_m = 0.0645
    ... wheel_type = "mecanum"
    ... roller_angle_deg = [45, -45]
    ... joint = "fixed"
    ... ''', source="t.toml")
    >>> spec.scenario, spec.roller_angles
    (4, (0.7853981633974483, -0.7853981633974483))
    >>> parse_trailer_toml('''
    ... schema_version = 1
    ... [trailer]
    ... rod_length_m = -0.3
    ... wheel_radius_m = 0.0645
    ... wheel_type = "mecanum"
    ... joint = "free"
    ... colour = "red"
    ... ''', source="t.toml")
    Traceback (most recent call last):
    ...
    mecanum.errors.ConfigError: t.toml: trailer: unknown key 'colour' (known: rod_length_m, half_track_m, wheel_radius_m, wheel_type, roller_angle_deg, joint, robot_hitch_x_m, robot_hitch_y_m, trailer_hitch_m, hitch_angle_limit_deg, rod_mass_kg, rod_inertia_kg_m2, mass_kg, inertia_kg_m2, wheel_inertia_axle_kg_m2)
    t.toml: trailer.half_track_m is missing (p, half the distance between the trailer wheels [m])
    t.toml: trailer.rod_length_m must be > 0, got -0.3
    t.toml: trailer.roller_angle_deg is missing: wheel_type "mecanum" needs the roller angles [δ5, δ6]
    """  # noqa: E501
    data = read_toml(text, source=source)
    return trailer_from_dict(data, source=source)


def _number(value: Any, key: str) -> tuple[float | None, str | None]:
    if isinstance(value, bool) or not isinstance(value, int | float):
        return None, f"trailer.{key} must be a number, got {_show(value)}"
    if not math.isfinite(value):
        return None, f"trailer.{key} must be finite, got {value}"
    return float(value), None


def trailer_from_dict(data: Mapping[str, Any], *, source: str = "trailer") -> TrailerSpec:
    """A :class:`TrailerSpec` from the parsed tables of a trailer file (or a sidecar's).

    The inverse of :func:`trailer_to_dict`; angles in degrees become radians.

    Raises
    ------
    ConfigError
        With every problem found, each line starting with ``source``.
    """
    problems: list[str] = []

    def report(line: str) -> None:
        problems.append(f"{source}: {line}")

    if not isinstance(data, Mapping):
        raise ConfigError(f"{source}: a trailer file must be a table, got {_show(data)}")
    _unknown_keys(data, _TOP_KEYS, "unknown top-level key", report)
    version = data.get("schema_version")
    if "schema_version" not in data:
        report(f"schema_version is missing (expected schema_version = {SCHEMA_VERSION})")
    elif isinstance(version, bool) or not isinstance(version, int) or version != SCHEMA_VERSION:
        # A file of another schema cannot be checked key by key: report the version only.
        raise ConfigError(
            problems=[
                f"{source}: schema_version must be {SCHEMA_VERSION}, got {_show(version)}"
                + (" (this mecanum reads schema 1 only)" if isinstance(version, int) else "")
            ]
        )
    raw = data.get("trailer")
    if "trailer" not in data:
        report(
            "[trailer] is missing: the table with rod_length_m, half_track_m, "
            "wheel_radius_m, wheel_type, joint"
        )
        raise ConfigError(problems=problems)
    if not isinstance(raw, Mapping):
        report(f"trailer must be a table ([trailer]), got {_show(raw)}")
        raise ConfigError(problems=problems)
    _unknown_keys(raw, _TRAILER_KEYS, "trailer: unknown key", report)

    kwargs: dict[str, Any] = {}
    bad: set[str] = set()
    for key, (name, meaning) in _REQUIRED_NUMBERS.items():
        if key not in raw:
            report(f"trailer.{key} is missing ({meaning})")
            bad.add(key)
            kwargs[name] = _PLACEHOLDERS[name]
            continue
        value, problem = _number(raw[key], key)
        if problem:
            report(problem)
            bad.add(key)
            value = _PLACEHOLDERS[name]
        kwargs[name] = value
    for key, (name, choices) in _CHOICES.items():
        shown = " or ".join(f'"{c}"' for c in choices)
        if key not in raw:
            report(f"trailer.{key} is missing ({shown})")
            bad.add(key)
            kwargs[name] = _PLACEHOLDERS[name]
        elif raw[key] not in choices or not isinstance(raw[key], str):
            report(f"trailer.{key} must be {shown}, got {_show(raw[key])}")
            bad.add(key)
            kwargs[name] = _PLACEHOLDERS[name]
        else:
            kwargs[name] = raw[key]
    if "roller_angle_deg" in raw:
        angles = raw["roller_angle_deg"]
        if not isinstance(angles, list) or len(angles) != 2:
            report(
                "trailer.roller_angle_deg must be an array of two angles [δ5, δ6] in "
                f"degrees, got {_show(angles) if not isinstance(angles, list) else angles}"
            )
            bad.add("roller_angle_deg")
        else:
            values = []
            for k, a in enumerate(angles):
                value, problem = _number(a, f"roller_angle_deg[{k + 1}]")
                if problem:
                    report(problem)
                    bad.add("roller_angle_deg")
                values.append(value)
            if "roller_angle_deg" not in bad:
                kwargs["roller_angles"] = tuple(math.radians(v) for v in values)
        if "roller_angle_deg" in bad and kwargs.get("wheel_type") == "mecanum":
            kwargs["roller_angles"] = (math.pi / 2, math.pi / 2)  # placeholder
    hitch = [0.0, 0.0]
    for k, key in enumerate(_HITCH_KEYS):
        if key in raw:
            value, problem = _number(raw[key], key)
            if problem:
                report(problem)
                bad.add(key)
            else:
                hitch[k] = value
    kwargs["robot_hitch"] = tuple(hitch)
    for key, name in _OPTIONAL_NUMBERS.items():
        if key not in raw:
            continue
        value, problem = _number(raw[key], key)
        if problem:
            report(problem)
            bad.add(key)
            continue
        kwargs[name] = math.radians(value) if key.endswith("_deg") else value
    try:
        spec = TrailerSpec(**kwargs)
    except ConfigError as exc:
        for p in exc.problems:
            # A problem about a key already reported (or replaced by a placeholder) is not
            # repeated; a missing wheel_type also hides the roller-angle cross-check.
            keys = set(bad) | ({"roller_angle_deg"} if "wheel_type" in bad else set())
            if not any(re.search(rf"\b{re.escape(k)}\b", p) for k in keys):
                report(p)
        spec = None
    if problems:
        raise ConfigError(problems=problems)
    return spec


# -- scenarios ------------------------------------------------------------------------------


def check_scenario(trailer: TrailerSpec, scenario: int | None, *, source: str = "trailer") -> int:
    """The trailer's scenario, checked against a ``--scenario N`` the user gave.

    Parameters
    ----------
    trailer : TrailerSpec
    scenario : int or None
        What the user asked for (1: conventional/free, 2: conventional/fixed, 3: Mecanum/free,
        4: Mecanum/fixed); None to accept the file's.
    source : str
        The trailer file, for the message.

    Raises
    ------
    ConfigError
        If ``scenario`` is not 1..4 or disagrees with the trailer (an input error).

    Examples
    --------
    >>> t = TrailerSpec(rod_length=0.3, half_track=0.1, wheel_radius=0.0645,
    ...                 wheel_type="conventional", joint="free")
    >>> check_scenario(t, 1)
    1
    >>> check_scenario(t, 3, source="t.toml")
    Traceback (most recent call last):
    ...
    mecanum.errors.ConfigError: --scenario 3 (Mecanum wheels, free joint) disagrees with t.toml: wheel_type = "conventional", joint = "free" is scenario 1 (conventional wheels, free joint)
    """  # noqa: E501
    actual = scenario_of(trailer)
    if scenario is None:
        return actual
    if isinstance(scenario, bool) or not isinstance(scenario, int) or not 1 <= scenario <= 4:
        raise ConfigError(f"--scenario must be 1, 2, 3 or 4, got {scenario!r}")
    if scenario != actual:
        raise ConfigError(
            f"--scenario {scenario} ({SCENARIO_WORDS[scenario]}) disagrees with {source}: "
            f'wheel_type = "{trailer.wheel_type}", joint = "{trailer.joint}" is scenario '
            f"{actual} ({SCENARIO_WORDS[actual]})"
        )
    return actual


#: The four scenarios of thesis §2.6 in words, by number (``--scenario N``).
SCENARIO_WORDS = {
    1: "conventional wheels, free joint",
    2: "conventional wheels, fixed joint",
    3: "Mecanum wheels, free joint",
    4: "Mecanum wheels, fixed joint",
}


# -- writing --------------------------------------------------------------------------------


def trailer_to_dict(trailer: TrailerSpec) -> dict[str, Any]:
    """The trailer as the tables of a trailer file: JSON- and TOML-ready, unit-suffixed keys.

    Optional keys are written only when they differ from their defaults. Used for the
    JSON sidecar of every trailer CSV.

    Examples
    --------
    >>> t = TrailerSpec(rod_length=0.3, half_track=0.1, wheel_radius=0.0645,
    ...                 wheel_type="mecanum", roller_angles=(math.pi / 4, -math.pi / 4),
    ...                 joint="free")
    >>> trailer_to_dict(t)["trailer"]["roller_angle_deg"]
    [45.0, -45.0]
    """
    table: dict[str, Any] = {
        "rod_length_m": float(trailer.rod_length),
        "half_track_m": float(trailer.half_track),
        "wheel_radius_m": float(trailer.wheel_radius),
        "wheel_type": trailer.wheel_type,
    }
    if trailer.roller_angles is not None:
        table["roller_angle_deg"] = [_exact_degrees(a) for a in trailer.roller_angles]
    table["joint"] = trailer.joint
    if tuple(trailer.robot_hitch) != (0.0, 0.0):
        table["robot_hitch_x_m"] = float(trailer.robot_hitch[0])
        table["robot_hitch_y_m"] = float(trailer.robot_hitch[1])
    if trailer.trailer_hitch != 0.0:
        table["trailer_hitch_m"] = float(trailer.trailer_hitch)
    if trailer.hitch_angle_limit is not None:
        table["hitch_angle_limit_deg"] = _exact_degrees(trailer.hitch_angle_limit)
    for key, name in (
        ("rod_mass_kg", "rod_mass"),
        ("rod_inertia_kg_m2", "rod_inertia"),
        ("wheel_inertia_axle_kg_m2", "wheel_inertia_axle"),
    ):
        if getattr(trailer, name) != 0.0:
            table[key] = float(getattr(trailer, name))
    for key, name in (("mass_kg", "mass"), ("inertia_kg_m2", "inertia")):
        if getattr(trailer, name) is not None:
            table[key] = float(getattr(trailer, name))
    return {"schema_version": SCHEMA_VERSION, "trailer": table}


def trailer_to_toml(trailer: TrailerSpec) -> str:
    """The trailer as the text of a trailer file; reads back as the same spec.

    Examples
    --------
    >>> t = TrailerSpec(rod_length=0.3, half_track=0.1, wheel_radius=0.0645,
    ...                 wheel_type="conventional", joint="fixed")
    >>> print(trailer_to_toml(t))
    # mecanum trailer file (docs/formats.md)
    schema_version = 1
    <BLANKLINE>
    [trailer]
    rod_length_m = 0.3
    half_track_m = 0.1
    wheel_radius_m = 0.0645
    wheel_type = "conventional"
    joint = "fixed"
    <BLANKLINE>
    >>> parse_trailer_toml(trailer_to_toml(t), source="t.toml") == t
    True
    """
    data = trailer_to_dict(trailer)
    lines = [
        "# mecanum trailer file (docs/formats.md)",
        f"schema_version = {data['schema_version']}",
        "",
        "[trailer]",
    ]
    lines += [f"{key} = {_toml_value(value)}" for key, value in data["trailer"].items()]
    return "\n".join(lines) + "\n"
