"""The dynamic RK4 kernel compiled ahead of time against the same kernel through numba's JIT.

``make install`` compiles :func:`mecanum.simulate._kernels.rk4_dynamics` with ``numba.pycc``
(:mod:`mecanum.simulate._kernels_build`) so that a one-shot fixed-step run loads no numba. Both
are the same Python function through the same LLVM without fast-math, so they must give the
same bits: compared here with ``==`` on the rows' bit patterns (−0.0 ≠ 0.0, NaN = NaN), the
status and the substep reached, on the arguments ``simulate_dynamics`` really passes (recorded
on the ahead-of-time route) — four robots, both drives, and the runs the kernel stops.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from aot_support import current_or_built
from mecanum.errors import SimulationError
from mecanum.expressions import parse_expression
from mecanum.geometry import BodySpec, RobotSpec, WheelSpec, preset
from mecanum.motor import MAXON_DCX16S
from mecanum.simulate import (
    _kernels,
    _kernels_build,
    _kernels_engine,
    _plain,
    _twist_rk4,
    simulate_dynamics,
)
from robots import driven_off_centre_robot, massive_kiwi, off_centre_robot

TORQUES = (
    lambda t: 0.1 * np.sin(t),
    lambda t: 0.05 + 0.02 * t,
    lambda t: -0.03 * np.cos(2 * t),
    lambda t: 0.08 + 0 * t,
    lambda t: -0.06 + 0.01 * t * t,
    lambda t: 0.04 * np.sin(3 * t + 1),
)
#: The command line's torques on the thesis robot (issue 18's run), as callables.
SMALL = [lambda t, i=i: 1e-4 * (1 + 0.5 * np.sin(t + i)) for i in range(1, 5)]
VOLTAGES = ("3*sin(t)", "2", "-1", "0.5*t", "1 - 0.3*t", "-2*cos(2*t)")


def six_wheel_robot() -> RobotSpec:
    """Six Mecanum wheels with masses and a Maxon DCX 16 S each, G off their centre, unequal
    radii and rollers (a body for the dynamics: 3 kg, 0.05 kg m²)."""
    spots = [
        (0.23, 0.16),
        (0.21, -0.14),
        (0.01, 0.17),
        (-0.02, -0.15),
        (-0.19, 0.16),
        (-0.18, -0.13),
    ]
    deltas = (0.7, -0.8, 0.75, -0.72, 0.81, -0.77)
    wheels = tuple(
        WheelSpec(
            name=f"w{i + 1}",
            x=x,
            y=y,
            radius=0.05 + 0.002 * i,
            roller_angle=d,
            mass=0.2 + 0.01 * i,
            inertia_axle=2e-4,
            inertia_vertical=1e-4,
        )
        for i, ((x, y), d) in enumerate(zip(spots, deltas, strict=True))
    )
    return RobotSpec(
        name="six", wheels=wheels, body=BodySpec(mass=3.0, inertia=0.05), motor=MAXON_DCX16S
    )


def _voltages(n):
    return [parse_expression(e) for e in VOLTAGES[:n]]


#: name: (robot, simulate_dynamics keywords, the status the kernel ends with)
CASES = {
    # motors on a torque drive (the electrical energy integrated too), every substep a row
    "thesis-torques": (
        preset("thesis"),
        dict(torques=SMALL, t_end=0.5, dt=1e-3, step=1e-3),
        _kernels.OK,
    ),
    "thesis-voltages": (
        preset("thesis"),
        dict(voltages=_voltages(4), t_end=1.0, dt=0.1, step=1e-3),
        _kernels.OK,
    ),
    # three omni wheels, unequal substeps (0.3 s cut into 5 of 0.06 s, the last interval 0.1 s)
    "kiwi-torques": (
        massive_kiwi(),
        dict(torques=TORQUES[:3], t_end=1.0, dt=0.3, step=0.07),
        _kernels.OK,
    ),
    "six-wheels-torques": (
        six_wheel_robot(),
        dict(torques=TORQUES, t_end=1.0, dt=0.05, step=2e-3),
        _kernels.OK,
    ),
    "six-wheels-voltages": (
        six_wheel_robot(),
        dict(voltages=_voltages(6), t_end=1.0, dt=0.05, step=2e-3),
        _kernels.OK,
    ),
    # off-centre G (β ≠ 0, M_r⁻¹ full), moving and turning from the start
    "off-centre-torques": (
        off_centre_robot(),
        dict(
            torques=TORQUES[:4],
            t_end=1.0,
            dt=0.05,
            step=2e-3,
            initial_pose=(0.3, -0.2, 2.0),
            initial_velocity_world=(0.4, -0.1, 1.5),
            initial_wheel_angles=(0.1, -2, 3, 0),
        ),
        _kernels.OK,
    ),
    "off-centre-voltages": (
        driven_off_centre_robot(),
        dict(voltages=_voltages(4), t_end=1.0, dt=0.1, step=1e-3),
        _kernels.OK,
    ),
    # a wheel rate beyond the divergence bound: the kernel stops and says where
    "diverging": (
        off_centre_robot(),
        dict(torques=[parse_expression("exp(8*t)")] * 4, t_end=2.0, dt=0.1, step=1e-3),
        _kernels.DIVERGED,
    ),
}


class _Recorder:
    """Stands for the compiled module in the engine choice, and records each call."""

    def __init__(self, module):
        self.module, self.calls = module, []

    def rk4_dynamics(self, *args):
        self.calls.append(args)
        return self.module.rk4_dynamics(*args)


@pytest.fixture(scope="module")
def compiled(tmp_path_factory):
    """The installed build if it is current, else one built here (as ``make install`` does)."""
    return current_or_built(_kernels_build, tmp_path_factory.mktemp("aot"))


@pytest.fixture(scope="module")
def runs(compiled):
    """name: (the kernel's arguments as simulate_dynamics passes them, the run's solver dict)."""
    out = {}
    with pytest.MonkeyPatch.context() as mp:
        for name, (robot, kw, _) in CASES.items():
            recorder = _Recorder(compiled)
            mp.setattr(_kernels_engine, "_module", recorder)
            try:
                solver = simulate_dynamics(robot, method="rk4", **kw).solver
            except SimulationError:  # the diverging run: the kernel ran and stopped
                solver = None
            (args,) = recorder.calls
            out[name] = args, solver
    return out


def _bits(result):
    rows, status, reached = result
    return rows.dtype.str, rows.shape, rows.tobytes(), type(status), status, reached


@pytest.mark.parametrize("case", list(CASES))
def test_compiled_kernel_gives_the_jits_bits(compiled, runs, case):
    args, solver = runs[case]
    aot, jit = compiled.rk4_dynamics(*args), _kernels.rk4_dynamics(*args)
    assert _bits(aot) == _bits(jit)
    assert aot[1] == CASES[case][2]
    if solver is not None:
        assert solver["engine"] == "ahead-of-time"
    rows = aot[0]
    assert np.ptp(rows[:, 0]) > 1e-9 and np.ptp(rows[:, 2]) > 1e-9  # the robot moves, turns
    n = args[5].shape[0]
    assert rows[-1, 6 + n] != 0.0  # the input work is integrated
    if args[13]:  # motors: the electrical energy too
        assert rows[-1, 7 + n] > 0.0


def test_a_non_finite_input_stops_both_at_the_same_substep(compiled, runs):
    # A NaN torque does not trip the divergence bound (NaN > limit is False): the state turns
    # NaN and the kernel reports NONFINITE after the step it spoiled. simulate_dynamics never
    # passes one (it stops before the first non-finite input), so the arguments are edited.
    for case in ("thesis-torques", "six-wheels-voltages"):
        args = list(runs[case][0])
        u_mid = args[3].copy()
        u_mid[37, 1] = np.nan
        args[3] = u_mid
        aot, jit = compiled.rk4_dynamics(*args), _kernels.rk4_dynamics(*args)
        assert _bits(aot) == _bits(jit)
        assert aot[1] == _kernels.NONFINITE and aot[2] == 38
        assert np.all(np.isfinite(aot[0]))  # the rows before the stop


def test_the_same_run_and_the_same_error_through_simulate_dynamics(compiled, monkeypatch):
    robot, kw, _ = CASES["thesis-torques"]
    monkeypatch.setattr(_kernels_engine, "_module", compiled)
    aot = simulate_dynamics(robot, method="rk4", **kw)
    robot_d, kw_d, _ = CASES["diverging"]
    with pytest.raises(SimulationError) as aot_error:
        simulate_dynamics(robot_d, method="rk4", **kw_d)
    monkeypatch.setattr(_kernels_engine, "_module", None)  # as without a current build
    jit = simulate_dynamics(robot, method="rk4", **kw)  # _kernels is loaded here: the JIT runs
    with pytest.raises(SimulationError) as jit_error:
        simulate_dynamics(robot_d, method="rk4", **kw_d)
    assert (aot.solver["engine"], jit.solver["engine"]) == ("ahead-of-time", "compiled")
    assert {k: v for k, v in aot.solver.items() if k != "engine"} == {
        k: v for k, v in jit.solver.items() if k != "engine"
    }
    for name, value in aot.columns().items():
        assert value.tobytes() == jit.columns()[name].tobytes(), name
    assert str(aot_error.value) == str(jit_error.value)
    assert "diverges" in str(aot_error.value)


def test_the_status_codes_are_the_kernels():
    # dynamic.py reads the statuses of every engine from _kernels_engine (no numba import).
    codes = (_kernels.OK, _kernels.DIVERGED, _kernels.NONFINITE)
    assert (_kernels_engine.OK, _kernels_engine.DIVERGED, _kernels_engine.NONFINITE) == codes
    assert (_plain.OK, _plain.DIVERGED, _plain.NONFINITE) == codes
    assert (_twist_rk4.OK, _twist_rk4.DIVERGED, _twist_rk4.NONFINITE) == codes
    assert len(set(codes)) == 3


def test_a_stale_build_is_not_taken(tmp_path, monkeypatch):
    # A build records the hash of the kernel's source: edit the source and it no longer runs.
    for name in _kernels_build._SOURCES:
        (tmp_path / name).write_bytes((_kernels_build._HERE / name).read_bytes())
    with (tmp_path / "_kernels.py").open("a") as f:
        f.write("\n# an edit\n")
    monkeypatch.setattr(_kernels_build._BUILD, "directory", tmp_path)
    assert _kernels_build.current_module() is None
    monkeypatch.setattr(_kernels_engine, "_module", _kernels_engine._UNSET)  # look it up again
    robot, kw, _ = CASES["kiwi-torques"]
    assert simulate_dynamics(robot, method="rk4", **kw).solver["engine"] == "compiled"


def test_the_installed_build_is_current():
    """``make install`` builds the module for today's kernel."""
    module = _kernels_build.current_module()
    assert module is not None, (
        "mecanum/simulate/_kernels_compiled is missing or stale: run 'make install' "
        "(python -m mecanum.simulate._kernels_build --if-stale)"
    )
    assert module.source_sha256() == _kernels_build.source_sha256()


