"""The integrator layer (simulate.ivp) against closed forms: solutions, order, events, guards."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mecanum.errors import ConfigError, ExpressionError, SimulationError
from mecanum.simulate._integrate import integrate
from mecanum.simulate.ivp import (
    RK4,
    Adaptive,
    ConstraintDrift,
    Divergence,
    Event,
    FiniteDerivative,
    InputsAfterStart,
    Stall,
    check_constraint_drift,
    solve,
)

#: DOP853 at rtol 1e-12 keeps the global error of these smooth, O(1) problems near 1e-11.
ADAPTIVE = dict(rtol=1e-10, atol=1e-10)
#: RK4 with h = 1e-3 over O(1) times: global error ~ h⁴ = 1e-12 times the derivatives' size.
RK4_STEP = 1e-3
RK4_TOL = dict(rtol=1e-9, atol=1e-10)
#: Root finding on DOP853's dense output locates a crossing to its interpolation error.
EVENT_TIME_ADAPTIVE = 1e-9
#: Linear interpolation of g within an RK4 step of h: the time error is ≤ h² |g''| / (8 |g'|),
#: here h = 1e-3 and |g''/g'| ≤ ω = 2: 1e-6 with margin.
EVENT_TIME_RK4 = 1e-6
OMEGA = 2.0


def decay(t, y):
    return -y


def oscillator(t, y, omega=OMEGA):
    """x'' = −ω² x as (x, v)."""
    return np.array([y[1], -(omega**2) * y[0]])


def oscillator_exact(t, omega=OMEGA):
    """x(0) = 1, v(0) = 0."""
    return np.stack([np.cos(omega * t), -omega * np.sin(omega * t)], axis=-1)


T_OUT = np.linspace(0.0, 2.0, 21)
SOLVERS = [RK4(RK4_STEP), Adaptive(rtol=1e-12, atol=np.array([1e-15, 1e-15]))]


@pytest.mark.parametrize("solver", SOLVERS, ids=["rk4", "adaptive"])
def test_exponential_decay(solver):
    y0 = np.array([1.0, 2.0])
    sol = solve(decay, y0, T_OUT, solver=solver)
    assert sol.hit is None
    np.testing.assert_array_equal(sol.t, T_OUT)
    assert sol.y.shape == (T_OUT.size, 2)
    np.testing.assert_allclose(sol.y, np.exp(-T_OUT)[:, None] * y0, **RK4_TOL)


@pytest.mark.parametrize("solver", SOLVERS, ids=["rk4", "adaptive"])
def test_harmonic_oscillator(solver):
    sol = solve(oscillator, np.array([1.0, 0.0]), T_OUT, solver=solver)
    np.testing.assert_allclose(sol.y, oscillator_exact(T_OUT), **RK4_TOL)


def test_args_reach_the_right_hand_side():
    sol = solve(oscillator, np.array([1.0, 0.0]), T_OUT, solver=RK4(RK4_STEP), args=(3.0,))
    np.testing.assert_allclose(sol.y, oscillator_exact(T_OUT, 3.0), rtol=1e-8, atol=1e-8)


def test_rk4_global_error_is_of_order_four():
    """Halving the step divides the global error at t = 2 by 2⁴."""
    t = np.array([0.0, 2.0])
    errors = []
    for h in (0.05, 0.025):
        y = solve(oscillator, np.array([1.0, 0.0]), t, solver=RK4(h)).y[-1]
        errors.append(np.max(np.abs(y - oscillator_exact(2.0))))
    order = math.log2(errors[0] / errors[1])
    assert abs(order - 4) < 0.1, order


def test_rk4_splits_each_interval_into_equal_steps():
    """m = ⌈span/step⌉ steps per interval; an interval a few ulp longer than the step is one."""
    t = np.array([0.0, 0.1, 0.35, 0.35 + 0.1 * (1 + 1e-12)])
    sol = solve(decay, np.array([1.0]), t, solver=RK4(0.1))
    assert sol.info == {"method": "rk4", "step_s": 0.1, "nfev": 4 * (1 + 3 + 1)}


def test_rk4_is_the_classical_step():
    """One step of y' = y from 1: 1 + h + h²/2 + h³/6 + h⁴/24 exactly (a polynomial rhs)."""
    h = 0.5
    y = solve(lambda t, y: y, np.array([1.0]), np.array([0.0, h]), solver=RK4(h)).y[-1, 0]
    assert y == pytest.approx(1 + h + h**2 / 2 + h**3 / 6 + h**4 / 24, rel=1e-15)


