"""``AllocateJob(compare=False)``: the same allocation, without the other splits.

A sweep point or an explorer request needs the allocation only; the comparison with the
proportional, preload and idle-wheel splits (``allocation.compare_allocations``) is then
skipped. The allocation itself must not change: every column equal bit for bit.
"""

from __future__ import annotations

import numpy as np

from mecanum.geometry import preset
from mecanum.jobs import AllocateJob


def _job(**fields) -> AllocateJob:
    return AllocateJob(
        robot=preset("thesis"),
        robot_source="thesis",
        x="cos(2*t)",
        y="sin(t)",
        psi="0.3*sin(t)",
        t_end=2.0,
        dt=0.1,
        limits=False,
        **fields,
    )


def test_without_the_comparison_the_columns_are_the_same_bit_for_bit():
    full, bare = _job().run(), _job(compare=False).run()
    assert list(full.columns) == list(bare.columns)
    for name in full.columns:
        np.testing.assert_array_equal(full.columns[name], bare.columns[name], err_msg=name)


def test_without_the_comparison_the_sidecar_says_none_and_no_saving_line():
    full, bare = _job().run(), _job(compare=False).run()
    assert {"proportional", "preload", "idle-wheel"} <= set(full.sidecar["comparison"])
    assert bare.sidecar["comparison"] is None
    assert bare.sidecar["energy"]["saving_vs_proportional"] is None
    assert full.sidecar["energy"]["saving_vs_proportional"] is not None
    assert any("against the proportional split" in line for line in full.summary)
    assert not any("against the proportional split" in line for line in bare.summary)
    assert [ln for ln in full.summary if "proportional" not in ln] == list(bare.summary)
