"""Trailer models in words: scenario and set names, angles, singular sets, ``trailer --analyze``.

Every sentence a trailer model prints or puts into an error message is written here, from
numbers the other modules compute; nothing here computes physics. Wheels are named
1-based (``{1, 2, 3, 5}``), as files and the command line do; angles in degrees to four
significant digits (``docs/conventions.md``, trailer angles).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from mecanum.frames import wrap_angle

__all__ = [
    "SCENARIO_NAMES",
    "analysis_report",
    "angles_sentence",
    "coordinate_words",
    "dependence_phrase",
    "format_angle",
    "known_set_sentence",
    "set_name",
    "undetermined_phrase",
    "unsolvable_sentence",
    "values_with_words",
]

#: The thesis §2.6 scenarios (:func:`mecanum.trailers.spec.scenario_of`) in words.
SCENARIO_NAMES = {
    1: "conventional trailer wheels, free rod–trailer joint",
    2: "conventional trailer wheels, fixed rod–trailer joint (β = θ)",
    3: "Mecanum trailer wheels, free rod–trailer joint",
    4: "Mecanum trailer wheels, fixed rod–trailer joint (β = θ)",
}

_ROD_WORDS = {
    0.0: "rod and trailer aligned: the straight towing configuration",
    math.pi / 2: "the rod along the trailer axle",
    -math.pi / 2: "the rod along the trailer axle",
    -math.pi: "the trailer folded back onto the rod",
}
_HITCH_WORDS = {
    0.0: "the rod straight behind the robot",
    math.pi / 2: "the rod square to the robot",
    -math.pi / 2: "the rod square to the robot",
    -math.pi: "the rod pointing forward over the robot",
}
_HEADING_WORDS = {
    0.0: "robot and trailer heading the same way",
    -math.pi: "robot and trailer heading opposite ways",
}
_COORDINATE_WORDS = {
    "x": "x",
    "y": "y",
    "psi": "the robot heading ψ",
    "beta": "the rod angle β",
    "theta": "the trailer heading θ",
}


def set_name(known: Sequence[int]) -> str:
    """``{1, 2, 3, 5}``: 0-based wheel indices named 1-based.

    Examples
    --------
    >>> set_name((0, 1, 2, 4))
    '{1, 2, 3, 5}'
    """
    return "{" + ", ".join(str(k + 1) for k in known) + "}"


def format_angle(a: float) -> str:
    """An angle [rad] in degrees, four significant digits; round-off around 0 shows as 0°.

    Examples
    --------
    >>> format_angle(math.pi / 2), format_angle(-1e-17)
    ('90°', '0°')
    """
    d = math.degrees(a)
    return f"{0.0 if abs(d) < 1e-9 else d:.4g}°"


def values_with_words(values: Sequence[float], words: dict[float, str]) -> str:
    """``±90° (meaning) or 180° (meaning)``: angles [rad] grouped by what they mean.

    ``words`` maps angles [rad] to their meaning; values without one are shown plain, a
    value and its negative as ``±``.

    Examples
    --------
    >>> values_with_words([-math.pi / 2, math.pi / 2], {math.pi / 2: "up", -math.pi / 2: "up"})
    '±90° (up)'
    """
    groups: dict[str, list[float]] = {}
    for v in values:
        meaning = next((m for w, m in words.items() if abs(wrap_angle(v - w)) < 1e-9), "")
        key = meaning or f"#{abs(v):.12f}"  # plain values pair up with their negatives
        groups.setdefault(key, []).append(v)
    parts = []
    for meaning, vs in groups.items():
        shown = [
            format_angle(math.pi) if abs(wrap_angle(v + math.pi)) < 1e-12 else format_angle(v)
            for v in vs
        ]
        if len(vs) == 2 and abs(vs[0] + vs[1]) < 1e-12:
            text = "±" + format_angle(abs(vs[0]))
        else:
            text = " or ".join(shown)
        parts.append(text if meaning.startswith("#") else f"{text} ({meaning})")
    return " or ".join(parts)


def coordinate_words(name: str) -> str:
    """A generalized coordinate's name in words (``"psi"`` → the robot heading ψ; ``"phi3"``
    → φ̇3, a wheel rate)."""
    if name in _COORDINATE_WORDS:
        return _COORDINATE_WORDS[name]
    return f"φ̇{name[3:]}"


def angles_sentence(psi: float, beta: float, theta: float, fixed: bool) -> str:
    """``ψ = 0°, β = 90°, θ = 0° (β − θ = 90°, ψ − θ = 0°)``: a configuration's angles [rad].

    For a fixed joint (β ≡ θ) without β.

    Examples
    --------
    >>> angles_sentence(0.0, 0.0, math.pi / 4, fixed=True)
    'ψ = 0°, θ = 45° (ψ − θ = -45°)'
    """
    if fixed:
        return (
            f"ψ = {format_angle(psi)}, θ = {format_angle(theta)} "
            f"(ψ − θ = {format_angle(wrap_angle(psi - theta))})"
        )
    return (
        f"ψ = {format_angle(psi)}, β = {format_angle(beta)}, θ = {format_angle(theta)} "
        f"(β − θ = {format_angle(wrap_angle(beta - theta))}, "
        f"ψ − θ = {format_angle(wrap_angle(psi - theta))})"
    )


def dependence_phrase(coef: np.ndarray, known: Sequence[int], robot_only: bool) -> str:
    """Why known wheel rates cannot all be chosen: the relation ``coef · φ̇_known = 0``.

    ``robot_only``: the relation is the robot's own compatibility relation.
    """
    own = (
        " (the robot's own compatibility relation: any rigid motion of the chassis obeys it)"
        if robot_only
        else ""
    )
    return (
        f"their rates are dependent, every motion obeys {_relation(coef, known)}{own}, so "
        "they cannot all be chosen"
    )


def undetermined_phrase(names: Sequence[str]) -> str:
    """``with them given, x, y are not determined``: coordinates the known rates leave free."""
    return "with them given, " + ", ".join(names) + " are not determined"


def unsolvable_sentence(known: Sequence[int], phrases: Sequence[str]) -> tuple[str, str]:
    """(reason, description) of a known set that never determines the motion."""
    reason = "; ".join(phrases) if phrases else "the known rates do not determine the motion"
    return reason, f"known wheels {set_name(known)}: not solvable: {reason}"


def known_set_sentence(
    known: Sequence[int],
    *,
    fixed: bool,
    rods: Sequence[float] = (),
    hitch: Sequence[float] = (),
    heads: Sequence[float] = (),
    curve: Sequence[tuple[float, float]] = (),
) -> str:
    """Where a solvable known set is singular, in words.

    Parameters
    ----------
    known : sequence of int
        0-based wheels.
    fixed : bool
        A fixed rod–trailer joint: only ``heads`` counts.
    rods, hitch, heads : sequence of float
        Singular values [rad] of β − θ, β − ψ and ψ − θ whatever the other angles.
    curve : sequence of (float, float)
        Further singular configurations (ψ − θ, β − θ) [rad], sorted; four are shown.
    """
    name = f"known wheels {set_name(known)}"
    if fixed:
        if heads:
            return (
                f"{name}: solvable except when the robot's heading relative to the "
                f"trailer is ψ − θ = {values_with_words(heads, _HEADING_WORDS)}"
            )
        return f"{name}: solvable in every configuration"
    parts = []
    if rods:
        parts.append(f"β − θ = {values_with_words(rods, _ROD_WORDS)}")
    if hitch:
        parts.append(f"β − ψ = {values_with_words(hitch, _HITCH_WORDS)}")
    if heads:
        parts.append(f"ψ − θ = {values_with_words(heads, _HEADING_WORDS)}")
    if curve:
        pick = np.linspace(0, len(curve) - 1, min(4, len(curve))).round().astype(int)
        shown = ", ".join(
            f"({format_angle(curve[k][0])}, {format_angle(curve[k][1])})" for k in pick
        )
        parts.append("the configuration lies on a curve of (ψ − θ, β − θ) through " + shown)
    if not parts:
        return f"{name}: solvable in every configuration"
    text = f"{name}: solvable except when " + "; or when ".join(parts)
    if not curve:
        text += ", whatever the other angles"
    return text


def analysis_report(model, known: Sequence[int] | None = None) -> str:
    """What ``mecanum trailer --analyze`` prints: DOF, the known sets that work, where not.

    Parameters
    ----------
    model : ArticulatedModel
    known : sequence of int, optional
        0-based wheels to report on in particular.
    """
    tr = model.trailer
    lines = [
        f"scenario {model.scenario}: {SCENARIO_NAMES[model.scenario]}",
        f"robot {model.robot.name!r}: wheels 1..{model.robot.n_wheels}; trailer wheels "
        f"{model.n_wheels - 1} (left) and {model.n_wheels} (right); rod l = {tr.rod_length:g} "
        f"m, half track p = {tr.half_track:g} m",
        f"{len(model.coordinates)} generalized coordinates ({', '.join(model.coordinates)}), "
        f"{len(model.mechanism.row_labels)} wheel constraints of which {model.rank} are "
        f"independent: {model.dof} degrees of freedom, so {model.dof} wheel rates must be "
        "given (--known, --rates)",
    ]
    sets = model.solvable_known_sets()
    always = [a for a in sets if a.never_singular]
    some = [a for a in sets if a.solvable and not a.never_singular]
    never = [a for a in sets if not a.solvable]
    lines.append(
        f"{len(sets)} sets of {model.dof} known wheels: {len(always)} work in every "
        f"configuration, {len(some)} except in singular configurations, "
        f"{len(never)} never"
    )
    if always:
        lines.append("  always solvable: " + " ".join(set_name(a.known) for a in always))
    for a in some:
        lines.append("  " + a.description)
    for a in never:
        lines.append("  " + a.description)
    if known is not None:
        a = model.known_set(known)
        lines.append(
            f"chosen: {a.description}"
            if not a.never_singular
            else f"chosen: known wheels {set_name(a.known)} work in every configuration"
        )
    return "\n".join(lines)


def _relation(coef: np.ndarray, known: Sequence[int]) -> str:
    """``c1 φ̇i + … = c2 φ̇j + …`` with the largest coefficient 1, positive terms left."""
    coef = coef / np.max(np.abs(coef))
    coef = coef * np.sign(coef[np.flatnonzero(np.abs(coef) > 1e-9)[0]])  # first term positive
    left, right = [], []
    for c, k in zip(coef, known, strict=True):
        if abs(c) < 1e-9:
            continue
        mag = "" if abs(abs(c) - 1) < 1e-9 else f"{abs(c):.6g}·"
        (left if c > 0 else right).append(f"{mag}φ̇{k + 1}")
    return f"{' + '.join(left) or '0'} = {' + '.join(right) or '0'}"
