"""The trailer package: its old homes, one result type, structured errors, public seams.

The runs that stop here are chosen so that where they stop has a closed form:

* scenario 1 (conventional axle, free joint, joint at T), robot wheels 1–3 at rest and
  wheel 5 turning at φ̇5: the hitch stands still, β stays, and the trailer turns about T
  with θ̇ = −R_t φ̇5 / p (wheel 5 rolls on a circle of radius p about T). Known wheels
  {1, 2, 3, 5} are singular at β − θ = ±90° (``docs/theory/trailers.md`` §4), reached at
  t* = (π/2 + θ0) p / (R_t φ̇5) from θ0 > −π/2, β = 0; a hitch-angle limit |β − θ| = a at
  t = a p / (R_t φ̇5) from θ0 = 0;
* a robot spinning in place, ψ = ω t, with the hitch at G: the hitch stands still, the
  trailer at rest stays at rest, and |β − ψ| reaches a limit a at t = a / ω.
"""

from __future__ import annotations

import ast
import math
import re
from pathlib import Path

import numpy as np
import pytest

import mecanum.articulated
import mecanum.trailer_dynamics
import mecanum.trailers
from mecanum.errors import SimulationError, SingularConfigurationError
from mecanum.frames import wrap_angle
from mecanum.geometry import preset
from mecanum.trailers import (
    ArticulatedModel,
    ArticulatedRun,
    TowingRun,
    TrailerRun,
    TrailerSpec,
    simulate_towing,
    simulate_trailer,
)
from mecanum.trailers.descriptions import angles_sentence, format_angle, set_name
from mecanum.trajectory import ExpressionTrajectory

THESIS = preset("thesis")
L, P, RT = 0.3, 0.1, 0.0645
#: The adaptive run root-finds its events on DOP853's dense output at rtol 1e-12: the event
#: time of a motion linear in t is found to ~1e-13 s; 1e-10 s leaves a margin of 1000.
EVENT_TIME_ADAPTIVE = 1e-10
#: RK4 locates an event by linear interpolation of g within a step h = 0.01 s: for a smooth
#: g the time is off by ≲ h² |g''| / (8 |g'|) ≈ 2e-5 s here; 1e-4 s is the bound.
EVENT_TIME_RK4 = 1e-4
#: A message prints times to 9 significant digits.
PRINTED = 1e-8


def free_trailer(**kw) -> TrailerSpec:
    return TrailerSpec(
        rod_length=L,
        half_track=P,
        wheel_radius=RT,
        wheel_type="conventional",
        joint="free",
        mass=0.5,
        inertia=3e-3,
        **kw,
    )


def spin_trailer(theta0: float, *, method: str = "adaptive", t_end: float = 1.0, **spec):
    """Robot wheels 1–3 at rest, φ̇5 = 1 rad/s: the trailer turns about T at −R_t/p rad/s."""
    step = {"step": 0.01} if method == "rk4" else {}
    return simulate_trailer(
        THESIS,
        free_trailer(**spec),
        [lambda t: 0.0] * 3 + [lambda t: 1.0],
        known=(0, 1, 2, 4),
        t_end=t_end,
        dt=0.25,
        beta0=0.0,
        theta0=theta0,
        method=method,
        **step,
    )


def printed_time(message: str) -> float:
    found = re.match(r"t = (\S+) s: ", message)
    assert found, message
    return float(found.group(1))


# -- the package and its old homes ----------------------------------------------------------


@pytest.mark.parametrize("module", [mecanum.articulated, mecanum.trailer_dynamics])
def test_old_modules_re_export_the_package_objects(module):
    for name in module.__all__:
        assert getattr(module, name) is getattr(mecanum.trailers, name, getattr(module, name))
    assert set(module.__all__) <= set(dir(module))


def test_every_name_the_old_modules_had_is_still_there():
    # The names mecanum.articulated and mecanum.trailer_dynamics exported before the split.
    assert {
        "NEAR_SINGULAR_CONDITION",
        "SINGULAR_CONDITION",
        "ArticulatedModel",
        "KnownSetAnalysis",
        "PlanarMechanism",
        "RigidBody",
        "TrailerRun",
        "TrailerSpec",
        "WheelMount",
        "scenario_of",
        "simulate_trailer",
    } <= set(mecanum.articulated.__all__)
    assert {"CHART_SWITCH_RATIO", "TowingModel", "TowingRun", "simulate_towing"} <= set(
        mecanum.trailer_dynamics.__all__
    )