def test_info_records_the_solver():
    atol = np.array([1e-12, 1e-12])
    sol = solve(oscillator, np.array([1.0, 0.0]), T_OUT, solver=Adaptive(1e-9, atol))
    assert set(sol.info) == {"method", "rtol", "atol", "nfev"}
    assert sol.info["method"] == "DOP853"
    assert sol.info["rtol"] == 1e-9 and sol.info["atol"] == [1e-12, 1e-12]
    assert sol.info["nfev"] > 0


@pytest.mark.parametrize("method", ["adaptive", "rk4"])
def test_equals_the_integrate_of_today(method):
    """Bit for bit the same rows and record as ``_integrate.integrate`` (the golden outputs')."""
    atol = np.array([1e-13, 1e-13])
    y0 = np.array([1.0, 0.0])
    old, old_info = integrate(
        oscillator, y0, T_OUT, method=method, step=0.07, rtol=1e-11, atol=atol, rates=slice(0, 2)
    )
    solver = RK4(0.07) if method == "rk4" else Adaptive(1e-11, atol)
    guards = (Stall(), InputsAfterStart(), FiniteDerivative(), Divergence(slice(0, 2)))
    sol = solve(oscillator, y0, T_OUT, solver=solver, guards=guards)
    np.testing.assert_array_equal(sol.y, old)
    assert sol.info == old_info


# --- events -----------------------------------------------------------------------------------

HALF = Event("half", lambda t, y: y[0] - 0.5)
LN2 = math.log(2.0)
T_EVENT = np.linspace(0.0, 2.0, 21)


def test_event_located_adaptive():
    sol = solve(decay, np.array([1.0]), T_EVENT, solver=Adaptive(**ADAPTIVE), events=[HALF])
    assert sol.hit is not None and sol.hit.name == "half"
    assert abs(sol.hit.t - LN2) < EVENT_TIME_ADAPTIVE
    assert sol.hit.y[0] == pytest.approx(0.5, abs=EVENT_TIME_ADAPTIVE)


def test_event_interpolated_within_the_rk4_step():
    """x = cos 2t first reaches 0 at t = π/4; the state is interpolated to the same time."""
    ev = Event("zero", lambda t, y: y[0])
    sol = solve(oscillator, np.array([1.0, 0.0]), T_EVENT, solver=RK4(RK4_STEP), events=[ev])
    assert abs(sol.hit.t - math.pi / 4) < EVENT_TIME_RK4
    assert abs(sol.hit.y[0]) < EVENT_TIME_RK4 * OMEGA


def test_event_at_the_step_end():
    """A "step_end" event stops at the end of the first step after the crossing."""
    ev = Event("half", HALF.g, locate="step_end")
    sol = solve(decay, np.array([1.0]), T_EVENT, solver=RK4(RK4_STEP), events=[ev])
    assert 0 <= sol.hit.t - LN2 < RK4_STEP * (1 + 1e-9)
    assert sol.hit.y[0] <= 0.5
    # The end of a step: a multiple of the step within the output interval.
    assert sol.hit.t / RK4_STEP == pytest.approx(round(sol.hit.t / RK4_STEP), abs=1e-6)


@pytest.mark.parametrize("solver", [RK4(RK4_STEP), Adaptive(**ADAPTIVE)], ids=["rk4", "adaptive"])
def test_rows_up_to_the_event(solver):
    full = solve(decay, np.array([1.0]), T_EVENT, solver=solver)
    sol = solve(decay, np.array([1.0]), T_EVENT, solver=solver, events=[HALF])
    reached = T_EVENT <= LN2
    np.testing.assert_array_equal(sol.t, T_EVENT[reached])
    np.testing.assert_array_equal(sol.y, full.y[reached])


def test_step_end_event_in_the_last_step_keeps_the_row():
    """The crossing in the last step of an interval: that interval's row is returned."""
    t = np.array([0.0, 0.5, 1.0])
    ev = Event("half", HALF.g, locate="step_end")
    sol = solve(decay, np.array([1.0]), t, solver=RK4(0.5), events=[ev])  # e^-1 < 0.5 < e^-0.5
    assert sol.hit.t == 1.0
    np.testing.assert_array_equal(sol.t, t)
    assert sol.y[-1, 0] == sol.hit.y[0]


