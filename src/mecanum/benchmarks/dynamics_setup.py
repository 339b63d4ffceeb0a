"""The shared setup of the dynamics benchmarks: the robot, the run, the torques, our runs.

Used by :mod:`mecanum.benchmarks.dynamics` (our RK4 beside the naive route) and
:mod:`mecanum.benchmarks.dynamics_command` (the real-time factor and the whole command).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Callable

import numpy as np

from mecanum.geometry import RobotSpec

__all__ = [
    "capture_kernel_arguments",
    "final_state",
    "ours",
    "state_difference",
    "torque_expressions",
    "torque_functions",
]

ROBOT = "thesis"
#: Simulated time [s] and fixed RK4 step [s] of the comparison: 10 s at 1 kHz.
T_END = 10.0
STEP = 1e-3
#: Simulated time of the naive baseline in --quick mode [s], scaled linearly to T_END.
QUICK_NAIVE_T_END = 2.0
#: Torque amplitude [N·m] of M_i(t) = A (1 + 0.5 sin(t + i)), i = 1..4: unequal and varying,
#: so the robot turns (ψ̈ ≠ 0) while it drives.
TORQUE = 1e-4
TARGET_NAIVE_RATIO = 1000.0
#: The whole ``mecanum simulate`` of 10 s at 1 kHz, start-up included [s] (issue 18).
TARGET_COMMAND_S = 0.25
#: Relative tolerance of the adaptive reference (DOP853), ten times tighter than the default.
REFERENCE_RTOL = 1e-13
#: How long a subprocess benchmark may take before it is abandoned [s].
SUBPROCESS_TIMEOUT = 300


def torque_expressions(n: int = 4) -> tuple[str, ...]:
    """The wheel torques as ``mecanum`` CLI expressions in t: M_i(t) [N·m], i = 1..n."""
    return tuple(f"{TORQUE:g}*(1 + 0.5*sin(t + {i}))" for i in range(1, n + 1))


def torque_functions(n: int = 4) -> tuple[Callable, ...]:
    """M_i(t) = 1e-4 (1 + 0.5 sin(t + i)) [N·m], i = 1..n; accept floats and arrays of t."""
    return tuple(lambda t, i=i: TORQUE * (1.0 + 0.5 * np.sin(t + i)) for i in range(1, n + 1))


def ours(robot: RobotSpec, t_end: float, dt: float, **solver):
    """Our dynamic run from rest under :func:`torque_functions`."""
    from mecanum.simulate import simulate_dynamics

    return simulate_dynamics(
        robot, torques=torque_functions(robot.n_wheels), t_end=t_end, dt=dt, **solver
    )


def final_state(run) -> np.ndarray:
    """(q, q̇) at the last row of a :class:`~mecanum.simulate.DynamicRun`, world frame."""
    return np.concatenate(
        [run.pose[-1], run.wheel_angles[-1], run.velocity_world[-1], run.wheel_rates[-1]]
    )


def _kernel_arguments(robot: RobotSpec, t_end: float, dt: float) -> tuple:
    """The arguments ``simulate_dynamics`` passes to the compiled kernel, captured once."""
    return capture_kernel_arguments(lambda: ours(robot, t_end, dt, method="rk4", step=STEP))


def capture_kernel_arguments(run: Callable[[], object]) -> tuple:
    """The arguments of the first ``rk4_dynamics`` call that ``run()`` makes.

    The run is sent through the numba JIT kernel (the module compiled ahead of time, where
    built, is set aside meanwhile): both take the same arguments.
    """
    from mecanum.simulate import _kernels, _kernels_engine

    original = _kernels.rk4_dynamics
    aot = _kernels_engine.compiled()
    captured: list[tuple] = []

    def capture(*args):
        captured.append(args)
        return original(*args)

    _kernels.rk4_dynamics = capture
    _kernels_engine._module = None
    try:
        run()
    finally:
        _kernels.rk4_dynamics = original
        _kernels_engine._module = aot
    return captured[0]


def _groups(n: int) -> dict[str, slice]:
    s = 3 + n
    return {
        "position": slice(0, 2),
        "heading": slice(2, 3),
        "wheel angles": slice(3, s),
        "velocity": slice(s, s + 2),
        "yaw rate": slice(s + 2, s + 3),
        "wheel rates": slice(s + 3, 2 * s),
    }


def state_difference(y: np.ndarray, ref: np.ndarray, n: int) -> dict[str, float]:
    """‖y − ref‖∞ / ‖ref‖∞ per group of the state (q, q̇): position, heading, ...

    Position is measured against the distance from the start (the robot starts at the
    origin), so the figure is a relative error of the motion, not of the coordinates.
    """
    return {
        name: float(np.max(np.abs(y[sl] - ref[sl])) / np.max(np.abs(ref[sl])))
        for name, sl in _groups(n).items()
    }


def _subprocess_json(code: str, env: dict[str, str] | None = None) -> dict:
    """Run ``code`` in a fresh interpreter and parse the JSON of its last line."""
    out = subprocess.run(
        [sys.executable, "-c", code],
        env={**os.environ, **(env or {})},
        capture_output=True,
        text=True,
        timeout=SUBPROCESS_TIMEOUT,
        check=True,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])
