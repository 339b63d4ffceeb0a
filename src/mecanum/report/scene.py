"""The robot animation of a report: a :class:`mecanum.animation.Scene` as page data and element.

* :func:`scene_json` — the JSON-ready data of a scene for ``static/animation.js``: the
  result's columns at the frames exactly (Python's shortest round-trip ``repr``), the
  robot's and trailer's outlines (with the trailer's tongue), the highlight flags;
* :class:`AnimationBlock` — the canvas, its controls (play, pause, scrub, speed, follow)
  and the data, as one ``<figure>``.

Both are re-exported by :mod:`mecanum.report.interactive`, where they were first.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mecanum.report._embed import _esc, _exact, _finite, script_json

__all__ = ["AnimationBlock", "scene_json"]


def scene_json(scene) -> dict[str, Any]:
    """The JSON-ready data of a :class:`mecanum.animation.Scene` for ``animation.js``.

    ``columns`` holds the result's values at the frames exactly; ``rows`` says which
    CSV rows (0-based) they are.
    """
    robot = scene.robot

    def flags(a):
        return None if a is None else np.asarray(a, dtype=np.int8).tolist()

    data: dict[str, Any] = {
        "name": robot.name,
        "rows": [int(r) for r in scene.rows],
        "columns": {k: _exact(v) for k, v in scene.columns.items()},
        "wheels": [
            {
                "name": w.name,
                "x": w.x,
                "y": w.y,
                "radius": w.radius,
                "heading": w.heading,
                "roller_angle": w.roller_angle,
            }
            for w in robot.wheels
        ],
        "outline": {k: _exact(v) for k, v in scene.outline.items()},
        "flags": {
            "slip": flags(scene.slipping),
            "voltage": flags(scene.at_voltage_limit),
            "current": flags(scene.over_current),
        },
        "limits": _finite(scene.limits),
        "notes": list(scene.notes),
        "trailer": None,
    }
    if scene.trailer is not None:
        spec = scene.trailer.spec
        data["trailer"] = {
            "outline": {k: _exact(v) for k, v in scene.trailer.outline.items()},
            "robot_hitch": [float(v) for v in spec.robot_hitch],
            "trailer_hitch": float(spec.trailer_hitch),
            "wheel_type": spec.wheel_type,
            "joint": spec.joint,
        }
    return data


@dataclass(frozen=True, slots=True)
class AnimationBlock:
    """The canvas animation of a scene, with play, pause, a scrub slider and speeds.

    Attributes
    ----------
    scene : mecanum.animation.Scene
    title : str
    element_id : str, optional
    """

    scene: Any
    title: str = "Animation"
    element_id: str | None = None
    notes: tuple[str, ...] = field(default=())

    def render(self, uid: str) -> str:
        """The animation's element: canvas, controls and its data, ``uid`` unique."""
        data = scene_json(self.scene)
        frames = self.scene.frames
        ident = f' id="{_esc(self.element_id)}"' if self.element_id else ""
        speeds = "".join(
            f'<option value="{s}"{" selected" if s == 1 else ""}>{s}×</option>'
            for s in (0.1, 0.25, 0.5, 1, 2, 5, 10)
        )
        notes = [*self.notes, *self.scene.notes]
        return (
            f'<figure class="anim-figure"{ident}><h3>{_esc(self.title)}</h3>'
            f'<div class="anim" id="{_esc(uid)}" data-scene="{_esc(uid)}-data" data-frame="0" '
            f'data-frames="{frames}">'
            '<canvas class="anim-canvas" width="900" height="520">The animation needs '
            "JavaScript and a canvas.</canvas>"
            '<div class="anim-controls">'
            '<button type="button" class="anim-play">▶ play</button>'
            f'<input type="range" class="anim-scrub" min="0" max="{max(frames - 1, 0)}" '
            'value="0" step="1" aria-label="frame">'
            f'<label>speed <select class="anim-speed">{speeds}</select></label>'
            '<label><input type="checkbox" class="anim-follow"> follow the robot</label>'
            '<span class="anim-time">t = 0 s</span></div>'
            '<div class="anim-status"></div></div>'
            f'<script type="application/json" id="{_esc(uid)}-data">{script_json(data)}</script>'
            "<figcaption>Grey: the path of G (blue: travelled so far); the robot's outline "
            "through its wheel centres, wheels in dark grey with their ground roller's axis "
            "(orange); green arrows: each wheel's rolling speed φ̇_i R_i along its rolling "
            "direction (to scale between wheels and frames). A wheel turns red (and is ringed) "
            "where it slips (|λ_i| > μ N_i) and orange where its motor is at a limit "
            "(|U_i| ≥ U_n or |I_i| above its current limit). 'Follow the robot' zooms to a "
            "window of eight robot sizes around G. With a trailer: the rod from the robot hitch to "
            "the trailer joint, the trailer axle and wheels (purple), the path of T (pink)."
            + (" " + " ".join(f"Not shown: {n}." for n in notes) if notes else "")
            + "</figcaption></figure>"
        )