def test_interpolated_events_are_checked_before_step_end_ones():
    """Both cross in the same step: the interpolated one wins, whatever the order given."""
    late = Event("step", lambda t, y: y[0] - 0.6, locate="step_end")
    sol = solve(decay, np.array([1.0]), np.array([0.0, 1.0]), solver=RK4(1.0), events=[late, HALF])
    assert sol.hit.name == "half"


def test_first_event_wins():
    early = Event("early", lambda t, y: y[0] - 0.9)
    for solver in (RK4(RK4_STEP), Adaptive(**ADAPTIVE)):
        sol = solve(decay, np.array([1.0]), T_EVENT, solver=solver, events=[HALF, early])
        assert sol.hit.name == "early"
        assert abs(sol.hit.t - math.log(1 / 0.9)) < EVENT_TIME_RK4


def test_bad_locate_and_solver():
    with pytest.raises(ConfigError, match="locate must be"):
        Event("x", HALF.g, locate="bisect")
    with pytest.raises(ConfigError, match="solver must be RK4 or Adaptive"):
        solve(decay, np.array([1.0]), T_EVENT, solver="rk4")
    with pytest.raises(ConfigError, match="needs a step > 0 s, got None"):
        RK4(None)
    with pytest.raises(ConfigError, match=r"rtol must be in \(0, 1\), got 2"):
        Adaptive(2, 1e-9)


# --- guards -----------------------------------------------------------------------------------


def _raises(kind, rhs, y0, t, solver, guards, events=()):
    with pytest.raises(SimulationError) as info:
        solve(rhs, np.asarray(y0, dtype=float), t, solver=solver, guards=guards, events=events)
    err = info.value
    assert err.kind == kind
    assert err.t is not None and err.state is not None
    return err


@pytest.mark.parametrize("solver", [RK4(0.01), Adaptive(**ADAPTIVE)], ids=["rk4", "adaptive"])
def test_finite_derivative(solver):
    def rhs(t, y):
        return np.array([np.nan if t > 0.5 else 1.0])

    err = _raises("non-finite", rhs, [0.0], T_EVENT, solver, [FiniteDerivative()])
    assert 0.5 < err.t < 0.6
    assert str(err).startswith(f"non-finite derivative at t = {err.t:.9g} s (state [")


def test_no_non_finite_row():
    """A finite derivative carries the state past float64's range: the row is refused."""
    err = _raises(
        "non-finite",
        lambda t, y: np.array([1e307]),
        [0.0],
        np.array([0.0, 1.0, 100.0]),
        RK4(100.0),
        [FiniteDerivative()],
    )
    assert err.t == 100.0
    assert "the state became non-finite at t = 100 s" in str(err)
    assert "last finite state at t = 1 s" in str(err)


@pytest.mark.parametrize("solver", [RK4(1e-3), Adaptive(**ADAPTIVE)], ids=["rk4", "adaptive"])
def test_divergence(solver):
    """y' = y²·... from y(0) = 1: y = 1/(1 − t) passes the limit 100 near t = 0.9."""

    def rhs(t, y):
        return np.array([y[0] ** 2, 0.0, 0.0])

    err = _raises("diverged", rhs, [1.0, 0.0, 0.0], T_EVENT, solver, [Divergence([0], 100.0)])
    assert err.t == pytest.approx(0.9, abs=1e-2)  # y'(t) = 1/(1 − t)² = 100 at t = 0.9
    assert "the run diverges: a wheel rate exceeds 100 rad/s" in str(err)


@pytest.mark.parametrize("solver", [RK4(0.01), Adaptive(**ADAPTIVE)], ids=["rk4", "adaptive"])
def test_inputs_after_start(solver):
    def rhs(t, y):
        if t > 0.3:
            raise ExpressionError("u(t) = 1/(1 - t) is not finite")
        return -y

    err = _raises("input", rhs, [1.0], T_EVENT, solver, [InputsAfterStart()])
    assert 0.3 < err.t < 0.4
    assert str(err).startswith("u(t) = 1/(1 - t) is not finite, reached while integrating")


def test_inputs_at_the_start_stay_an_input_error():
    def rhs(t, y):
        raise ExpressionError("u(t) is not finite")

    with pytest.raises(ExpressionError):
        solve(rhs, np.array([1.0]), T_EVENT, solver=RK4(0.01), guards=[InputsAfterStart()])


