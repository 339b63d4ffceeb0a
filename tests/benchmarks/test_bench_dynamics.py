"""The yardstick of ``mecanum.benchmarks.dynamics`` is a real one: its naive sympy + KKT route
computes the same physics as mecanum. Correctness only — timings never decide a test.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import mecanum.benchmarks.dynamics as bd
from mecanum.dynamics.kkt import KKTModel
from mecanum.geometry import preset
from robots import off_centre_robot

#: The same matrices evaluated by two routes (sympy's lambdified floats, numpy): round-off of
#: O(1) trigonometry and products of the robot's numbers.
EXACT = dict(rtol=1e-12, atol=1e-14)
#: Two fixed-step RK4 runs of the same physics in different state variables ((q, q̇) against
#: (x, y, ψ, φ, ν)) differ by O(h⁴) times the motion's derivatives; at h = 1 ms on a motion
#: whose time scale is about 1 s that is ~1e-12 relative (measured: ~1e-14), round-off ~1e-15.
RK4_AGREEMENT = 1e-12
#: The global error of RK4 falls as h⁴: halving the step divides the difference by 16.
#: Measured 16.1 at h = 20 → 10 ms; the band allows the next order's share.
ORDER_FOUR = (12.0, 20.0)
#: The same RK4 stages in plain floats and in the compiled kernel: only the order of the
#: sums differs (and the substep times by an ulp), so round-off.
SAME_ARITHMETIC = 1e-13
SHORT_RUN = 0.2  # s
N_STATES = 5


@pytest.fixture(scope="module")
def thesis_naive():
    robot = preset("thesis")
    return robot, bd.derive_naive(robot)


@pytest.fixture(scope="module")
def off_centre_naive():
    robot = off_centre_robot()
    return robot, bd.derive_naive(robot)


@pytest.mark.parametrize("which", ["thesis_naive", "off_centre_naive"])
def test_naive_derivation_equals_kkt_model(which, request):
    robot, eqs = request.getfixturevalue(which)
    kkt = KKTModel(robot)
    rng = np.random.default_rng(20261213)
    for _ in range(N_STATES):
        q = np.concatenate([rng.uniform(-1, 1, 2), [rng.uniform(-np.pi, np.pi)],
                            rng.uniform(-10, 10, 4)])  # fmt: skip
        qd = rng.uniform(-2, 2, 7)
        np.testing.assert_allclose(np.array(eqs.mass_matrix(*q)), kkt.mass_matrix(q), **EXACT)
        np.testing.assert_allclose(np.array(eqs.constraints(*q)), kkt.constraints(q), **EXACT)
        np.testing.assert_allclose(
            np.array(eqs.velocity_terms(*q, *qd)).ravel(), kkt.velocity_terms(q, qd), **EXACT
        )
        np.testing.assert_allclose(
            np.array(eqs.constraint_rate_terms(*q, *qd)).ravel(),
            kkt.constraint_rate_terms(q, qd),
            **EXACT,
        )


def test_off_centre_robot_terms_closed_form(off_centre_naive):
    # docs/theory/dynamics.md (D2), (D4): M[0:2, 2] = b = R(ψ) β and h[0:2] = ψ̇² E b with
    # β = Σ m_i (−y_i, x_i) = 0.5 kg × (−0.04, 0.08) m here — so the comparison above is not
    # one of zeros: h ≠ 0 and M depends on ψ.
    _, eqs = off_centre_naive
    psi, w = 0.7, 1.5
    q, qd = np.array([0, 0, psi, 0, 0, 0, 0]), np.array([0.1, -0.2, w, 0, 0, 0, 0])
    beta = 0.5 * np.array([-0.04, 0.08])
    c, s = np.cos(psi), np.sin(psi)
    b = np.array([c * beta[0] - s * beta[1], s * beta[0] + c * beta[1]])
    np.testing.assert_allclose(np.array(eqs.mass_matrix(*q))[0:2, 2], b, **EXACT)
    h = np.array(eqs.velocity_terms(*q, *qd)).ravel()
    np.testing.assert_allclose(h, [-w * w * b[1], w * w * b[0], 0, 0, 0, 0, 0], **EXACT)


def test_naive_kkt_rk4_agrees_with_ours(thesis_naive):
    robot, eqs = thesis_naive
    y0 = np.zeros(14)
    naive = bd.naive_rk4(eqs, bd.torque_functions(), y0, SHORT_RUN, bd.STEP)
    ours = bd.final_state(bd.ours(robot, SHORT_RUN, bd.STEP, method="rk4", step=bd.STEP))
    ref = bd.final_state(bd.ours(robot, SHORT_RUN, SHORT_RUN, method="adaptive", rtol=1e-13))
    assert abs(ref[2]) > 1e-3  # the robot turns: ψ̈ ≠ 0 is exercised
    for a, b in ((naive, ours), (naive, ref), (ours, ref)):
        diff = bd.state_difference(a, b, 4)
        assert max(diff.values()) < RK4_AGREEMENT, diff


def test_naive_and_ours_differ_at_order_four(thesis_naive):
    robot, eqs = thesis_naive
    gaps = []
    for h in (0.02, 0.01):
        naive = bd.naive_rk4(eqs, bd.torque_functions(), np.zeros(14), SHORT_RUN, h)
        ours = bd.final_state(bd.ours(robot, SHORT_RUN, SHORT_RUN, method="rk4", step=h))
        gaps.append(max(bd.state_difference(naive, ours, 4).values()))
    assert ORDER_FOUR[0] < gaps[0] / gaps[1] < ORDER_FOUR[1], gaps


@pytest.mark.parametrize(
    ("t_end", "dt", "step"),
    [(1.0, 1e-3, 1e-3), (1.0, 0.01, 1e-3), (0.95, 0.1, 0.03), (10.0, 1e-3, 1e-3), (0.3, 0.1, 0.07)],
)
def test_substep_grid_partitions_each_output_interval(t_end, dt, step):
    # a property check of mecanum's grid, independent of how it is built: every output
    # interval is cut into equal substeps no longer than the step, and the output times are
    # boundaries exactly (and the only flagged ones)
    from mecanum.simulate import output_times
    from mecanum.simulate.dynamic import _substep_grid

    t = output_times(0.0, t_end, dt)
    times, record = _substep_grid(t, step)
    assert times.shape == record.shape and record.dtype == bool
    np.testing.assert_array_equal(times[record], t)
    assert np.all(np.diff(times) > 0)
    rows = np.flatnonzero(record)
    for k in range(t.size - 1):
        inner = times[rows[k] : rows[k + 1] + 1]
        span = t[k + 1] - t[k]
        substeps = np.diff(inner)
        assert substeps.max() <= step * (1 + 1e-9), (k, substeps.max())
        np.testing.assert_allclose(substeps, span / substeps.size, rtol=1e-9, atol=0)
        # as few substeps as the step allows, an interval up to 1e-9 longer than the step
        # being one step (output times k·dt carry rounding of a few ulp of t)
        assert substeps.size == max(1, int(np.ceil(span / step * (1 - 1e-9))))


def test_command_argv_uses_the_same_torques():
    argv = bd.simulate_argv(Path("run.csv"))
    i = argv.index("--torques")
    texts = argv[i + 1 : i + 5]
    from mecanum.expressions import parse_expression

    t = np.linspace(0, 10, 7)
    for text, f in zip(texts, bd.torque_functions(), strict=True):
        np.testing.assert_allclose(parse_expression(text)(t), f(t), rtol=1e-15, atol=0)
