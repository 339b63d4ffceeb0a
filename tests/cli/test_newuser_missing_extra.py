"""Issue 17, item 10: a missing optional extra is exit 2 with the install line, everywhere."""

from __future__ import annotations

import sys

import pytest

from cli_support import assert_input_error
from mecanum.cli._parser import OPTIONAL_MODULES, missing_extra


@pytest.fixture
def no_video(monkeypatch):
    """imageio-ffmpeg as if not installed (an import of it raises ModuleNotFoundError)."""
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)


@pytest.fixture(scope="module")
def result_csv(tmp_path_factory):
    from mecanum.geometry import preset
    from mecanum.jobs import ForwardJob, write_result

    path = tmp_path_factory.mktemp("run") / "f.csv"
    write_result(
        ForwardJob(robot=preset("thesis"), rates=("0", "t", "t"), t_end=1.0, dt=0.5).run(), path
    )
    return path


def test_animate_mp4_without_the_video_extra_is_exit_2(no_video, capsys, tmp_path, result_csv):
    assert_input_error(
        capsys,
        tmp_path,
        "animate",
        str(result_csv),
        "--out",
        str(tmp_path / "a.mp4"),
        expect="pip install 'mecanum[video]'",
    )


def test_any_import_of_an_extra_is_an_input_error(capsys, monkeypatch, tmp_path):
    """The last line of defence: a handler that imports an extra nobody wrapped."""
    import mecanum.cli.kinematics as kinematics

    def handler(args):
        import casadi  # noqa: F401

    monkeypatch.setitem(sys.modules, "casadi", None)
    monkeypatch.setattr(kinematics, "run_layout", handler)
    err = assert_input_error(capsys, tmp_path, "layout", expect="pip install 'mecanum[bench]'")
    assert "internal error" not in err


def test_the_safety_net_maps_every_extra():
    import tomllib
    from pathlib import Path

    extras = tomllib.loads((Path(__file__).parents[2] / "pyproject.toml").read_text())["project"][
        "optional-dependencies"
    ]
    for module, (extra, _) in OPTIONAL_MODULES.items():
        assert extra in extras, module
        line = missing_extra(ModuleNotFoundError(f"No module named {module!r}", name=module))
        assert line.endswith(f"pip install 'mecanum[{extra}]'")
    assert missing_extra(ModuleNotFoundError("x", name="numpy")) is None
    assert missing_extra(ValueError("pip install x")) is None
