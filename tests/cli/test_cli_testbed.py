"""``mecanum testbed``: the MuJoCo testbed from the command line, as a measured-run CSV.

The physics of the testbed is checked in tests/verify/test_verify_testbed.py; here: the command
writes a measured run that the measured-run reader takes, its MJCF compiles in MuJoCo,
the drive follows the flags, and bad flags exit 2 with nothing written.
"""

from __future__ import annotations

import math

import pytest

from mecanum.cli import main
from mecanum.io.measured import read_measured_csv
from mecanum.io.results import read_sidecar

pytestmark = pytest.mark.slow

#: nexus100 wheel radius [m].
RADIUS = 0.05
#: Forward driving covers R·φ per radian only up to the roller envelope's ripple and the
#: contact's sinking (tests/verify/test_verify_testbed.py bounds both below 1 %).
ROLLING_REL_TOL = 0.01


def test_a_forward_run_becomes_a_measured_run(tmp_path, capsys):
    out, xml = tmp_path / "run.csv", tmp_path / "robot.xml"
    argv = [
        "testbed",
        "--robot",
        "nexus100",
        "--rates",
        "4",
        "4",
        "4",
        "4",
        "--rollers",
        "8",
        "--t-end",
        "1",
        "--dt",
        "0.01",
        "--out",
        str(out),
        "--mjcf",
        str(xml),
    ]
    assert main(argv) == 0, capsys.readouterr().err
    run = read_measured_csv(out)
    assert run.t.size == 101 and run.n_wheels == 4
    # The chassis moved forward by about R times the mean wheel angle.
    travelled = run.pose[-1, 0] - run.pose[0, 0]
    assert math.isclose(travelled, RADIUS * run.phi[-1].mean(), rel_tol=ROLLING_REL_TOL)
    side = read_sidecar(out)
    assert side["testbed"]["rollers"] == 8 and side["testbed"]["drive"] == "rate"
    assert side["source"] == "mujoco testbed (8 rollers)"
    import mujoco

    model = mujoco.MjModel.from_xml_path(str(xml))
    assert model.nu == 4  # one actuator per wheel
    # Without --force the outputs are kept.
    assert main(argv) == 2
    assert "exists already; give --force" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("extra", "expect"),
    [
        (["--rates", "1", "1", "1"], "--rates needs 4 expressions, one per wheel, got 3"),
        (
            ["--rates", "1", "1", "1", "1", "--torques", "0", "0", "0", "0"],
            "give either --rates or --torques",
        ),
        (["--rates", "1", "1", "1", "sin("], "--rates #4"),
        (["--rates", "1", "1", "1", "1", "--rollers", "0"], "--rollers must be a whole number"),
        (["--rates", "1", "1", "1", "1", "--mu", "-1"], "--mu must be > 0, got -1"),
        (["--rates", "1", "1", "1", "1", "--dt", "0.0005"], "testbed"),
        (["--robot", "kiwi", "--rates", "1", "1", "1"], "testbed"),
    ],
)
def test_bad_flags_exit_2_with_nothing_written(tmp_path, capsys, extra, expect):
    argv = [
        "testbed",
        "--robot",
        "nexus100",
        "--t-end",
        "0.1",
        "--dt",
        "0.01",
        "--out",
        str(tmp_path / "o.csv"),
    ]
    # A later --robot or --dt replaces the default one above.
    code = main([*argv, *extra])
    err = capsys.readouterr().err
    assert code == 2, err
    assert expect in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []
