"""Issue 17, item 4: what allocate's comparison and energy figures assume, said aloud; the
layout's compatibility relations in their simplest form."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mecanum.geometry import RobotSpec, WheelSpec, preset
from mecanum.jobs import AllocateJob, LayoutJob
from mecanum.jobs.kinematic import layout_data, layout_relations
from mecanum.kinematics import KinematicModel

#: Simpson on the clipped power against the trapezoid rule on the same 64 samples: the kinks
#: where the power changes sign cost O(dt²) of the energy; 1 % is far above it.
QUADRATURE = 1e-2


@pytest.fixture(scope="module")
def traction_limited():
    """The competition robot on a slippery floor: the proportional split breaks the traction
    limit, and the bounded allocation that limits the damage costs a little more energy."""
    job = AllocateJob(
        robot=preset("competition"),
        x="sin(t)",
        y="0.5*sin(2*t)",
        psi="0.5*sin(t)",
        t_end=6.3,
        dt=0.1,
        mu=0.02,
    )
    return job.run()


def test_a_negative_saving_says_the_proportional_split_breaks_the_limits(traction_limited):
    saved = traction_limited.sidecar["energy"]["saving_vs_proportional"]
    assert saved["saved"] < 0
    assert saved["proportional_within_limits"] is False
    assert saved["proportional_infeasible_samples"] > 0
    (line,) = [s for s in traction_limited.summary if s.startswith("against the proportional")]
    assert "the proportional split breaks the limits at" in line
    assert "no alternative (meeting them costs more)" in line


def test_electrical_energy_says_it_assumes_lossless_regeneration(traction_limited):
    result = traction_limited.value
    energy = traction_limited.sidecar["energy"]
    # Independently: the trapezoid rule on the drawn power only.
    p = np.maximum(result.electrical_power, 0.0)
    drawn = float(np.trapezoid(p, result.t))
    assert energy["electrical_without_regeneration_J"] == pytest.approx(drawn, rel=QUADRATURE)
    assert energy["electrical_without_regeneration_J"] > energy["electrical_J"]
    assert "without regeneration" in traction_limited.summary[0]
    assert "returned to the supply without loss" in traction_limited.summary[0]


def test_feasible_proportional_split_is_within_the_limits():
    result = AllocateJob(robot=preset("thesis"), x="0.1*t", y="0", t_end=1.0, dt=0.5).run()
    saved = result.sidecar["energy"]["saving_vs_proportional"]
    assert saved["proportional_within_limits"] is True
    assert "breaks the limits" not in "\n".join(result.summary)


def _six_wheels() -> RobotSpec:
    """Six Mecanum wheels in three axles at x = 0.3, 0, −0.3 m, track 0.4 m."""
    wheels = []
    for i, (x, y, d) in enumerate(
        [
            (0.3, 0.2, 45),
            (0.3, -0.2, -45),
            (0, 0.2, -45),
            (0, -0.2, 45),
            (-0.3, 0.2, -45),
            (-0.3, -0.2, 45),
        ],
        1,
    ):
        wheels.append(WheelSpec(name=f"w{i}", x=x, y=y, radius=0.05, roller_angle=math.radians(d)))
    return RobotSpec(name="six", wheels=tuple(wheels))


def test_six_wheels_show_the_axle_relations():
    robot = _six_wheels()
    model = KinematicModel.of(robot)
    relations = layout_relations(model)
    texts = [t for _, t in relations]
    assert texts[:2] == ["φ̇1 + φ̇2 - φ̇3 - φ̇4 = 0", "φ̇1 + φ̇2 - φ̇5 - φ̇6 = 0"]
    W = np.array([c for c, _ in relations])
    # Each is a relation of every rigid motion (W J_B = 0), and together they span the
    # report's orthonormal relations (same row space, rank 3).
    np.testing.assert_allclose(W @ model.jacobian, 0.0, atol=1e-12)
    stacked = np.vstack([W, model.report().compatibility])
    assert np.linalg.matrix_rank(W) == 3 == np.linalg.matrix_rank(stacked, tol=1e-9)
    result = LayoutJob(robot=robot).run()
    assert all(t in result.summary[0] for t in texts)
    assert layout_data(result)["relations"][0]["coefficients"] == [1.0, 1.0, -1.0, -1.0, 0.0, 0.0]


def test_thesis_relation_is_unchanged():
    (text,) = [t for _, t in layout_relations(KinematicModel.of(preset("thesis")))]
    assert text == "φ̇1 + φ̇2 - φ̇3 - φ̇4 = 0"
    assert layout_relations(KinematicModel.of(preset("kiwi"))) == []
