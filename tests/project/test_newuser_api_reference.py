"""Issue 17, item 13: the Python API is easy to find — the top level, load_robot, docs/api.md."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import pytest

import mecanum

ROOT = Path(__file__).resolve().parents[2]


def _tool():
    path = ROOT / "tools" / "api_reference.py"
    spec = importlib.util.spec_from_file_location("api_reference", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_docs_api_md_is_current():
    tool = _tool()
    current = (ROOT / "docs" / "api.md").read_text(encoding="utf-8")
    assert current == tool.render(), "docs/api.md is stale: run python tools/api_reference.py"


def test_load_robot_takes_a_preset_or_a_file(tmp_path):
    from mecanum.io import robot_to_toml

    path = tmp_path / "mine.toml"
    path.write_text(robot_to_toml(mecanum.preset("kiwi")), encoding="utf-8")
    assert mecanum.load_robot(str(path)) == mecanum.preset("kiwi")
    assert mecanum.load_robot(path) == mecanum.preset("kiwi")
    assert mecanum.load_robot("thesis") == mecanum.preset("thesis")
    with pytest.raises(mecanum.ConfigError, match="neither a robot file nor a preset"):
        mecanum.load_robot(tmp_path / "missing.toml")


def test_every_top_level_name_resolves_and_star_import_works():
    for name in mecanum.__all__:
        assert getattr(mecanum, name) is not None, name
    namespace: dict = {}
    exec("from mecanum import *", namespace)
    assert {"simulate_forward", "allocate", "load_robot"} <= set(namespace)
    assert set(mecanum._LAZY) <= set(dir(mecanum))
    with pytest.raises(AttributeError, match="no attribute 'no_such_name'"):
        _ = mecanum.no_such_name


def test_the_lazy_names_are_the_library_s_own():
    from mecanum.allocation import allocate
    from mecanum.simulate import simulate_forward

    assert mecanum.allocate is allocate and mecanum.simulate_forward is simulate_forward


def test_importing_mecanum_loads_no_entry_point_module():
    code = (
        "import sys, json, mecanum; print(json.dumps(sorted(m for m in "
        "('mecanum.simulate', 'mecanum.allocation', 'mecanum.io', 'mecanum.articulated', "
        "'scipy.integrate') if m in sys.modules)))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert json.loads(out.stdout) == []


def test_preset_of_a_path_points_to_load_robot():
    with pytest.raises(mecanum.ConfigError, match=r"read by mecanum\.load_robot\(path\)"):
        mecanum.preset("my-robot.toml")
