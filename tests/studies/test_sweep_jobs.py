"""Each sweep point is a job: the same job, and so the same numbers, as the command's.

Independent facts: the CSV the command line writes for the same analysis (``mecanum
simulate``, ``inverse``, ``allocate --no-limits``; floats written with ``repr``, read back
exactly), and the layering of the packages (a fresh interpreter's ``sys.modules``).
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from mecanum.cli import main
from mecanum.geometry import preset
from mecanum.io import read_timeseries_csv
from mecanum.studies.sweep import ParameterSpec, ScenarioSpec, SweepSpec
from mecanum.sweeps import evaluate_run, point_job, run_sweep

TORQUES = ("1e-4", "2e-4*t", "1e-4", "-1e-4")


def _spec(scenario: ScenarioSpec, objectives: tuple[str, ...]) -> SweepSpec:
    return SweepSpec(
        robot=preset("thesis"),
        parameters=(ParameterSpec(name="body.mass_kg", values=(0.8,)),),  # the preset's own
        scenarios=(scenario,),
        objectives=objectives,
    )


def _cli(capsys, tmp_path, *argv: str) -> dict[str, np.ndarray]:
    out = tmp_path / f"{argv[0]}.csv"
    code = main([*argv, "--out", str(out)])
    assert code == 0, capsys.readouterr().err
    capsys.readouterr()
    return read_timeseries_csv(out)


def test_a_point_is_the_job_of_its_analysis():
    robot = preset("thesis")
    allocate = ScenarioSpec(name="a", analysis="allocate", x="t", y="0", t_end=1.0, dt=0.5,
                            objective="voltage")  # fmt: skip
    job = point_job(robot, allocate)
    # the sweep allocates without limits, as the thesis does
    assert (job.kind, job.objective, job.limits, job.x, job.psi) == ("allocate", "voltage",
                                                                    False, "t", "0")  # fmt: skip
    simulate = ScenarioSpec(name="s", analysis="simulate", torques=TORQUES, t_end=1.0, dt=0.5,
                            initial_pose=(1.0, 2.0, 0.5), initial_velocity_world=(0.1, 0, 0),
                            rtol=1e-10)  # fmt: skip
    job = point_job(robot, simulate)
    assert job.kind == "simulate" and job.torques == TORQUES and job.voltages is None
    assert (job.x0, job.y0, job.psi0, job.xdot0, job.rtol) == (1.0, 2.0, 0.5, 0.1, 1e-10)
    inverse = ScenarioSpec(name="i", analysis="inverse", x="t", y="0", t_end=1.0, dt=0.5)
    assert point_job(robot, inverse).kind == "inverse"
    for scenario in (allocate, simulate, inverse):
        assert point_job(robot, scenario).problems() == []


def test_simulate_points_equal_the_simulate_command(tmp_path, capsys):
    scenario = ScenarioSpec(name="s", analysis="simulate", torques=TORQUES, t_end=2.0, dt=0.5,
                            initial_pose=(0.0, 0.0, 0.3))  # fmt: skip
    spec = _spec(scenario, ("final_x_m", "final_psi_rad", "peak_wheel_rate_rad_s"))
    ((objectives, error),) = [evaluate_run(spec, (0.8,))]
    assert error == ""
    c = _cli(capsys, tmp_path, "simulate", "--torques", *TORQUES, "--psi0", "0.3", "--t-end",
             "2", "--dt", "0.5")  # fmt: skip
    rates = np.column_stack([c[f"phidot{i}_rad_s"] for i in range(1, 5)])
    assert objectives == (c["x_m"][-1], c["psi_rad"][-1], np.max(np.abs(rates)))


def test_inverse_and_allocate_points_equal_their_commands(tmp_path, capsys):
    path = ("0.2*sin(t)", "0.1*t**2", "0.1*t")
    inverse = ScenarioSpec(name="i", analysis="inverse", x=path[0], y=path[1], psi=path[2],
                           t_end=2.0, dt=0.25)  # fmt: skip
    result = run_sweep(_spec(inverse, ("peak_wheel_rate_rad_s", "peak_speed_m_s")))
    c = _cli(capsys, tmp_path, "inverse", "--x", path[0], "--y", path[1], "--psi", path[2],
             "--t-end", "2", "--dt", "0.25")  # fmt: skip
    rates = np.column_stack([c[f"phidot{i}_rad_s"] for i in range(1, 5)])
    speed = np.max(np.hypot(c["xdot_m_s"], c["ydot_m_s"]))
    assert result.objectives[0].tolist() == [np.max(np.abs(rates)), speed]
    allocate = ScenarioSpec(name="a", analysis="allocate", x=path[0], y=path[1], psi=path[2],
                            t_end=2.0, dt=0.25, objective="voltage")  # fmt: skip
    result = run_sweep(_spec(allocate, ("input_work_J", "peak_voltage_V", "peak_torque_Nm")))
    c = _cli(capsys, tmp_path, "allocate", "--x", path[0], "--y", path[1], "--psi", path[2],
             "--t-end", "2", "--dt", "0.25", "--objective", "voltage", "--no-limits")  # fmt: skip
    volts = np.column_stack([c[f"U{i}_V"] for i in range(1, 5)])
    torques = np.column_stack([c[f"M{i}_Nm"] for i in range(1, 5)])
    expected = [c["input_work_J"][-1], np.max(np.abs(volts)), np.max(np.abs(torques))]
    assert result.objectives[0].tolist() == expected


def test_a_point_the_job_refuses_fails_in_its_row():
    # a voltage drive needs a motor on every wheel: the job's problem is the row's error
    drive = ScenarioSpec(name="s", analysis="simulate", voltages=("1", "1", "1"), t_end=1.0, dt=0.5)
    kiwi = SweepSpec(
        robot=preset("kiwi"),
        parameters=(ParameterSpec(name="friction_coefficient", values=(0.5,)),),
        scenarios=(drive,),
        objectives=("final_x_m",),
    )
    objectives, error = evaluate_run(kiwi, (0.5,))
    assert np.isnan(objectives).all()
    assert error.startswith("JobInputError: "), error
    assert "voltages: robot 'kiwi' has no motor for wheel(s) 1 (" in error


@pytest.mark.parametrize(
    ("module", "absent"),
    [
        ("mecanum.studies.sweep", ("mecanum.jobs", "mecanum.sweeps")),
        ("mecanum.jobs", ("mecanum.sweeps",)),
    ],
)
def test_the_sweep_specs_sit_below_the_jobs_and_the_sweeps_above(module, absent):
    code = f"import sys, {module}; print([m for m in {absent!r} if m in sys.modules])"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stderr
