"""Robots and trailers drawn to scale: their outlines in their own frames, and on an axes.

:func:`robot_outline` and :func:`trailer_outline` give the body, wheels and rollers in the
body (trailer) frame [m]; :func:`draw_robot` and :func:`draw_trailer` place them at a pose.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.patches import Polygon

from mecanum.articulated import TrailerSpec
from mecanum.geometry import RobotSpec

__all__ = ["draw_robot", "draw_trailer", "robot_outline", "trailer_outline"]

_BODY_COLOR = "0.35"
_WHEEL_COLOR = "0.15"
_ROLLER_COLOR = "tab:orange"

_TRAILER_COLOR = "tab:purple"
_TRAILER_WHEEL_COLOR = "0.45"
_ROD_COLOR = "0.2"


def robot_outline(robot: RobotSpec) -> dict[str, np.ndarray]:
    """Body-frame polylines of the robot's outline, wheels and contact rollers [m].

    Returns
    -------
    dict
        ``"body"``: (k + 1, 2) closed polygon through the wheel centres (their convex
        hull, counter-clockwise); ``"wheels"``: (n, 5, 2) closed rectangles 2R long
        along each wheel's rolling direction and R wide; ``"rollers"``: (n, 2, 2)
        segments 1.6R long through each wheel centre along the axis of the roller in
        contact with the ground, s = (sin θ, −cos θ), θ = heading + δ (the
        direction of the wheel constraint, ``docs/conventions.md``).

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> robot_outline(preset("thesis"))["body"].round(3).tolist()
    [[0.1, 0.05], [-0.1, 0.05], [-0.1, -0.05], [0.1, -0.05], [0.1, 0.05]]
    """
    centres = np.array([(w.x, w.y) for w in robot.wheels], dtype=float)
    mid = centres.mean(axis=0)
    hull = _convex_hull(centres)
    order = np.argsort(np.arctan2(hull[:, 1] - mid[1], hull[:, 0] - mid[0]) % (2 * math.pi))
    body = hull[order]
    body = np.vstack([body, body[:1]])
    wheels, rollers = [], []
    for w, c in zip(robot.wheels, centres, strict=True):
        e1 = np.array([math.cos(w.heading), math.sin(w.heading)])
        e2 = np.array([-e1[1], e1[0]])
        a, b = w.radius * e1, 0.5 * w.radius * e2
        wheels.append([c + a + b, c - a + b, c - a - b, c + a - b, c + a + b])
        theta = w.heading + w.roller_angle
        s = np.array([math.sin(theta), -math.cos(theta)]) * 0.8 * w.radius
        rollers.append([c - s, c + s])
    return {"body": body, "wheels": np.array(wheels), "rollers": np.array(rollers)}


def _convex_hull(points: np.ndarray) -> np.ndarray:
    """Convex hull (Andrew's monotone chain) of 2-D points; collinear points dropped."""
    pts = sorted({(float(x), float(y)) for x, y in points})
    if len(pts) <= 2:
        return np.array(pts)

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[tuple[float, float]] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list[tuple[float, float]] = []
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def _to_world(points: np.ndarray, pose: Sequence[float]) -> np.ndarray:
    x, y, psi = (float(v) for v in pose)
    c, s = math.cos(psi), math.sin(psi)
    out = np.empty_like(points)
    out[..., 0] = x + c * points[..., 0] - s * points[..., 1]
    out[..., 1] = y + s * points[..., 0] + c * points[..., 1]
    return out


def _draw_wheels(ax, shape, pose, alpha, wheel_color, gid: str, roller_label: str) -> list:
    """The wheels (filled rectangles) and roller lines of an outline at ``pose``: the artists,
    with gids ``{gid}-wheel`` and ``{gid}-roller``."""
    artists: list = []
    for rect in shape["wheels"]:
        patch = Polygon(
            _to_world(rect, pose),
            closed=True,
            facecolor=wheel_color,
            edgecolor="none",
            alpha=alpha,
            gid=f"{gid}-wheel",
        )
        ax.add_patch(patch)
        artists.append(patch)
    for seg in shape["rollers"]:
        seg_w = _to_world(seg, pose)
        artists += ax.plot(
            seg_w[:, 0],
            seg_w[:, 1],
            color=_ROLLER_COLOR,
            lw=1.2,
            alpha=alpha,
            label=roller_label,
            gid=f"{gid}-roller",
        )
    return artists


def draw_robot(
    ax: Axes,
    robot: RobotSpec,
    pose: Sequence[float],
    *,
    alpha: float = 1.0,
    color: str | None = None,
) -> list:
    """Draw the robot at ``pose`` = (x [m], y [m], ψ [rad]) on ``ax``; returns the artists.

    The outline (a line through the wheel centres, in ``color``, default grey), the
    wheels (filled rectangles) and the contact rollers at their angle
    (:func:`robot_outline`). None of the artists has a legend label.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> from mecanum.plotting import new_figure
    >>> ax = new_figure().add_subplot()
    >>> len(draw_robot(ax, preset("thesis"), (0.0, 0.0, 0.0)))   # outline, 4 wheels, 4 rollers
    9
    """
    shape = robot_outline(robot)
    body = _to_world(shape["body"], pose)
    artists = ax.plot(
        body[:, 0],
        body[:, 1],
        color=_BODY_COLOR if color is None else color,
        lw=1.0 if color is None else 1.4,
        alpha=alpha,
        label="_robot outline",
        gid="robot-outline",
    )
    artists += _draw_wheels(ax, shape, pose, alpha, _WHEEL_COLOR, "robot", "_roller")
    return artists


def trailer_outline(trailer: TrailerSpec) -> dict[str, np.ndarray]:
    """Trailer-frame polylines of the trailer's axle, wheels, rollers and joint [m].

    The trailer frame has its origin at the trailer centre T and its x axis along the
    heading e1(θ) (``docs/theory/trailers.md`` (T1)); wheel 5 (left) sits at (0, p),
    wheel 6 (right) at (0, −p).

    Returns
    -------
    dict
        ``"axle"``: (2, 2), wheel 5 centre then wheel 6 centre; ``"wheels"``: (2, 5, 2)
        closed rectangles 2R_t long along e1 and 0.35 R_t wide (a drawing: the spec has
        no wheel width); ``"rollers"``: (2, 2, 2) segments
        1.2R_t long along each ground roller's axis (sin δ, −cos δ) for a Mecanum trailer,
        shape (0, 2, 2) for conventional wheels; ``"joint"``: (2,), the rod's joint
        J = (c, 0); ``"tongue"``: (2, 2), the trailer's own drawbar from T to J (both
        points T when the joint is on the axle, c = 0).

    Examples
    --------
    >>> from mecanum.articulated import TrailerSpec
    >>> tr = TrailerSpec(rod_length=0.3, half_track=0.1, wheel_radius=0.0645,
    ...                  wheel_type="conventional", joint="fixed")
    >>> shape = trailer_outline(tr)
    >>> shape["axle"].tolist(), shape["rollers"].shape
    ([[0.0, 0.1], [0.0, -0.1]], (0, 2, 2))
    """
    p, r = float(trailer.half_track), float(trailer.wheel_radius)
    axle = np.array([[0.0, p], [0.0, -p]])
    wheels, rollers = [], []
    deltas = trailer.roller_angles if trailer.wheel_type == "mecanum" else None
    for k, c in enumerate(axle):
        a, b = np.array([r, 0.0]), np.array([0.0, 0.175 * r])
        wheels.append([c + a + b, c - a + b, c - a - b, c + a - b, c + a + b])
        if deltas is not None:
            s = np.array([math.sin(deltas[k]), -math.cos(deltas[k])]) * 0.6 * r
            rollers.append([c - s, c + s])
    return {
        "axle": axle,
        "wheels": np.array(wheels),
        "rollers": np.array(rollers).reshape(-1, 2, 2),
        "joint": np.array([float(trailer.trailer_hitch), 0.0]),
        "tongue": np.array([[0.0, 0.0], [float(trailer.trailer_hitch), 0.0]]),
    }


def draw_trailer(
    ax: Axes,
    trailer: TrailerSpec,
    pose: Sequence[float],
    *,
    alpha: float = 1.0,
    color: str | None = None,
) -> list:
    """Draw the trailer at ``pose`` = (x_T [m], y_T [m], θ [rad]) on ``ax``; returns the artists.

    The axle between the wheel centres (gid ``"trailer-axle"``, in ``color``, default
    purple), a line from T to the joint J when the joint is off the axle, the wheels
    (filled rectangles, gid ``"trailer-wheel"``) and, for a Mecanum trailer, the ground
    rollers at their angle (gid ``"trailer-roller"``), all drawn to scale
    (:func:`trailer_outline`). None of the artists has a legend label.

    Examples
    --------
    >>> from mecanum.articulated import TrailerSpec
    >>> tr = TrailerSpec(rod_length=0.3, half_track=0.1, wheel_radius=0.0645,
    ...                  wheel_type="mecanum", roller_angles=(0.785, -0.785), joint="fixed")
    >>> from mecanum.plotting import new_figure
    >>> len(draw_trailer(new_figure().add_subplot(), tr, (0.0, 0.0, 0.0)))  # axle, 2 + 2
    5
    """
    shape = trailer_outline(trailer)
    col = _TRAILER_COLOR if color is None else color
    axle = _to_world(shape["axle"], pose)
    artists = ax.plot(
        axle[:, 0],
        axle[:, 1],
        color=col,
        lw=2.0,
        alpha=alpha,
        label="_trailer axle",
        gid="trailer-axle",
    )
    if shape["joint"][0] != 0.0:
        arm = _to_world(np.array([[0.0, 0.0], shape["joint"]]), pose)
        artists += ax.plot(
            arm[:, 0],
            arm[:, 1],
            color=col,
            lw=1.4,
            alpha=alpha,
            label="_trailer arm",
            gid="trailer-arm",
        )
    artists += _draw_wheels(
        ax, shape, pose, alpha, _TRAILER_WHEEL_COLOR, "trailer", "_trailer roller"
    )
    return artists
