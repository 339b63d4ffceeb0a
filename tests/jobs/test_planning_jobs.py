"""The planning jobs: registered, and their problems named by field, all at once."""

from __future__ import annotations

from mecanum.geometry import preset
from mecanum.jobs import JOBS, CheckJob, PlanJob, job_for


def test_registered():
    assert JOBS["plan"] is PlanJob and JOBS["check"] is CheckJob
    assert JOBS["retime"].command == "plan"


def test_plan_problems_all_at_once():
    job = job_for(
        "plan",
        robot=preset("competition"),
        waypoints=((0, 0, 0), (0, 0, 1.0)),
        heading="sideways",
        max_voltage=-1.0,
        dt=0.0,
    )
    texts = [str(p) for p in job.problems()]
    assert len(texts) == 4, texts
    assert any("same position" in t for t in texts)
    assert any(t.startswith("heading must be one of waypoints, free") for t in texts)
    assert "max_voltage must be > 0 V, got -1.0" in texts
    assert "dt must be > 0 s, got 0.0" in texts


def test_plan_needs_motors():
    job = PlanJob(robot=preset("kiwi"), waypoints=((0, 0, 0), (1, 0, 0)))
    assert any("has no motor" in str(p) for p in job.problems())