def test_stall():
    """|1 − t|^-0.9 makes the adaptive step collapse at t = 1."""

    def rhs(t, y):
        return np.array([abs(1 - t) ** -0.9])

    err = _raises(
        "stalled",
        rhs,
        [0.0],
        np.array([0.0, 2.0]),
        Adaptive(1e-12, 1e-15),
        [Stall(evaluations=2000)],
    )
    assert err.t == pytest.approx(1.0, abs=1e-6)
    assert "the integrator is stuck at t = " in str(err)


def test_constraint_drift():
    """A residual growing like t·1e-8 of the terms passes the 1e-9 limit after t = 0.1."""
    guard = ConstraintDrift(lambda t, y: (1e-8 * t, 1.0))
    err = _raises("drift", decay, [1.0], T_EVENT, RK4(0.1), [guard])
    assert err.t == pytest.approx(0.2)
    assert "the wheel constraints drift: |A q̇| = 2e-09 m/s at t = 0.2 s" in str(err)


def test_constraint_drift_at_rest_is_nothing():
    check_constraint_drift(
        np.array([0.0, 1e-20]), np.array([0.0, 0.0]), T_EVENT[:2], np.zeros((2, 1))
    )


@pytest.mark.parametrize("solver", SOLVERS, ids=["rk4", "adaptive"])
def test_going_on_from_a_start_that_is_no_output(solver):
    """From t_start = 0.25 (an event's time, say): only the output rows, on the closed form."""
    y0 = oscillator_exact(0.25)
    sol = solve(oscillator, y0, T_OUT[3:], solver=solver, t_start=0.25)
    np.testing.assert_array_equal(sol.t, T_OUT[3:])
    np.testing.assert_allclose(sol.y, oscillator_exact(T_OUT[3:]), **RK4_TOL)


def test_rk4_from_a_start_equals_the_grid_with_it():
    """RK4 from t_start through t_out is the run over [t_start, *t_out], less its first row."""
    t = np.array([0.25, 0.3, 0.5, 1.0])
    whole = solve(oscillator, np.array([1.0, 0.0]), t, solver=RK4(0.01))
    sol = solve(oscillator, np.array([1.0, 0.0]), t[1:], solver=RK4(0.01), t_start=0.25)
    np.testing.assert_array_equal(sol.y, whole.y[1:])
    assert sol.info == whole.info


# --- the layer's names and what loads them ----------------------------------------------------


def test_the_layer_lends_ivp_s_names():
    """mecanum.integrate gives exactly ivp's names, the same objects, loaded on first use."""
    import mecanum.integrate as layer
    from mecanum.integrate import ivp, limits

    assert layer.__all__ == ivp.__all__
    for name in layer.__all__:
        assert getattr(layer, name) is getattr(ivp, name)
    assert set(layer.__all__) <= set(dir(layer))
    with pytest.raises(AttributeError, match="has no attribute 'RK5'"):
        layer.RK5  # noqa: B018
    # the limits are one set of numbers, wherever a run reads them
    for name in limits.__all__:
        if name != "check_step":
            assert getattr(ivp, name) is getattr(limits, name)


@pytest.mark.parametrize("step", [None, 0.0, -1e-3, math.inf, math.nan])
def test_the_step_check_is_rk4_s(step):
    """The compiled runs' check_step refuses what RK4 refuses, with the same message."""
    from mecanum.integrate.limits import check_step

    with pytest.raises(ConfigError) as by_method:
        RK4(step)
    with pytest.raises(ConfigError) as by_check:
        check_step(step)
    assert (
        str(by_check.value)
        == str(by_method.value)
        == (f"method 'rk4' needs a step > 0 s, got {step}")
    )


def test_the_limits_load_neither_the_driver_nor_the_guards():
    """In a fresh interpreter: the limits alone load no driver; a name of the layer does."""
    import json
    import subprocess
    import sys

    code = (
        "import json, sys\n"
        "import mecanum.integrate.limits\n"
        "alone = sorted(m for m in sys.modules if m.startswith('mecanum.integrate'))\n"
        "from mecanum.integrate import solve\n"
        "used = sorted(m for m in sys.modules if m.startswith('mecanum.integrate'))\n"
        "print(json.dumps([alone, used]))\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120
    )
    alone, used = json.loads(proc.stdout)
    assert alone == ["mecanum.integrate", "mecanum.integrate.limits"]
    assert used == [*alone[:1], "mecanum.integrate.guards", "mecanum.integrate.ivp", alone[1]]
