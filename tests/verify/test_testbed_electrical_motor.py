"""The testbed takes a motor given by its electrical constants (no datasheet stall torque)."""

from __future__ import annotations

import re

import pytest

from mecanum.geometry import preset
from mecanum.verify.testbed_model import mjcf

#: The REV NEO's datasheet stall torque [N·m] at 12 V, through the competition preset's 12:1.
NEO_STALL_AT_THE_WHEEL = 2.6 * 12.0


def test_the_actuator_force_range_is_the_stall_torque_k_t_u_over_r():
    xml = mjcf(preset("competition"), rollers=6)
    ranges = re.findall(r'<velocity name="wheel\d" joint="wheel\d"[^>]*forcerange="([^"]+)"', xml)
    assert len(ranges) == 4
    for text in ranges:
        low, high = (float(v) for v in text.split())
        # k_t U_n / R_a = (2.6/105)·12/(12/105) = 2.6 N·m exactly up to round-off of the
        # printed value (_fmt keeps 12 significant digits).
        assert high == pytest.approx(NEO_STALL_AT_THE_WHEEL, rel=1e-11) and low == -high
