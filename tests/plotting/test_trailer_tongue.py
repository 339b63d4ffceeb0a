"""The trailer's tongue: its drawbar from the axle centre T to the joint J (issue 17, item 15).

With ``trailer_hitch_m`` = c > 0 the rod ends at J = T + c e1(θ), ahead of the axle; the
tongue joins J to the axle so that the rod does not end in the air. Checked in the
outline (:func:`mecanum.plotting.trailer_outline`), in the frames of ``mecanum animate``
(the artist's end points against the rod's own end, :meth:`TrailerScene.rod`), and in the
scene the report's canvas draws.
"""

from __future__ import annotations

import math

import numpy as np

from mecanum.animation import _draw_frame, _draw_setup, scene_from_columns
from mecanum.articulated import TrailerSpec
from mecanum.geometry import preset
from mecanum.plotting import new_figure, trailer_outline
from mecanum.report.interactive import scene_json

#: Hitch offset c [m] of the test trailer, and its rod and axle.
C = 0.12
SPEC = TrailerSpec(rod_length=0.3, half_track=0.1, wheel_radius=0.03,
                   wheel_type="conventional", joint="free", trailer_hitch=C)  # fmt: skip
#: Exact geometry up to float round-off of cos/sin products.
EXACT = 1e-12


def _columns(n: int = 5) -> dict[str, np.ndarray]:
    t = np.linspace(0.0, 1.0, n)
    theta = 0.3 * t
    return {"t_s": t, "x_m": 0.5 * t, "y_m": 0.0 * t, "psi_rad": 0.2 * t,
            "beta_rad": theta, "theta_rad": theta,
            "xT_m": 0.5 * t - 0.4 * np.cos(theta), "yT_m": -0.4 * np.sin(theta)}  # fmt: skip


def test_the_outline_has_the_tongue_from_t_to_the_joint():
    shape = trailer_outline(SPEC)
    np.testing.assert_array_equal(shape["tongue"], [[0.0, 0.0], [C, 0.0]])
    np.testing.assert_array_equal(shape["tongue"][1], shape["joint"])


def test_the_animation_frames_draw_the_tongue_to_the_rods_end():
    scene = scene_from_columns(_columns(), preset("thesis"), SPEC)
    ax = new_figure().add_subplot()
    art = _draw_setup(scene, ax)
    flagged = np.zeros((scene.frames, len(scene.robot.wheels)), dtype=bool)
    for k in range(scene.frames):
        _draw_frame(scene, art, k, 1.0, flagged)
        xs, ys = art["tongue"].get_data()
        th = scene.trailer.theta[k]
        start, end = np.array([xs[0], ys[0]]), np.array([xs[1], ys[1]])
        np.testing.assert_allclose(start, scene.trailer.centre[k], atol=EXACT)
        np.testing.assert_allclose(
            end - start, C * np.array([math.cos(th), math.sin(th)]), atol=EXACT
        )
        # The rod ends where the tongue does: at the joint J.
        np.testing.assert_allclose(end, scene.trailer.rod(scene.pose)[k][1], atol=EXACT)


def test_the_reports_canvas_gets_the_tongue():
    scene = scene_from_columns(_columns(), preset("thesis"), SPEC)
    data = scene_json(scene)
    assert data["trailer"]["outline"]["tongue"] == [[0.0, 0.0], [C, 0.0]]
    assert data["trailer"]["trailer_hitch"] == C