def test_a_one_shot_run_in_a_new_process_loads_no_numba(tmp_path):
    # The command line's run (issue 18): the thesis robot, 2 s at 1 kHz, RK4 at 1 ms.
    code = (
        "import sys, numpy as np\n"
        "from mecanum.geometry import preset\n"
        "from mecanum.simulate import simulate_dynamics\n"
        "tq = [lambda t, i=i: 1e-4 * (1 + 0.5 * np.sin(t + i)) for i in range(1, 5)]\n"
        "run = simulate_dynamics(preset('thesis'), torques=tq, t_end=2.0, dt=1e-3,"
        " method='rk4', step=1e-3)\n"
        f"np.save({str(tmp_path / 'pose.npy')!r}, run.pose)\n"
        "print(run.solver['engine'], 'numba' in sys.modules)\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120
    )
    assert out.stdout.split() == ["ahead-of-time", "False"]
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(_kernels_engine, "_module", None)
        here = simulate_dynamics(
            preset("thesis"), torques=SMALL, t_end=2.0, dt=1e-3, method="rk4", step=1e-3
        )
    assert here.solver["engine"] == "compiled"
    assert np.load(tmp_path / "pose.npy").tobytes() == here.pose.tobytes()


def test_if_stale_builds_nothing_when_current(compiled, monkeypatch, capsys):
    # make install runs `python -m mecanum.simulate._kernels_build --if-stale` every time.
    monkeypatch.setattr(_kernels_build, "current_module", lambda: compiled)
    monkeypatch.setattr(_kernels_build, "build", lambda directory=None: pytest.fail("built"))
    assert _kernels_build.main(["--if-stale"]) == 0
    assert capsys.readouterr().out == "dynamic RK4 kernel: the compiled module is up to date\n"
