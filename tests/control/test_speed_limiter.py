"""SpeedLimiter with ros2_controllers' semantics; their speed-limiter tests ported.

ros2_controllers' (control_toolbox's) speed-limiter tests feed a command far beyond the
limits and check that one call of ``limit`` brings it to the velocity limit, to v0 plus the
largest change the acceleration allows in dt, or to the change the jerk allows, in either
direction, with the asymmetric limits. The same cases, in mecanum's names.
"""

from __future__ import annotations

import itertools
import math

import pytest

from mecanum.control import SpeedLimiter
from mecanum.errors import ConfigError

#: A few float operations on numbers of order one.
EXACT = 1e-12


def test_no_limits_pass_the_command_through():
    lim = SpeedLimiter()
    assert lim.limit(10.0, 0.0, 0.0, 0.5) == 10.0
    assert lim.limit(-10.0, 3.0, 1.0, 0.5) == -10.0


def test_velocity_limits_clamp_the_command():
    lim = SpeedLimiter(min_velocity=-0.5, max_velocity=1.0)
    assert lim.limit(10.0, 0.0, 0.0, 0.5) == 1.0
    assert lim.limit(-10.0, 0.0, 0.0, 0.5) == -0.5
    assert lim.limit(0.3, 0.0, 0.0, 0.5) == 0.3


def test_velocity_minimum_defaults_to_minus_the_maximum():
    assert SpeedLimiter(max_velocity=1.0).limit(-10.0, 0.0, 0.0, 0.5) == -1.0
    # a minimum without a maximum does nothing, as in ros2_controllers
    assert SpeedLimiter(min_velocity=-1.0).limit(-10.0, 0.0, 0.0, 0.5) == -10.0


def test_acceleration_limit_from_rest_both_ways():
    """From rest, dt = 0.5: max_acceleration 0.5 → +0.25; reverse −0.3 → −0.15."""
    lim = SpeedLimiter(max_acceleration=0.5, max_acceleration_reverse=-0.3)
    assert lim.limit(10.0, 0.0, 0.0, 0.5) == pytest.approx(0.25, abs=EXACT)
    assert lim.limit(-10.0, 0.0, 0.0, 0.5) == pytest.approx(-0.15, abs=EXACT)


def test_deceleration_limits_depend_on_the_direction_of_travel():
    """Slowing from +1 uses max_deceleration; slowing from −1 max_deceleration_reverse."""
    lim = SpeedLimiter(max_acceleration=0.5, max_acceleration_reverse=-0.5,
                       max_deceleration=-2.0, max_deceleration_reverse=4.0)  # fmt: skip
    assert lim.limit(-10.0, 1.0, 1.0, 0.1) == pytest.approx(1.0 - 0.2, abs=EXACT)
    assert lim.limit(10.0, -1.0, -1.0, 0.1) == pytest.approx(-1.0 + 0.4, abs=EXACT)
    # speeding up in either direction keeps the acceleration limits
    assert lim.limit(10.0, 1.0, 1.0, 0.1) == pytest.approx(1.05, abs=EXACT)
    assert lim.limit(-10.0, -1.0, -1.0, 0.1) == pytest.approx(-1.05, abs=EXACT)


def test_symmetric_defaults_of_the_acceleration_limits():
    """Only max_acceleration given: every change is within ±max_acceleration·dt."""
    lim = SpeedLimiter(max_acceleration=1.0)
    for v0 in (-1.0, 0.0, 1.0):
        assert lim.limit(v0 + 10.0, v0, v0, 0.1) == pytest.approx(v0 + 0.1, abs=EXACT)
        assert lim.limit(v0 - 10.0, v0, v0, 0.1) == pytest.approx(v0 - 0.1, abs=EXACT)


def test_jerk_limit_while_the_acceleration_grows():
    """dt = 0.5, v1 = v0 = 0, max_jerk 1: the change may grow by 1·0.25 at most."""
    lim = SpeedLimiter(max_jerk=1.0)
    assert lim.limit(10.0, 0.0, 0.0, 0.5) == pytest.approx(0.25, abs=EXACT)
    assert lim.limit(-10.0, 0.0, 0.0, 0.5) == pytest.approx(-0.25, abs=EXACT)


def test_jerk_limit_is_not_applied_while_the_acceleration_shrinks():
    """Last change +1 (v1 = 0, v0 = 1), now +0.2: the acceleration falls; not limited."""
    lim = SpeedLimiter(max_jerk=0.1)
    assert lim.limit(1.2, 1.0, 0.0, 0.5) == 1.2
    # growing again (+1.5 after +1) is limited to +1 + 0.1·0.25
    assert lim.limit(2.5, 1.0, 0.0, 0.5) == pytest.approx(2.025, abs=EXACT)


def test_all_limits_in_order_jerk_acceleration_velocity():
    lim = SpeedLimiter(max_velocity=0.2, max_acceleration=1.0, max_jerk=10.0)
    # jerk allows 2.5 (10·0.25·... ), acceleration 0.5, velocity 0.2
    assert lim.limit(10.0, 0.0, 0.0, 0.5) == 0.2
    lim = SpeedLimiter(max_velocity=5.0, max_acceleration=1.0, max_jerk=1.0)
    # jerk: 0.25; acceleration allows 0.5: the jerk limit wins
    assert lim.limit(10.0, 0.0, 0.0, 0.5) == pytest.approx(0.25, abs=EXACT)


def test_a_run_of_commands_reaches_the_target_at_the_acceleration_limit():
    """Repeated calls ramp linearly: 0 → 1 m/s at 2 m/s² takes 0.5 s at 50 Hz."""
    lim = SpeedLimiter(max_velocity=1.0, max_acceleration=2.0)
    v1 = v0 = 0.0
    sent = []
    for _ in range(40):
        v = lim.limit(1.0, v0, v1, 0.02)
        v1, v0 = v0, v
        sent.append(v)
    assert sent[24] == pytest.approx(1.0, abs=EXACT)
    assert sent[10] == pytest.approx(0.44, abs=EXACT)
    assert all(b - a <= 0.04 + EXACT for a, b in itertools.pairwise(sent))


@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        ({"min_velocity": 2.0, "max_velocity": 1.0}, "min_velocity"),
        ({"max_acceleration": 1.0, "max_acceleration_reverse": 2.0}, "max_acceleration_reverse"),
        ({"max_acceleration": 1.0, "max_deceleration": 2.0, "max_deceleration_reverse": 1.0},
         "max_deceleration"),
        ({"min_jerk": 1.0, "max_jerk": -1.0}, "min_jerk"),
        ({"max_velocity": math.nan}, "finite"),
        ({"max_acceleration": 1.0, "max_deceleration": 2.0}, "max_deceleration must be <= 0"),
        ({"max_acceleration": -1.0}, "max_acceleration must be >= 0"),
        ({"max_acceleration": 1.0, "max_deceleration_reverse": -2.0},
         "max_deceleration_reverse must be >= 0"),
        ({"max_jerk": math.inf}, "finite"),
    ],
)  # fmt: skip
def test_wrong_parameters_are_refused(kwargs, words):
    with pytest.raises(ConfigError, match=words):
        SpeedLimiter(**kwargs)


@pytest.mark.parametrize("dt", [0.0, -0.1, math.nan])
def test_a_period_that_is_not_positive_is_refused(dt):
    with pytest.raises(ConfigError, match="dt"):
        SpeedLimiter(max_velocity=1.0).limit(0.5, 0.0, 0.0, dt)
