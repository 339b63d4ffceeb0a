"""mecanum.studies.thesis: the demo's computations, checked directly against independent facts.

The demo report (tests/report/test_demo.py) checks what the sections print; these tests call
the studies themselves, on coarse grids: the thesis' closed forms (Fig 2.4: x = y = R t²/4;
(D10): m + 4J/R² = 5.04 in thesis units) and the thesis' own counts of the degrees of
freedom of its four robot–trailer scenarios.
"""

from __future__ import annotations

import numpy as np
import pytest

from mecanum.geometry import preset
from mecanum.studies.thesis import DEMO_T_END
from mecanum.studies.thesis.allocation import sample_grid
from mecanum.studies.thesis.checks import relative_difference, relative_error, row_at
from mecanum.studies.thesis.dynamics import effective_mass, equal_torques, thesis_unit_robot
from mecanum.studies.thesis.kinematics import FIG_2_4_CHECK_TIMES, forward_ramp
from mecanum.studies.thesis.trailer_matrices import THESIS_CLAIMS, trailer_matrices

#: The demo's forward runs are DOP853 at rtol 1e-12; 1e-9 relative is what the report promises.
INTEGRATED = 1e-9
#: Sums and quotients of a few float64 numbers.
EXACT = dict(rel=1e-15, abs=0.0)


def test_fig_2_4_meets_x_equals_y_equals_r_t_squared_over_four():
    robot = preset("thesis")
    R = robot.wheels[0].radius
    res = forward_ramp(robot, dt=1.0)
    assert [row[0] for row in res.rows] == list(FIG_2_4_CHECK_TIMES)
    for t, x, y, exact, ex, ey in res.rows:
        assert exact == pytest.approx(R * t**2 / 4, **EXACT)
        assert x == pytest.approx(R * t**2 / 4, rel=INTEGRATED)
        assert y == pytest.approx(R * t**2 / 4, rel=INTEGRATED)
        assert max(ex, ey) <= res.worst
    assert res.x_end == pytest.approx(R * DEMO_T_END**2 / 4, rel=INTEGRATED)
    assert res.max_abs_psi < INTEGRATED and res.max_abs_phi4 < INTEGRATED


def test_the_thesis_unit_robot_has_the_effective_mass_of_d10():
    # (D10) with the thesis' numbers: m = 1 + 4·1 = 5, 4J/R² = 4·1/10² = 0.04, m_eff = 5.04.
    m, spin, m_eff, R = effective_mass(thesis_unit_robot())
    assert (m, R) == (5, 10)
    assert spin == pytest.approx(0.04, **EXACT) and m_eff == pytest.approx(5.04, **EXACT)


def test_fig_2_10_meets_its_closed_form():
    res = equal_torques(0, dt=1.0)
    t = res.run.t
    assert res.x_closed_form == pytest.approx(0.4 * t**2 / (2 * 5.04), rel=1e-14)
    assert res.worst < INTEGRATED and res.si_worst < INTEGRATED
    assert res.off_axis < INTEGRATED


def test_the_model_counts_the_thesis_degrees_of_freedom():
    res = trailer_matrices(preset("thesis"))
    for s, ((nq, _, dof), _) in THESIS_CLAIMS.items():
        assert (res.dof[s].n_coordinates, res.dof[s].dof) == (nq, dof)
    # Rows 1–4 are printed right in every matrix: the model agrees to round-off.
    assert res.robot_gap < 1e-12


def test_checks():
    run = type("Run", (), {"t": np.array([0.0, 0.5, 1.0])})()
    assert row_at(run, 0.5) == 1
    with pytest.raises(RuntimeError, match=r"no output row at t = 0\.25 s"):
        row_at(run, 0.25)
    assert relative_difference(1.5, 1.0) == 0.5 and relative_difference(0.5, 0.0) == 0.5
    err = relative_error(np.array([1.0, 2.0, 0.0]), np.array([1.0, 1.0, 0.0]))
    assert np.isnan(err[0]) and err[1] == 1.0 and np.isnan(err[2])
    assert sample_grid(1.0, 0.5).tolist() == [0.0, 0.25, 0.5, 0.75, 1.0]
