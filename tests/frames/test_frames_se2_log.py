"""The SE(2) logarithm (mecanum.frames.se2_log) inverts the exponential, on both branches."""

from __future__ import annotations

import numpy as np

from mecanum.frames import se2_exp, se2_log
from mecanum.verify import compare

#: exp and log each cost a few ulp; composed, relative 1e-12 of O(1) values.
ROUND_TRIP = dict(rtol=1e-12, atol=1e-15)


def test_log_then_exp_and_exp_then_log_are_the_identity():
    rng = np.random.default_rng(11)
    v = rng.normal(size=(500, 3)) * [0.5, 0.5, 2.0]
    v[:50, 2] *= 1e-6  # the Taylor branch, |Δθ| < 1e-4
    np.testing.assert_allclose(se2_log(se2_exp(v)), v, **ROUND_TRIP)
    p = se2_exp(v)
    np.testing.assert_allclose(se2_exp(se2_log(p)), p, **ROUND_TRIP)


def test_constant_twist_closed_form():
    """A quarter circle of radius r: the pose change (r, r, π/2) is the twist (r π/2, 0, π/2)."""
    r = 0.7
    np.testing.assert_allclose(
        se2_log([r, r, np.pi / 2]), [r * np.pi / 2, 0.0, np.pi / 2], **ROUND_TRIP
    )
    np.testing.assert_allclose(se2_log([0.3, -0.2, 0.0]), [0.3, -0.2, 0.0], **ROUND_TRIP)


def test_the_branches_meet():
    th = np.array([1e-4 * (1 - 1e-9), 1e-4 * (1 + 1e-9)])
    out = se2_log(np.stack([np.ones(2), np.ones(2), th], axis=-1))
    # Inputs 2e-13 apart: the two branches give (Δx_B, Δy_B) within that, not a jump.
    np.testing.assert_allclose(out[0, :2], out[1, :2], rtol=1e-12)


def test_the_verification_uses_the_same_log():
    assert compare.se2_log is se2_log
