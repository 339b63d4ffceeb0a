"""The compiled RK4 steps where the integrator layer's RK4 steps (ivp and _substep_grid)."""

from __future__ import annotations

import numpy as np
import pytest

from mecanum.simulate._integrate import output_times
from mecanum.simulate.dynamic import _substep_grid
from mecanum.simulate.ivp import RK4, solve


@pytest.mark.parametrize(
    ("t_end", "dt", "step"), [(2.0, 0.1, 1e-3), (1.0, 0.3, 0.07), (10.0, 0.001, 0.001)]
)
def test_substep_grid_is_the_ivp_rk4_grid(t_end, dt, step):
    """Every step start of ivp's RK4, bit for bit, is a substep time of the compiled kernel."""
    t = output_times(0.0, t_end, dt)
    starts = []

    def rhs(tt, y):
        starts.append(tt)
        return -y

    sol = solve(rhs, np.array([1.0]), t, solver=RK4(step))
    times, rec = _substep_grid(t, step)
    assert sol.info["nfev"] == 4 * (times.size - 1)
    np.testing.assert_array_equal(np.array(starts[::4]), times[:-1])
    np.testing.assert_array_equal(times[rec], t)
