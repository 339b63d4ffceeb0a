"""Every job reports all its input problems at once, in any front end's words."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import pytest

from mecanum.errors import InputError
from mecanum.geometry import preset
from mecanum.io.trailer_file import load_trailer
from mecanum.jobs import (
    JOBS,
    AllocateJob,
    CheckJob,
    EquationsJob,
    ExportJob,
    FollowJob,
    ForwardJob,
    ImportJob,
    InverseJob,
    JobInputError,
    LayoutJob,
    MountingJob,
    Naming,
    OdometryJob,
    PlanJob,
    Problem,
    RetimeJob,
    RollerStudyJob,
    SimulateJob,
    TestbedJob,
    TowingJob,
    TrailerAnalysisJob,
    TrailerJob,
    VerifyJob,
    job_for,
)

DATA = Path(__file__).parents[1] / "data"
#: The command line's flags and a scenario file's keys for the same fields.
FLAGS = {"t_end": "--t-end", "t_start": "--t-start", "dt": "--dt", "rates": "--rates"}
KEYS = {
    "t_end": "[analysis] t_end_s",
    "t_start": "[analysis] t_start_s",
    "dt": "[analysis] dt_s",
    "rates": "[inputs] wheel_rates_rad_s",
}
#: A robot without [body] or motors: dynamics, voltages and limits have problems with it.
BARE = dataclasses.replace(preset("thesis"), name="bare", body=None, motor=None)


def _trailer(name: str = "trailer_conventional_free.toml"):
    return load_trailer(DATA / name)


def _log():
    from mecanum.io.measured import load_measured_run

    return load_measured_run(DATA / "measured" / "swapped_2_3.csv", preset("thesis"))


# -- Problem ---------------------------------------------------------------------------------


def test_a_problem_renders_in_two_front_ends_words():
    p = Problem.about(
        "{t_end} ({t_end!v} s) must be greater than {t_start} ({t_start!v} s)",
        t_end=1.0,
        t_start=2.0,
    )
    assert p.fields == ("t_end", "t_start")
    cli = p.render(FLAGS, texts={"t_end": "1", "t_start": "2"})
    assert cli == "--t-end (1 s) must be greater than --t-start (2 s)"
    scenario = p.render(KEYS)
    assert (
        scenario == "[analysis] t_end_s (1.0 s) must be greater than [analysis] t_start_s (2.0 s)"
    )
    assert str(p) == "t_end (1.0 s) must be greater than t_start (2.0 s)"


def test_literal_braces_and_indexed_values():
    p = Problem.about("{{x}} {rates} {rates[1]!v} {rates!v}", rates=("a", "b"))
    assert p.render(FLAGS) == "{x} --rates b a b"
    assert p.render(FLAGS, texts={"rates": ("A", "B")}) == "{x} --rates B A B"


def test_an_expression_problem_names_the_field_not_the_text(thesis):
    # The text holds braces and a field name: only the placeholder is replaced.
    job = InverseJob(robot=thesis, x="{x}", y="t", t_end=1.0, dt=0.5)
    (problem,) = job.problems()
    assert problem.fields == ("x",)
    assert problem.render({"x": "--x"}).startswith("--x: set '{x}' is not allowed in '{x}'")
    assert problem.render({"x": "[inputs] x_m"}).startswith("[inputs] x_m: set '{x}'")


# -- every job, several problems at once ------------------------------------------------------


def _jobs(thesis):
    """(job with several problems, pieces its problems must name, in order)."""
    free, massive = _trailer(), _trailer("trailer_conventional_fixed_massive.toml")
    log = _log()
    return [
        (
            ForwardJob(robot=thesis, rates=("tt", "0"), known=(1, 1, 9), t_end=1.0, dt=0.0),
            ["dt must be > 0", "rates[1]: unknown name 'tt'", "wheel 9 does not exist",
             "wheel 1 is given 2 times", "rates gives 2 expression(s)"],
        ),
        (
            InverseJob(robot=thesis, x="tt", y="t.real", t_end=0.0, dt=0.1, method="rk4"),
            ["t_end (0.0 s) must be greater", "method rk4 needs step", "x: unknown name",
             "y: attribute access"],
        ),
        (
            SimulateJob(robot=BARE, robot_source="bare.toml", voltages=("1", "1"), mu=-1.0,
                        t_end=1.0, dt=0.1, step=0.1),
            ["step applies to method rk4 only", "voltages gives 2 expression(s)",
             "has no motor for wheel(s)", "robot bare.toml: ", "mu must be > 0"],
        ),
        (
            AllocateJob(robot=BARE, x="tt", y="t", objective="power", max_voltage=-1.0,
                        t_end=1.0, dt=0.0),
            ["dt must be > 0", "x: unknown name", "[body]", "objective power: robot 'bare'",
             "max_voltage must be > 0 V", "max_voltage: robot 'bare' has no motor"],
        ),
        (
            AllocateJob(robot=thesis, x="t", y="t", limits=False, mu=0.5, scale_to_limits=True,
                        t_end=1.0, dt=0.1, max_current=0.0),
            ["max_current must be > 0 A",
             "limits cannot be combined with max_current, mu, scale_to_limits"],
        ),
        (
            TrailerJob(robot=thesis, trailer=free, scenario=3, rates=("t",), known=(1, 1),
                       t_end=1.0, dt=0.0),
            ["dt must be > 0", "scenario 3 (Mecanum wheels, free joint) disagrees",
             "wheel 1 is given 2 times", "rates gives 1 expression(s) but known names 2"],
        ),
        (
            TrailerAnalysisJob(robot=thesis, trailer=free, known=(1, 9, 9)),
            ["wheel 9 does not exist", "wheel 9 does not exist", "wheel 9 is given 2 times",
             "known 1 9 9: scenario 1 has 4 degrees"],
        ),
        (
            TowingJob(robot=thesis, trailer=massive, x="t", xdot0=1.0, t_end=1.0, dt=0.1,
                      bearing_friction=-1.0, beta0=0.1, theta0=0.2),
            ["bearing_friction must be >= 0", "needs x E and y E; missing: y",
             "xdot0: a prescribed robot motion", "beta0 0.1 differs from theta0 0.2"],
        ),
        (
            TowingJob(robot=thesis, trailer=massive, torques=("1",), voltages=("1",),
                      t_end=1.0, dt=0.1, rtol=2.0),
            ["rtol must be in", "dynamics needs exactly one drive"],
        ),
        (
            EquationsJob(robot=BARE, format="html"),
            ["format must be 'markdown' or 'latex'", "[body]"],
        ),
        (
            RollerStudyJob(robot=thesis, deltas_deg=(0.0, 45.0, 90.0, math.inf)),
            ["deltas_deg must be a finite number [deg]", "deltas_deg 0.0: roller angles",
             "deltas_deg 90.0: roller angles"],
        ),
        (
            VerifyJob(robot=thesis, log=log, parameters=("radius",), window=0.0),
            ["window must be > 0 s", "parameters needs calibrate"],
        ),
        (
            MountingJob(robot=thesis, log=None, window=-1.0),
            ["window must be > 0 s", "log: no measured run"],
        ),
        (
            TestbedJob(robot=thesis, rates=("1",), torques=("1",), rollers=0.5, mu=0.0,
                       t_end=0.0, dt=-1.0),
            ["give either rates or torques", "rates needs 4 expressions",
             "rollers must be a whole number", "mu must be > 0", "t_end must be > 0",
             "dt must be > 0"],
        ),
        (
            LayoutJob(robot=None),
            ["robot: no robot"],
        ),
        (
            FollowJob(robot=thesis, plan="plan.csv", model="kinematic", rate=0.0,
                      feedforward="magic"),
            ["model must be 'dynamic' or 'testbed' here", "rate must be > 0",
             "feedforward must be one of"],
        ),
        (
            ExportJob(robot=thesis, target="roadrunner", counts_per_rev=0.0, units="ft"),
            ["counts_per_rev must be > 0", "units must be one of"],
        ),
        (
            ImportJob(source="r.urdf", fmt="sdf", motor="noe", wheel_radius=-1.0),
            ["fmt must be one of", "wheel_radius must be > 0",
             "motor: unknown motor preset 'noe'"],
        ),
        (
            OdometryJob(robot=thesis, log=None, state_std=(0.1, -1.0, 0.1), gate=0.0),
            ["log: no log", "state_std must be > 0", "gate must be > 0"],
        ),
        (
            PlanJob(robot=thesis, waypoints=((0, 0, 0), (0, 0, 1.0)), heading="sideways",
                    max_voltage=-1.0, dt=0.0),
            ["waypoints 1 and 2 are at the same position", "heading must be one of",
             "dt must be > 0", "max_voltage must be > 0 V"],
        ),
        (
            RetimeJob(robot=thesis, path=None, dt=0.0, voltage_margin=-1.0),
            ["path: no path", "dt must be > 0", "voltage_margin must be >= 0 V"],
        ),
        (
            CheckJob(robot=BARE, trajectory=None, mu=-1.0),
            ["[body]", "trajectory: no trajectory", "mu must be > 0", "has no motor"],
        ),
    ]  # fmt: skip


def test_every_kind_of_job_is_covered(thesis):
    covered = {type(job) for job, _ in _jobs(thesis)}
    assert covered == set(JOBS.values())


@pytest.mark.parametrize("i", range(22))
def test_every_job_reports_its_problems_together(thesis, i):
    job, pieces = _jobs(thesis)[i]
    found = [str(p) for p in job.problems()]
    assert len(found) == len(pieces), found
    for line, piece in zip(found, pieces, strict=True):
        assert piece in line, (piece, line)
    with pytest.raises(JobInputError) as caught:
        job.run()
    assert list(caught.value.problems) == found
    assert caught.value.structured == tuple(job.problems())


def test_without_a_robot_the_rest_is_still_checked():
    job = ForwardJob(robot=None, rates=("tt",), known=(2, 2), t_end=1.0, dt=-1.0)
    found = [str(p) for p in job.problems()]
    assert found[0] == "robot: no robot (it could not be loaded)"
    assert any("dt must be > 0" in f for f in found)
    assert any("wheel 2 is given 2 times" in f for f in found)
    assert not any("does not exist" in f for f in found)  # needs the robot


def test_an_input_problem_found_while_running_speaks_the_front_ends_words(thesis):
    job = InverseJob(robot=thesis, x="sqrt(t)", y="t", t_end=1.0, dt=0.5)
    assert job.problems() == []
    with pytest.raises(InputError, match=r"^d/dt\(\[inputs\] x_m\): "):
        job.run(naming=Naming({"x": "[inputs] x_m"}))


def test_a_known_set_that_cannot_determine_the_motion_is_an_input_problem(thesis):
    job = ForwardJob(robot=thesis, rates=("1", "1"), known=(1, 2), t_end=1.0, dt=0.5)
    problems = job.problems()
    assert [p.fields for p in problems] == [("known",)]
    assert problems[0].render({"known": "--known"}).startswith("--known 1 2: known wheels")


# -- the jobs are values -----------------------------------------------------------------------


def test_jobs_are_frozen_and_hashable(thesis):
    a = ForwardJob(robot=thesis, rates=("1", "t"), t_end=1.0, dt=0.5)
    b = ForwardJob(robot=thesis, rates=("1", "t"), t_end=1.0, dt=0.5)
    assert a == b and hash(a) == hash(b) and len({a, b}) == 1
    with pytest.raises(dataclasses.FrozenInstanceError):
        a.t_end = 2.0  # type: ignore[misc]
    towing = TowingJob(robot=thesis, trailer=_trailer(), torques=("1",) * 4, t_end=1.0, dt=0.1)
    assert hash(towing) == hash(dataclasses.replace(towing))


def test_job_for_builds_a_job_by_kind(thesis):
    job = job_for("forward", robot=thesis, rates=("1",), t_end=1.0, dt=0.5)
    assert isinstance(job, ForwardJob) and job.kind == "forward"
    assert {cls.kind for cls in JOBS.values()} == set(JOBS)
    with pytest.raises(InputError, match="unknown job kind 'fly'"):
        job_for("fly")
    with pytest.raises(TypeError):
        job_for("forward", robot=thesis, speed=1.0)


def test_every_job_documents_its_fields():
    for cls in JOBS.values():
        doc = cls.__doc__ or ""
        for f in dataclasses.fields(cls):
            assert f.name in doc or f.name.startswith("robot"), (cls.__name__, f.name)
