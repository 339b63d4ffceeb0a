"""The twist-split RK4 of a torque-driven one-shot run is the compiled kernel, bit for bit."""

from __future__ import annotations

import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

from mecanum.expressions import parse_expression
from mecanum.geometry import BodySpec, preset
from mecanum.simulate import _kernels, _kernels_engine, _plain, _twist_rk4, simulate_dynamics
from robots import off_centre_robot

TORQUES = (
    lambda t: 0.1 * np.sin(t),
    lambda t: 0.05 + 0.02 * t,
    lambda t: -0.03 * np.cos(2 * t),
    lambda t: 0.08 + 0 * t,
)


def _arguments(robot, **kw):
    """The arguments simulate_dynamics passes to the compiled kernel for a run."""
    seen = {}
    original, aot = _kernels.rk4_dynamics, _kernels_engine._module

    def spy(*args):
        seen["args"] = args
        return original(*args)

    _kernels.rk4_dynamics = spy
    _kernels_engine._module = None  # the JIT's route, with or without an ahead-of-time build
    try:
        simulate_dynamics(robot, method="rk4", **kw)
    except Exception:  # a diverging or failing run: the kernel ran and said so
        pass
    finally:
        _kernels.rk4_dynamics = original
        _kernels_engine._module = aot
    return seen["args"]


def _cases():
    kiwi = replace(preset("kiwi"), body=BodySpec(mass=2.0, inertia=0.02))
    thesis = preset("thesis")  # motors: the electrical energy is integrated too
    small = [lambda t, i=i: 1e-4 * (1 + 0.5 * np.sin(t + i)) for i in range(1, 5)]
    return {
        # off-centre mass (β ≠ 0, M_r⁻¹ full), outputs every 100 substeps
        "off_centre": (off_centre_robot(), dict(torques=TORQUES, t_end=2.0, dt=0.1, step=1e-3)),
        # three wheels, unequal substeps (0.3 s cut into 5 of 0.06 s, the last interval 0.1 s)
        "three_wheels_uneven": (kiwi, dict(torques=TORQUES[:3], t_end=1.0, dt=0.3, step=0.07)),
        # the benchmark's run, shortened: motors, every substep an output row
        "motors_every_row": (thesis, dict(torques=small, t_end=0.5, dt=1e-3, step=1e-3)),
        # moving and turning from the start, a non-zero start angle of the wheels
        "initial_state": (
            off_centre_robot(),
            dict(
                torques=TORQUES,
                t_end=1.0,
                dt=0.05,
                step=2e-3,
                initial_pose=(0.3, -0.2, 2.0),
                initial_velocity_world=(0.4, -0.1, 1.5),
                initial_wheel_angles=(0.1, -2, 3, 0),
            ),
        ),
        # a run the kernel stops (diverging): handed to the plain copy, same step reached
        "diverging": (
            off_centre_robot(),
            dict(torques=[parse_expression("exp(8*t)")] * 4, t_end=2.0, dt=0.1, step=1e-3),
        ),
        # voltages: passed to the plain copy of the kernel
        "voltages": (
            thesis,
            dict(
                voltages=[parse_expression(e) for e in ("3*sin(t)", "2", "-1", "0.5*t")],
                t_end=1.0,
                dt=0.1,
                step=1e-3,
            ),
        ),
    }


CASES = _cases()


@pytest.mark.parametrize("case", list(CASES))
def test_twist_split_rk4_is_the_compiled_kernel_bit_for_bit(case):
    robot, kw = CASES[case]
    args = _arguments(robot, **kw)
    compiled, split = _kernels.rk4_dynamics(*args), _twist_rk4.rk4_dynamics(*args)
    assert split[1:] == compiled[1:]
    assert split[0].shape == compiled[0].shape
    assert np.array_equal(split[0], compiled[0])
    assert (compiled[1] != _kernels.OK) == (case == "diverging")
    if case in ("off_centre", "motors_every_row"):  # a run that moves and turns
        assert np.ptp(compiled[0][:, 2]) > 1e-6 and np.ptp(compiled[0][:, 0]) > 1e-9


def test_energy_components_are_not_trivial():
    # The work and electrical energy columns are integrated by the vectorised part: they must
    # be non-zero for the bit-for-bit comparison above to say something about them.
    robot, kw = CASES["motors_every_row"]
    rows = _kernels.rk4_dynamics(*_arguments(robot, **kw))[0]
    n = robot.n_wheels
    assert np.all(rows[-1, 3 : 3 + n] != 0.0)
    assert rows[-1, 6 + n] > 0.0 and rows[-1, 7 + n] > 0.0


def test_plain_copy_still_serves_voltage_runs():
    robot, kw = CASES["voltages"]
    args = _arguments(robot, **kw)
    a, b = _plain.rk4_dynamics(*args), _twist_rk4.rk4_dynamics(*args)
    assert a[1:] == b[1:] and np.array_equal(a[0], b[0])


def test_a_fresh_process_takes_the_split_engine_and_writes_the_kernel_numbers(tmp_path):
    # The one-shot path in a process that has not loaded numba: engine "python" (or
    # "ahead-of-time" where make install built the kernel for today's source), numba never
    # imported, the rows those of the compiled kernel in this process.
    aot = _kernels_engine.compiled() is not None
    code = (
        "import sys, numpy as np\n"
        "from mecanum.geometry import preset\n"
        "from mecanum.simulate import simulate_dynamics\n"
        "tq = [lambda t, i=i: 1e-4 * (1 + 0.5 * np.sin(t + i)) for i in range(1, 5)]\n"
        "run = simulate_dynamics(preset('thesis'), torques=tq, t_end=0.5, dt=1e-3,"
        " method='rk4', step=1e-3)\n"
        f"assert run.solver['engine'] == {'ahead-of-time' if aot else 'python'!r}, run.solver\n"
        "assert 'numba' not in sys.modules\n"
        f"np.save({str(tmp_path / 'pose.npy')!r}, run.pose)\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, timeout=120)
    robot, kw = CASES["motors_every_row"]
    here = simulate_dynamics(robot, method="rk4", **kw)
    assert here.solver["engine"] == ("ahead-of-time" if aot else "compiled")
    assert np.array_equal(np.load(tmp_path / "pose.npy"), here.pose)
