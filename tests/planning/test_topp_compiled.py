"""The time law's kernels compiled ahead of time against the same kernels through numba's JIT.

``make install`` compiles :mod:`mecanum.planning._topp_kernels` with ``numba.pycc``
(:mod:`mecanum.planning._topp_build`) so that a plan in a new process loads no numba. Both
are the same Python functions through the same LLVM without fast-math, so they must give the
same bits: compared here call by call on every kernel's inputs of a real plan (issue 15's
waypoints on the competition robot, which goes through all five kernels).
"""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from aot_support import current_or_built
from mecanum.geometry import preset
from mecanum.planning import _topp_build, _topp_engine, _topp_kernels, plan

KERNELS = ("backward", "combine", "forward", "max_velocity", "split")
#: Calls of each kernel compared (a plan makes hundreds; the first ones span the shape search's
#: start, its line searches and the fine time law's different grid).
CALLS = 40


@pytest.fixture(scope="module")
def compiled(tmp_path_factory):
    """The installed build if it is current, else one built here (as ``make install`` does)."""
    return current_or_built(_topp_build, tmp_path_factory.mktemp("aot"))


@pytest.fixture(scope="module")
def kernel_calls():
    """The arguments of the first ``CALLS`` calls of each kernel in a plan (run on the JIT)."""
    calls = {name: [] for name in KERNELS}
    saved = {name: getattr(_topp_engine, name) for name in KERNELS}

    def recorder(name):
        jit = getattr(_topp_kernels, name)

        def call(*args):
            if len(calls[name]) < CALLS:
                calls[name].append(args)
            return jit(*args)

        return call

    try:
        for name in KERNELS:
            setattr(_topp_engine, name, recorder(name))
        plan(preset("competition"), ((0.0, 0.0, 0.0), (2.0, 1.0, math.pi / 2), (4.0, 0.0, 0.0)))
    finally:
        for name, f in saved.items():
            setattr(_topp_engine, name, f)
    return calls


def _leaves(value):
    if isinstance(value, tuple):
        for v in value:
            yield from _leaves(v)
    else:
        yield value


def _bits(value):
    if isinstance(value, np.ndarray):
        return value.dtype.str, value.shape, value.tobytes()
    return type(value).__name__, value


@pytest.mark.parametrize("name", KERNELS)
def test_compiled_kernel_gives_the_jits_bits(compiled, kernel_calls, name):
    assert kernel_calls[name], f"the plan made no call of {name}"
    for args in kernel_calls[name]:
        jit = [_bits(v) for v in _leaves(getattr(_topp_kernels, name)(*args))]
        aot = [_bits(v) for v in _leaves(getattr(compiled, name)(*args))]
        assert aot == jit


def test_the_installed_build_is_current():
    """``make install`` (run by ``make test``) builds the module for today's kernels."""
    assert _topp_engine.ENGINE == "ahead-of-time", (
        "mecanum/planning/_topp_compiled is missing or stale: run 'make install'"
    )
    assert _topp_engine._module.source_sha256() == _topp_build.source_sha256()


def test_a_plan_in_a_new_process_loads_no_numba():
    code = (
        "import math, sys; from mecanum.geometry import preset; from mecanum.planning import plan; "
        "plan(preset('competition'), ((0, 0, 0), (2, 1, math.pi / 2), (4, 0, 0))); "
        "from mecanum.planning import _topp_engine; "
        "print(_topp_engine.ENGINE, 'numba' in sys.modules)"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=300
    )
    assert out.stdout.split() == ["ahead-of-time", "False"]
