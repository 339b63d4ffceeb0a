"""``mecanum export`` and ``mecanum import``: outputs, round trip through files, bad inputs."""

from __future__ import annotations

import numpy as np
import pytest

from cli_support import assert_input_error, run
from mecanum.geometry import preset
from mecanum.io.robot_file import load_robot
from mecanum.kinematics import KinematicModel


def test_export_to_stdout_and_to_a_file(capsys, tmp_path):
    code, out, err = run(capsys, "export", "--to", "wpilib", "--robot", "competition")
    assert code == 0 and err == ""
    assert "KINEMATICS = MecanumDriveKinematics(" in out
    path = tmp_path / "Constants.java"
    code, out, err = run(capsys, "export", "--to", "wpilib", "--lang", "java", "--robot",
                         "competition", "--out", str(path))  # fmt: skip
    assert code == 0 and out.startswith(f"wrote {path}: robot 'competition' exported for "
                                        "wpilib (java)")  # fmt: skip
    assert "public final class MecanumConstants" in path.read_text()


def test_urdf_export_then_import_gives_the_robot_back(capsys, tmp_path):
    urdf, toml = tmp_path / "c.urdf", tmp_path / "c.toml"
    assert run(capsys, "export", "--to", "urdf", "--robot", "competition", "--out",
               str(urdf))[0] == 0  # fmt: skip
    code, out, err = run(capsys, "import", "--from", "urdf", str(urdf), "--out", str(toml),
                         "--motor", "neo", "--gear-ratio", "12")  # fmt: skip
    assert code == 0 and err == "", err
    assert "4 wheels from joints front_left, front_right, rear_left, rear_right" in out
    back, robot = load_robot(str(toml)), preset("competition")
    assert back.motor == robot.motor and back.body == robot.body
    twists = np.random.default_rng(1).normal(size=(50, 3))
    np.testing.assert_allclose(
        KinematicModel(back).inverse(twists),
        KinematicModel(robot).inverse(twists),
        rtol=1e-12,
        atol=1e-12,
    )


def test_import_warns_without_inertials(capsys, tmp_path):
    urdf, toml = tmp_path / "k.urdf", tmp_path / "k.toml"
    run(capsys, "export", "--to", "urdf", "--robot", "kiwi", "--out", str(urdf))
    code, _, err = run(capsys, "import", "--from", "urdf", str(urdf), "--out", str(toml))
    assert code == 0
    assert err.startswith("mecanum: warning: ") and "no inertials" in err
    assert load_robot(str(toml)).body is None


def test_roadrunner_and_ros2_exports(capsys):
    code, out, _ = run(capsys, "export", "--to", "roadrunner", "--robot", "competition",
                       "--counts-per-rev", "42", "--units", "m")  # fmt: skip
    assert code == 0 and "public double inPerTick = " in out and "Lengths in m" in out
    code, out, _ = run(capsys, "export", "--to", "ros2-mecanum", "--robot", "competition",
                       "--base-frame", "0.1", "0", "0")  # fmt: skip
    assert code == 0 and "base_frame_offset: {x: 0.1, y: 0.0, theta: 0.0}" in out
    code, out, _ = run(capsys, "export", "--to", "ros2-omni", "--robot", "kiwi")
    assert code == 0 and "invert the" in out


