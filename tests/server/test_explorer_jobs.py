"""An explorer request is a job: the answer is the command line's, to the last bit.

Independent facts: the CSV of ``mecanum allocate --no-limits`` and ``mecanum inverse`` for
the same robot and trajectory (floats written with ``repr``: read back exactly).
"""

from __future__ import annotations

import numpy as np
import pytest

from mecanum.cli import main
from mecanum.io import read_timeseries_csv
from mecanum.server import RequestError, explore, preset_robot

X, Y, PSI = "0.2*sin(0.5*t)", "0.1*(1-cos(t))", "0.1*t"


def _request(robot: str = "thesis"):
    trajectory = {"x": X, "y": Y, "psi": PSI}
    return {"robot": preset_robot(robot), "trajectory": trajectory, "t_end_s": 3.0, "dt_s": 0.1}


def _cli(tmp_path, capsys, *argv: str) -> dict[str, np.ndarray]:
    out = tmp_path / "c.csv"
    flags = ["--x", X, "--y", Y, "--psi", PSI, "--t-end", "3", "--dt", "0.1", "--out", str(out)]
    assert main([*argv, *flags]) == 0, capsys.readouterr().err
    capsys.readouterr()
    return read_timeseries_csv(out)


def test_torques_and_voltages_are_those_of_allocate_without_limits(tmp_path, capsys):
    answer = explore(_request())
    c = _cli(tmp_path, capsys, "allocate", "--no-limits")
    np.testing.assert_array_equal(answer["t"], c["t_s"])
    np.testing.assert_array_equal(answer["pose"]["x"], c["x_m"])
    for i in range(4):
        np.testing.assert_array_equal(answer["wheel_rates"][i], c[f"phidot{i + 1}_rad_s"])
        np.testing.assert_array_equal(answer["torques"][i], c[f"M{i + 1}_Nm"])
        np.testing.assert_array_equal(answer["voltages"][i], c[f"U{i + 1}_V"])
        np.testing.assert_array_equal(answer["currents"][i], c[f"I{i + 1}_A"])


def test_a_robot_without_body_gets_the_wheel_rates_of_inverse(tmp_path, capsys):
    answer = explore(_request("kiwi"))
    c = _cli(tmp_path, capsys, "inverse", "--robot", "kiwi")
    assert answer["torques"] is None and answer["voltages"] is None
    for i in range(3):
        np.testing.assert_array_equal(answer["wheel_rates"][i], c[f"phidot{i + 1}_rad_s"])
    np.testing.assert_array_equal(answer["pose"]["psi"], c["psi_rad"])


def test_every_problem_of_a_request_at_once_in_its_words():
    robot = preset_robot("thesis")
    robot["wheels"][2]["radius_m"] = -0.01
    trajectory = {"x": "t +* 2", "y": "sin(", "psi": "0"}
    request = {"robot": robot, "trajectory": trajectory, "t_end_s": -1.0, "dt_s": 0.1}
    with pytest.raises(RequestError) as info:
        explore(request)
    problems = info.value.problems
    assert problems[0] == "robot: wheels[3] (rear_left): radius_m must be > 0, got -0.01"
    assert any(p.startswith("trajectory.x: syntax error") for p in problems)
    assert any(p.startswith("trajectory.y: syntax error") for p in problems)
    assert "t_end_s must be in (0, 600] s, got -1" in problems
    assert len(problems) == 4
