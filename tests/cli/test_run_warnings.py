"""`mecanum run` warns as the commands do: unit slips in its robot file, a CSV that grows large."""

from __future__ import annotations

from pathlib import Path

from mecanum.cli import main
from mecanum.jobs import output

DATA = Path(__file__).parents[1] / "data"

SCENARIO = """schema_version = 1
name = "warnings"

[robot]
{robot}

[analysis]
kind = "inverse"
t_end_s = 2
dt_s = 0.5

[inputs]
x_m = "0.1*t"
y_m = "0"
psi_rad = "0"
"""


def _scenario(tmp_path, robot: str) -> Path:
    path = tmp_path / "s.toml"
    path.write_text(SCENARIO.format(robot=robot), encoding="utf-8")
    return path


def test_a_robot_file_with_a_radius_in_mm_is_named_with_its_key(tmp_path, capsys):
    scenario = _scenario(tmp_path, f'file = "{DATA / "robot_radius_in_mm.toml"}"')
    code = main(["run", str(scenario), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 0, err
    warnings = [line for line in err.splitlines() if line.startswith("mecanum: warning: ")]
    assert len(warnings) == 1, err
    assert "robot_radius_in_mm.toml" in warnings[0] and "radius_m" in warnings[0], warnings


def test_a_large_csv_is_announced_with_the_scenario_key(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(output, "WARN_CSV_BYTES", 100)  # five rows of ~60 bytes exceed it
    scenario = _scenario(tmp_path, 'preset = "thesis"')
    code = main(["run", str(scenario), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 0, err
    (line,) = [x for x in err.splitlines() if x.startswith("mecanum: warning: ")]
    assert str(scenario) in line and "the CSV is" in line and "[analysis] dt_s" in line, line
    assert (tmp_path / "o" / "warnings.csv").exists()  # a warning, not a refusal