@pytest.mark.parametrize(
    ("argv", "expect", "lines"),
    [
        (("export", "--to", "wpilib", "--robot", "kiwi"),
         "--to wpilib: WPILib takes four Mecanum wheels; robot 'kiwi' has 3", 1),
        (("export", "--to", "roadrunner", "--robot", "competition"),
         "--to roadrunner needs --counts-per-rev N", 1),
        (("export", "--to", "roadrunner", "--robot", "competition", "--counts-per-rev", "0"),
         "--counts-per-rev must be > 0, got 0", 1),
        (("export", "--to", "urdf", "--robot", "thesis", "--lang", "java"),
         "--lang applies to --to wpilib only", 1),
        (("export", "--to", "ros2-mecanum", "--robot", "thesis", "--base-frame", "1", "2"),
         "--base-frame takes 3 values X Y THETA, got 2", 1),
        (("export", "--to", "ros2-omni", "--robot", "thesis"),
         "takes omni wheels (roller angle ±90°), got 45°", 5),
        (("import", "--from", "urdf", "missing.urdf", "--out", "{tmp}/r.toml"),
         "--from urdf missing.urdf: no such file", 1),
        (("import", "--from", "sdf", "{urdf}", "--out", "{tmp}/r.toml"),
         "--from must be one of wpilib, roadrunner, ros2-mecanum, ros2-omni, urdf, got sdf", 1),
        (("import", "--from", "urdf", "{urdf}", "--out", "{tmp}/r.toml", "--motor", "neo2"),
         "--motor: unknown motor preset 'neo2' (did you mean 'neo'?)", 1),
        (("import", "--from", "urdf", "{bare}", "--out", "{tmp}/r.toml"),
         "no wheel joints (continuous or revolute joints with a horizontal axis)", 1),
    ],
)  # fmt: skip
def test_bad_inputs(capsys, tmp_path, argv, expect, lines):
    inputs = tmp_path / "in"
    inputs.mkdir()
    urdf = inputs / "c.urdf"
    urdf.write_text(open_urdf())
    bare = inputs / "bare.urdf"
    bare.write_text('<?xml version="1.0"?><robot name="bare"><link name="base_link"/></robot>')
    argv = [a.format(tmp=tmp_path, urdf=urdf, bare=bare) for a in argv]
    assert_input_error(capsys, tmp_path, *argv, expect=expect, lines=lines)


def open_urdf() -> str:
    from mecanum.convert import to_urdf

    return to_urdf(preset("thesis"))


def test_export_refuses_to_replace_a_file(capsys, tmp_path):
    path = tmp_path / "c.urdf"
    path.write_text("keep")
    code, _, err = run(capsys, "export", "--to", "urdf", "--out", str(path))
    assert code == 2 and "exists" in err and path.read_text() == "keep"
    assert run(capsys, "export", "--to", "urdf", "--out", str(path), "--force")[0] == 0


@pytest.mark.parametrize(
    ("export", "import_"),
    [
        (("--to", "wpilib"), ("--from", "wpilib")),
        (("--to", "wpilib", "--lang", "java"), ("--from", "wpilib")),
        (("--to", "roadrunner", "--counts-per-rev", "42"),
         ("--from", "roadrunner", "--counts-per-rev", "42", "--gear-ratio", "12")),
        (("--to", "ros2-mecanum"), ("--from", "ros2-mecanum")),
    ],
)  # fmt: skip
def test_exported_parameters_import_back(capsys, tmp_path, export, import_):
    """export → import through files: the same wheel rates (kinematics; no masses)."""
    params, toml = tmp_path / "params.txt", tmp_path / "back.toml"
    assert run(capsys, "export", *export, "--robot", "competition", "--out", str(params))[0] == 0
    fmt, *rest = import_[1:]
    code, _, err = run(capsys, "import", "--from", fmt, str(params), *rest, "--out", str(toml))
    assert code == 0, err
    back, robot = load_robot(str(toml)), preset("competition")
    twists = np.random.default_rng(2).normal(size=(50, 3))
    np.testing.assert_allclose(
        KinematicModel(back).inverse(twists),
        KinematicModel(robot).inverse(twists),
        rtol=1e-12,
        atol=1e-12,
    )


def test_import_options_of_other_formats_are_refused(capsys, tmp_path):
    params = tmp_path / "in" / "p.yaml"
    params.parent.mkdir()
    params.write_text("x: 1\n")
    assert_input_error(capsys, tmp_path, "import", "--from", "ros2-omni", str(params), "--out",
                       str(tmp_path / "r.toml"), "--roller-angles", "45",
                       expect="--roller-angles applies to --from urdf only")  # fmt: skip
    assert_input_error(capsys, tmp_path, "import", "--from", "ros2-omni", str(params), "--out",
                       str(tmp_path / "r.toml"),
                       expect="no 'x: ros__parameters:' table")  # fmt: skip