def test_trailer_and_towing_runs_share_one_result_type():
    kinematic = spin_trailer(0.0, t_end=0.5)
    dynamic = simulate_towing(
        THESIS,
        free_trailer(),
        robot_trajectory=ExpressionTrajectory("0.1*t", "0"),
        t_end=0.5,
        dt=0.25,
    )
    for run, kind in ((kinematic, TrailerRun), (dynamic, TowingRun)):
        assert isinstance(run, ArticulatedRun) and isinstance(run, kind)
        cols = list(run.columns())
        trailer_cols = list(run.trailer_columns())
        assert trailer_cols == ["beta_rad", "theta_rad", "xT_m", "yT_m"]
        start = cols.index("beta_rad")
        assert cols[start : start + 4] == trailer_cols
    # The closed form of the spinning trailer: θ = −R_t t / p, β = 0.
    np.testing.assert_allclose(kinematic.theta, -RT / P * kinematic.t, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(kinematic.beta, 0.0, rtol=0, atol=1e-15)  # round-off


def test_runs_are_built_by_keyword():
    with pytest.raises(TypeError):
        TrailerRun(*range(14))


# -- structured errors ----------------------------------------------------------------------


@pytest.mark.parametrize(
    ("method", "tol"), [("adaptive", EVENT_TIME_ADAPTIVE), ("rk4", EVENT_TIME_RK4)]
)
def test_a_run_reaching_a_singular_configuration_carries_its_time_and_state(method, tol):
    theta0 = -1.4
    t_star = (math.pi / 2 + theta0) * P / RT  # θ reaches −π/2: β − θ = 90°
    with pytest.raises(SingularConfigurationError) as info:
        spin_trailer(theta0, method=method)
    exc = info.value
    assert exc.kind == "singular"
    assert abs(exc.t - t_star) < tol
    assert abs(printed_time(str(exc)) - exc.t) <= PRINTED * exc.t
    model = ArticulatedModel.of(THESIS, free_trailer())
    assert exc.state.shape == (len(model.coordinates),)
    assert (
        abs(wrap_angle(exc.state[model.beta_index] - exc.state[model.theta_index]) - math.pi / 2)
        < 1e-6
    )
    assert model.describe_angles(exc.state) in str(exc)


def test_a_run_starting_singular_carries_the_start_time():
    with pytest.raises(SingularConfigurationError, match=r"^t = 0 s: .*initial") as info:
        spin_trailer(-math.pi / 2)
    assert (info.value.t, info.value.kind) == (0.0, "singular")


def test_a_run_reaching_the_hitch_angle_limit_carries_its_time_and_state():
    limit = math.radians(30)
    with pytest.raises(SimulationError, match=r"hitch-angle limit 30° \(\|β − θ\|") as info:
        spin_trailer(0.0, hitch_angle_limit=limit)
    exc = info.value
    assert exc.kind == "limit"
    assert abs(exc.t - limit * P / RT) < EVENT_TIME_ADAPTIVE
    assert abs(abs(exc.state[3] - exc.state[4]) - limit) < 1e-9  # β − θ at the limit
    with pytest.raises(SimulationError, match="initial configuration exceeds") as info:
        spin_trailer(1.0, hitch_angle_limit=limit)
    assert (info.value.t, info.value.kind) == (0.0, "limit")


@pytest.mark.parametrize(
    ("method", "tol"), [("adaptive", EVENT_TIME_ADAPTIVE), ("rk4", EVENT_TIME_RK4)]
)
def test_a_towing_run_reaching_the_hitch_angle_limit_carries_its_time_and_state(method, tol):
    limit = math.radians(30)
    step = {"step": 0.01} if method == "rk4" else {}
    with pytest.raises(
        SimulationError, match=r"hitch-angle limit 30° \(\|β − ψ\|; jackknifing"
    ) as info:
        simulate_towing(
            THESIS,
            free_trailer(hitch_angle_limit=limit),
            robot_trajectory=ExpressionTrajectory("0", "0", "t"),  # spinning in place, ω = 1
            t_end=2.0,
            dt=0.5,
            method=method,
            **step,
        )
    exc = info.value
    assert exc.kind == "limit"
    assert abs(exc.t - limit) < tol
    assert exc.state.shape == (11,)
    assert abs(printed_time(str(exc)) - exc.t) <= PRINTED * exc.t


def test_a_trailer_jammed_at_the_start_carries_the_start_time():
    # The rod along the axle (β − θ = 90°) with the joint at T: no motion of the robot
    # leaves the trailer a consistent one.
    with pytest.raises(SingularConfigurationError, match="the trailer jams") as info:
        simulate_towing(
            THESIS,
            free_trailer(),
            robot_trajectory=ExpressionTrajectory("0.1*t", "0"),
            t_end=1.0,
            dt=0.5,
            t_start=0.5,
            beta0=math.pi / 2,
            theta0=0.0,
        )
    assert (info.value.t, info.value.kind) == (0.5, "singular")


# -- words ------------------------------------------------------------------------------------


def test_angles_in_words():
    assert set_name((0, 1, 2, 4)) == "{1, 2, 3, 5}"
    assert format_angle(-1e-17) == "0°"
    assert angles_sentence(0.0, math.pi / 2, 0.0, fixed=False) == (
        "ψ = 0°, β = 90°, θ = 0° (β − θ = 90°, ψ − θ = 0°)"
    )
    # ψ − θ = 3π/2 wraps to −90° ([−π, π), mecanum.frames.wrap_angle).
    assert (
        angles_sentence(3 * math.pi / 2, 0.0, 0.0, fixed=True) == "ψ = 270°, θ = 0° (ψ − θ = -90°)"
    )


# -- public seams -----------------------------------------------------------------------------

PACKAGE = Path(mecanum.trailers.__file__).parent


@pytest.mark.parametrize(
    "path", sorted(PACKAGE.rglob("*.py")), ids=lambda p: str(p.relative_to(PACKAGE))
)
def test_modules_reach_other_objects_through_public_names(path):
    # Private attributes are used on ``self`` only: the runs, charts and analyses reach the
    # models through public methods.
    tree = ast.parse(path.read_text(encoding="utf-8"))
    private = sorted(
        f"{ast.unparse(node.value)}.{node.attr} (line {node.lineno})"
        for node in ast.walk(tree)
        if isinstance(node, ast.Attribute)
        and node.attr.startswith("_")
        and not node.attr.startswith("__")
        and not (isinstance(node.value, ast.Name) and node.value.id == "self")
    )
    assert private == []
