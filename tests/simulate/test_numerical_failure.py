"""Numerical failure (issue 9, part 4): detected, reported with time and state, exit code 1.

A matrix of runs that cannot complete — an integrator whose step collapses, singular
configurations, inputs that become non-finite between output times, exploding inputs,
constraint drift — each run twice through the command line: with ``--debug`` to see the
library raise a :class:`~mecanum.errors.ComputationError` (not an internal error, not an
input error), and without it to see exit code 1, one ``mecanum: error:`` line naming the
time and the state, and no file written. Where a closed form gives the time of failure,
the reported time is checked against it.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from mecanum import preset
from mecanum.cli import EXIT_COMPUTATION, main
from mecanum.cli._parser import lines
from mecanum.errors import ComputationError, SimulationError, SingularConfigurationError
from mecanum.integrate import Stall
from mecanum.integrate.guards import STALL_EVALUATIONS, STALL_FRACTION
from mecanum.simulate import simulate_dynamics
from mecanum.simulate._integrate import DIVERGENCE_RATE, integrate

DATA = Path(__file__).parents[1] / "data"
TRAILER_FREE = str(DATA / "trailer_conventional_free.toml")
TRAILER_FIXED_MECANUM = str(DATA / "trailer_mecanum_fixed.toml")
TRAILER_MASSIVE = str(DATA / "trailer_conventional_fixed_massive.toml")

#: Not finite on the open interval 0.9 < t < 1.1 only (√ of a negative number), finite at
#: every output time of a dt = 0.3 grid (0, 0.3, 0.6, 0.9, 1.2, ...): the integrator meets
#: the NaN between two output times.
NAN_GAP = "sqrt((t-1)**2-0.01)*0+1e-4"
#: A voltage with an integrable singularity at t = 1: the motion stays finite, but the
#: adaptive step collapses towards t = 1.
CUSP = "1/abs(1-t)**0.9"

# Thesis robot (§2.2): R = 0.01 m; m_eff of the forward motion = m_G + 4 m_w + 4 J_w33/R²
# = 0.8 + 0.08 + 0.04 = 0.92 kg (the preset's masses, docs/cli.md "simulate").
R, M_EFF = 0.01, 0.92
#: Torques 1e-4·e^{kt} on all four wheels (k = 20 /s): the robot moves straight ahead with
#: m_eff v̇ = 4 M/R, so φ̇ = v/R = 4·1e-4 (e^{kt} − 1)/(k R² m_eff) reaches DIVERGENCE_RATE at
#: t* = ln(1 + k R² m_eff DIVERGENCE_RATE / 4e-4) / k = 0.65195 s.
GROWTH = 20.0
T_EXP = math.log(1 + GROWTH * R**2 * M_EFF * DIVERGENCE_RATE / 4e-4) / GROWTH
#: The divergence check looks at every derivative evaluation, including the trial stages
#: of a step, so it can fire up to one step before or after the true crossing; the steps
#: of DOP853 near t* are below 1e-3 s.
STEP_SLACK_S = 1e-2

CASES = [
    # id, argv (without --out), library error type, pieces of the message
    (
        "step-collapses-at-a-cusp",
        ["simulate", "--voltages", CUSP, CUSP, CUSP, CUSP, "--t-end", "2", "--dt", "0.3"],
        SimulationError,
        ["the integrator is stuck at t = 0.99999", "state ["],
    ),
    (
        "rk4-unstable-step-diverges",
        [
            "simulate",
            "--torques",
            "1/(1-t)",
            "0",
            "0",
            "0",
            "--t-end",
            "2",
            "--dt",
            "0.3",
            "--method",
            "rk4",
            "--step",
            "0.01",
        ],
        SimulationError,
        ["the run diverges", "last output row t = 0 s: pose ["],
    ),
    (
        "nan-between-outputs-forward",
        ["forward", "--rates", NAN_GAP, "t", "t", "--t-end", "2", "--dt", "0.3"],
        SimulationError,
        ["--rates[1]", "is not finite at t = ", "reached while integrating", "state ["],
    ),
    (
        "nan-between-outputs-simulate",
        [
            "simulate",
            "--torques",
            NAN_GAP,
            NAN_GAP,
            NAN_GAP,
            NAN_GAP,
            "--t-end",
            "2",
            "--dt",
            "0.3",
        ],
        SimulationError,
        ["--torques[1]", "is not finite at t = ", "reached while integrating", "state ["],
    ),
    (
        "nan-between-outputs-simulate-compiled-rk4",
        [
            "simulate",
            "--torques",
            NAN_GAP,
            NAN_GAP,
            NAN_GAP,
            NAN_GAP,
            "--t-end",
            "2",
            "--dt",
            "0.3",
            "--method",
            "rk4",
            "--step",
            "0.01",
        ],
        SimulationError,
        ["--torques[1]", "is not finite at t = ", "state at t = "],
    ),
    (
        "nan-between-outputs-trailer",
        [
            "trailer",
            "--trailer",
            TRAILER_FREE,
            "--rates",
            NAN_GAP,
            "1",
            "1",
            "1",
            "--known",
            "1",
            "2",
            "3",
            "5",
            "--t-end",
            "2",
            "--dt",
            "0.3",
        ],
        SimulationError,
        ["--rates[1]", "is not finite at t = ", "reached while integrating", "state ["],
    ),
    (
        "nan-between-outputs-towing-dynamics",
        [
            "trailer",
            "--trailer",
            TRAILER_MASSIVE,
            "--dynamics",
            "--torques",
            NAN_GAP,
            NAN_GAP,
            NAN_GAP,
            NAN_GAP,
            "--t-end",
            "2",
            "--dt",
            "0.3",
        ],
        SimulationError,
        ["--torques[1]", "is not finite at t = ", "reached while integrating", "state ["],
    ),
    (
        "pole-through-t-1-forward",
        ["forward", "--rates", "1/(1-t)", "t", "t", "--t-end", "2", "--dt", "0.3"],
        SimulationError,
        ["the run diverges", "t = 0.9999", "pose ["],
    ),
    (
        "pole-through-t-1-rk4-lands-on-it",
        [
            "forward",
            "--rates",
            "1/(1-t)",
            "t",
            "t",
            "--t-end",
            "2",
            "--dt",
            "0.3",
            "--method",
            "rk4",
            "--step",
            "0.01",
        ],
        SimulationError,
        ["'1/(1-t)' is not finite at t = 1", "reached while integrating", "state ["],
    ),
    (
        "exponential-torque",
        ["simulate", "--torques", *["1e-4*exp(20*t)"] * 4, "--t-end", "10", "--dt", "0.5"],
        SimulationError,
        ["the run diverges", "pose ["],
    ),
    (
        "voltage-ramp-beyond-the-motor",
        ["simulate", "--voltages", *["1e5*t"] * 4, "--t-end", "10", "--dt", "0.5"],
        SimulationError,
        ["the run diverges", "pose ["],
    ),
    (
        "exponential-torque-towing",
        [
            "trailer",
            "--trailer",
            TRAILER_MASSIVE,
            "--dynamics",
            "--torques",
            *["1e-4*exp(20*t)"] * 4,
            "--t-end",
            "10",
            "--dt",
            "0.5",
            # DOP853 at the default 1e-12 needs ~37,000 evaluations of the towing model
            # (~40 s) to follow e^(20 t) to the limit; at 1e-10 ~10× fewer, and the run is
            # stopped by the same wheel-rate check at the same time (0.6738 s).
            "--rtol",
            "1e-10",
        ],
        SimulationError,
        ["the run diverges", "ψ = "],
    ),
    (
        "jackknife-rod-along-the-axle",  # ERRATA TR3: the fold at β − θ = −90°
        [
            "trailer",
            "--trailer",
            TRAILER_FREE,
            "--rates",
            "0.5*t",
            "0.5*t",
            "0.5*t",
            "0.05*t",
            "--known",
            "1",
            "2",
            "3",
            "5",
            "--beta0",
            "0.4",
            "--theta0",
            "0.1",
            "--t-end",
            "12",
            "--dt",
            "0.1",
        ],
        SingularConfigurationError,
        ["singular configuration", "β − θ = -90°", "ψ = "],
    ),
    (
        "known-set-loses-rank-heading-aligned",  # {1, 2, 5, 6} fails at ψ − θ = 0
        [
            "trailer",
            "--trailer",
            TRAILER_FIXED_MECANUM,
            "--rates",
            "1",
            "1",
            "0.2",
            "-0.2",
            "--known",
            "1",
            "2",
            "5",
            "6",
            "--psi0",
            "0.6",
            "--theta0",
            "0",
            "--t-end",
            "20",
            "--dt",
            "0.5",
        ],
        SingularConfigurationError,
        ["singular configuration", "ψ − θ = 0.00", "known wheels {1, 2, 5, 6}"],
    ),
    (
        "known-set-loses-rank-heading-across",  # {1, 3, 5, 6} fails at ψ − θ = ±90°
        [
            "trailer",
            "--trailer",
            TRAILER_FIXED_MECANUM,
            "--rates",
            "0",
            "0",
            "1",
            "1",
            "--known",
            "1",
            "3",
            "5",
            "6",
            "--theta0",
            "1.2",
            "--t-end",
            "20",
            "--dt",
            "0.5",
        ],
        SingularConfigurationError,
        ["singular configuration", "ψ − θ = 89.9", "known wheels {1, 3, 5, 6}"],
    ),
]

TIME = re.compile(r"t = -?\d")


def _files(directory: Path) -> list[str]:
    return sorted(p.name for p in directory.iterdir())


@pytest.mark.slow
@pytest.mark.parametrize(
    ("argv", "error", "pieces"), [c[1:] for c in CASES], ids=[c[0] for c in CASES]
)
def test_failing_run_is_reported_with_time_and_state(
    tmp_path, capsys, monkeypatch, argv, error, pieces
):
    out = tmp_path / "run.csv"
    if CUSP in argv:
        # The stall threshold is a parameter of the guard; a fifth of the default evaluations
        # reaches the same report at the same cusp five times sooner (~2 s instead of ~12 s).
        monkeypatch.setattr(
            Stall.__init__, "__defaults__", (STALL_EVALUATIONS // 5, STALL_FRACTION)
        )
    with pytest.raises(error) as info:  # the library's own error, not an internal error
        main([*argv, "--out", str(out), "--debug"])
    assert isinstance(info.value, ComputationError)
    capsys.readouterr()
    # Without --debug, main prints these lines on stderr and exits 1 (shown end to end on the
    # quickest case below): one run of each case, some of which take seconds, checks both.
    err = "".join(f"mecanum: error: {line}\n" for line in lines(info.value))
    assert len(err.splitlines()) == 1, err
    if argv[0] == "forward":
        code = main([*argv, "--out", str(out)])
        assert (code, capsys.readouterr().err) == (EXIT_COMPUTATION, err)
    assert TIME.search(err), err
    missing = [p for p in pieces if p not in err]
    assert not missing, f"{err}\nmissing: {missing}"
    if NAN_GAP in " ".join(argv):  # the NaN the run met lies where the closed form has it
        first = float(re.search(r"not finite at t = ([0-9.e+-]+)", err).group(1))
        assert 0.9 < first < 1.1, err
    assert _files(tmp_path) == []  # no CSV, no sidecar, no temporary file


def test_exponential_torque_diverges_when_the_closed_form_says():
    e = pytest.importorskip("mecanum.expressions").parse_expression("1e-4*exp(20*t)")
    with pytest.raises(SimulationError) as info:
        simulate_dynamics(preset("thesis"), torques=[e] * 4, t_end=10.0, dt=0.5)
    reported = float(re.search(r"at t = ([0-9.e+-]+) s", str(info.value)).group(1))
    assert abs(reported - T_EXP) < STEP_SLACK_S, (reported, T_EXP)


def test_integrator_failure_is_reported_with_time_and_state(monkeypatch):
    # scipy's DOP853 gives up ("Required step size is less than spacing between numbers")
    # at an integrable cusp of the input; forced here by a solver that reports failure.
    import scipy.integrate

    class Failed:
        status, nfev = -1, 12
        message = "Required step size is less than spacing between numbers."

    def failing_solve_ivp(fun, span, y0, **kw):
        fun(0.25, np.asarray(y0))  # the integrator got as far as t = 0.25
        return Failed()

    monkeypatch.setattr(scipy.integrate, "solve_ivp", failing_solve_ivp)
    with pytest.raises(SimulationError) as info:
        integrate(
            lambda t, y: -y,
            np.array([1.0, 2.0]),
            np.array([0.0, 0.5, 1.0]),
            method="adaptive",
            step=None,
            rtol=1e-9,
            atol=np.full(2, 1e-12),
        )
    message = str(info.value)
    assert "integrator failed at t = 0.25 s" in message
    assert "Required step size" in message and "state [1. 2.]" in message


def test_a_state_that_leaves_float64_is_never_returned():
    # Every derivative is finite (1e308), but one RK4 step of 1 s carries y past 1.8e308.
    with pytest.raises(SimulationError, match=r"state became non-finite at t = 1 s"):
        integrate(
            lambda t, y: np.full_like(y, 1e308),
            np.zeros(2),
            np.array([0.0, 1.0, 2.0]),
            method="rk4",
            step=1.0,
            rtol=1e-9,
            atol=np.full(2, 1e-12),
        )


def test_nan_derivative_names_time_and_state():
    def rhs(t, y):
        return np.array([np.nan if t > 0.5 else 1.0])

    with pytest.raises(SimulationError, match=r"non-finite derivative at t = 0\.5\d* s \(state \["):
        integrate(
            rhs,
            np.zeros(1),
            np.array([0.0, 1.0]),
            method="rk4",
            step=0.125,
            rtol=1e-9,
            atol=np.full(1, 1e-12),
        )


def test_constraint_drift_beyond_the_limit_stops_a_towing_run(monkeypatch):
    # Fault injection: the residual is computed with a constraint matrix 1e-6 off the one
    # the run integrates, far beyond CONSTRAINT_DRIFT_LIMIT (1e-9 of the cancelling terms).
    from mecanum import trailer_dynamics
    from mecanum.articulated import ArticulatedModel
    from mecanum.io.trailer_file import load_trailer

    original = ArticulatedModel.constraint_matrix

    def drifted(self, q):
        A = original(self, q)
        return A * (1 + 1e-6 * np.arange(A.shape[-1]))

    monkeypatch.setattr(ArticulatedModel, "constraint_matrix", drifted)
    e = pytest.importorskip("mecanum.expressions").parse_expression("1e-4")
    with pytest.raises(SimulationError, match=r"the wheel constraints drift: .* at t = "):
        trailer_dynamics.simulate_towing(
            preset("thesis"),
            load_trailer(TRAILER_MASSIVE),
            torques=[e] * 4,
            t_end=0.5,
            dt=0.25,
            theta0=0.3,
        )


def test_constraint_residual_of_a_clean_towing_run_is_round_off():
    # The other side of the drift check: an unperturbed run passes it with a residual at
    # round-off, so the limit does not refuse good runs.
    from mecanum import trailer_dynamics
    from mecanum.io.trailer_file import load_trailer

    e = pytest.importorskip("mecanum.expressions").parse_expression("1e-4")
    run = trailer_dynamics.simulate_towing(
        preset("thesis"),
        load_trailer(TRAILER_MASSIVE),
        torques=[e] * 4,
        t_end=0.5,
        dt=0.25,
        theta0=0.3,
    )
    assert run.checks["constraint_residual_m_s"] < 1e-15


def test_power_balance_of_a_run_at_constant_speed_is_not_measured_against_round_off():
    # A prescribed straight motion at constant speed: T is constant and W = D = 0, so the
    # power balance error must be round-off of T, not 0/0 (it was reported as 1).
    from mecanum import trailer_dynamics
    from mecanum.io.trailer_file import load_trailer
    from mecanum.trajectory import ExpressionTrajectory

    run = trailer_dynamics.simulate_towing(
        preset("thesis"),
        load_trailer(TRAILER_MASSIVE),
        robot_trajectory=ExpressionTrajectory("0.1*t", "0"),
        t_end=1.0,
        dt=0.5,
    )
    assert run.checks["power_balance_error"] < 1e-12
