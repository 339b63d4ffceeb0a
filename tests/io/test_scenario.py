"""Scenario files (mecanum.io.scenario) and ``mecanum run`` (mecanum.cli.run).

What is checked: a scenario and the plain command it stands for write the same CSV, byte for
byte (one code path, not two); an inline robot is the robot of the same tables in a robot
file; files named by a scenario are relative to it; every kind of bad input is reported at
once, naming the file, the table and the key, with exit 2 and no file written; a failed
computation exits 1 with the time reached and writes nothing; outputs that exist are refused
without --force; the summary is a table (quiet details when piped) or one JSON object.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from cli_support import run
from mecanum.errors import ConfigError
from mecanum.io import load_robot, read_timeseries_csv
from mecanum.io.scenario import load_scenario, parse_scenario_toml

DATA = Path(__file__).parents[1] / "data"

FIG24 = """\
schema_version = 1
name = "fig24"
[robot]
preset = "thesis"
[analysis]
kind = "forward"
known = [1, 2, 3]
t_end_s = 10
dt_s = 0.5
[inputs]
wheel_rates_rad_s = ["0", "t", "t"]
"""


def write(tmp_path: Path, text: str, name: str = "scenario.toml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def problems(text: str, tmp_path: Path | None = None) -> list[str]:
    """The lines of the ConfigError that parsing ``text`` raises."""
    base = tmp_path if tmp_path is not None else "."
    with pytest.raises(ConfigError) as info:
        parse_scenario_toml(text, source="s.toml", base=base)
    return list(info.value.problems)


def assert_run_error(capsys, tmp_path, scenario: Path, *, code: int, expect: str) -> list[str]:
    """``mecanum run`` exits ``code`` with ``mecanum: error:`` lines, one with ``expect``."""
    before = set(tmp_path.rglob("*"))
    got, out, err = run(capsys, "run", str(scenario), "--out", str(tmp_path / "out"))
    assert got == code, err
    assert out == ""
    lines = err.splitlines()
    assert lines and all(line.startswith("mecanum: error: ") for line in lines), err
    assert any(expect in line for line in lines), err
    assert "Traceback" not in err and "mecanum-run-" not in err  # no staging path leaks
    assert set(tmp_path.rglob("*")) == before  # nothing written, not even the directory
    return lines


# -- one code path ----------------------------------------------------------------------------


def test_run_writes_the_same_csv_as_the_plain_command(tmp_path, capsys):
    scenario = write(tmp_path, FIG24)
    assert run(capsys, "run", str(scenario), "--out", str(tmp_path / "out"))[0] == 0
    plain = tmp_path / "plain.csv"
    argv = ["forward", "--robot", "thesis", "--known", "1", "2", "3", "--t-end", "10", "--dt"]
    assert run(capsys, *argv, "0.5", "--rates", "0", "t", "t", "--out", str(plain))[0] == 0
    assert (tmp_path / "out" / "fig24.csv").read_bytes() == plain.read_bytes()
    side = json.loads((tmp_path / "out" / "fig24.csv.json").read_text("utf-8"))
    plain_side = json.loads((tmp_path / "plain.csv.json").read_text("utf-8"))
    for key in ("subcommand", "robot", "rates", "known_wheels", "solver", "columns", "rows"):
        assert side[key] == plain_side[key], key
    record = side["scenario_file"]
    assert record["text"] == FIG24 and record["analysis"] == "forward"
    assert side["command"] == ["mecanum", "run", str(scenario), "--out", str(tmp_path / "out")]
    # The equivalent command, run as written, gives the same file again.
    again = record["equivalent_command"]
    again[again.index("--out") + 1] = str(tmp_path / "again.csv")
    assert run(capsys, *again[1:])[0] == 0
    assert (tmp_path / "again.csv").read_bytes() == plain.read_bytes()


def test_an_inline_robot_is_the_robot_of_the_same_tables_in_a_file(tmp_path):
    text = (DATA / "asymmetric_robot.toml").read_text("utf-8")
    tables = text.replace("[[wheels]]", "[[robot.wheels]]").replace("[body]", "[robot.body]")
    tables = tables.replace("[wheels.motor]", "[robot.wheels.motor]").replace(
        "[motor]", "[robot.motor]"
    )
    head, sep, rest = tables.partition("[robot.")
    # The top-level keys of the robot file go under [robot] too.
    inline = "[robot]\n" + head.replace("schema_version = 1", "") + sep + rest
    scenario = (
        "schema_version = 1\n"
        + inline
        + (
            '\n[analysis]\nkind = "inverse"\nt_end_s = 1\ndt_s = 0.5\n'
            '[inputs]\nx_m = "0.1*t"\ny_m = "0"\n'
        )
    )
    spec = parse_scenario_toml(scenario, source="s.toml")
    assert spec.robot == load_robot(DATA / "asymmetric_robot.toml")
    assert spec.robot_source is None and spec.robot_label == "s.toml [robot]"


def test_robot_and_trailer_files_are_relative_to_the_scenario(tmp_path, capsys):
    sub = tmp_path / "project"
    (sub / "parts").mkdir(parents=True)
    (sub / "parts" / "r.toml").write_bytes((DATA / "kiwi_robot.toml").read_bytes())
    (sub / "parts" / "t.toml").write_bytes((DATA / "trailer_conventional_fixed.toml").read_bytes())
    text = (
        'schema_version = 1\n[robot]\nfile = "parts/r.toml"\n[trailer]\nfile = "parts/t.toml"\n'
        '[analysis]\nkind = "trailer"\nknown = [1, 2, 3]\ntheta0_rad = 0.5\nt_end_s = 2\n'
        'dt_s = 0.5\n[inputs]\nwheel_rates_rad_s = ["1", "1", "-2"]\n'
    )
    spec = load_scenario(write(sub, text))
    assert spec.robot == load_robot(DATA / "kiwi_robot.toml")
    assert spec.trailer_source == str(sub / "parts" / "t.toml")
    code, _, err = run(capsys, "run", str(sub / "scenario.toml"), "--out", str(tmp_path / "o"))
    assert code == 0, err
    side = json.loads((tmp_path / "o" / "scenario.csv.json").read_text("utf-8"))
    assert side["robot_source"] == str(sub / "parts" / "r.toml")
    assert side["scenario"] == 2  # the trailer file's scenario (conventional, fixed)


# -- the file's errors --------------------------------------------------------------------------


def test_the_issue_example_message():
    found = problems(FIG24.replace("t_end_s = 10", "t_end_s = -1"))
    assert found == ["s.toml: [analysis] t_end_s must be > t_start_s (0), got -1"]


def test_every_problem_is_reported_at_once_with_file_table_and_key():
    text = """\
schema_version = 1
colour = "red"
[robot]
preset = "thesis2"
[analysis]
kind = "forward"
t_end = 10
dt_s = 0
method = "rk5"
[inputs]
wheel_rates_rad_s = ["0", "t^2", "__import__('os')"]
[outputs]
figures = ["run", "torques"]
csv = "../up.csv"
"""
    found = problems(text)
    expected = [
        "s.toml: unknown top-level key 'colour'",
        "s.toml: [analysis] unknown key 't_end' (did you mean 't_end_s'?",
        "s.toml: [analysis] method must be one of adaptive, rk4, got 'rk5' (a string)",
        "s.toml: [analysis] t_end_s is missing (the end time [s])",
        "s.toml: [analysis] dt_s must be > 0, got 0",
        "s.toml: [robot] preset 'thesis2' is not a preset (presets: thesis",
        "s.toml: [inputs] wheel_rates_rad_s[2]: operator '^' is not allowed",
        "s.toml: [inputs] wheel_rates_rad_s[3]:",
        "s.toml: [outputs] csv must be a file name ending in .csv, without a directory",
        "s.toml: [outputs] figures: 'torques' is not a figure of analysis 'forward'",
    ]
    assert len(found) == len(expected), "\n".join(found)
    for line, start in zip(found, expected, strict=True):
        assert line.startswith(start), (line, start)


@pytest.mark.parametrize(
    ("change", "expect"),
    [
        (('kind = "forward"', 'kind = "fly"'), "[analysis] kind must be one of forward,"),
        (('kind = "forward"\n', ""), "[analysis] kind is missing (one of forward,"),
        (("schema_version = 1", "schema_version = 2"), "schema_version must be 1, got 2"),
        (("dt_s = 0.5", 'dt_s = 0.5\nmethod = "rk4"'), 'method = "rk4" needs step_s'),
        (("dt_s = 0.5", "dt_s = 0.5\nstep_s = 0.1"), 'step_s is for method = "rk4" only'),
        (("dt_s = 0.5", "dt_s = 0.5\nknwn = [1]"), "unknown key 'knwn' (did you mean 'known'?"),
        (("known = [1, 2, 3]", "known = [1, 2.5]"), "known must be a non-empty array of wheel"),
        (("dt_s = 0.5", "dt_s = true"), "[analysis] dt_s must be a number, got true (a boolean)"),
        (('["0", "t", "t"]', '"t"'), "wheel_rates_rad_s must be a non-empty array"),
        (("[inputs]\n", "[inputs]\npsi_rad = 0\n"), "[inputs] unknown key 'psi_rad' (known:"),
        (('preset = "thesis"', 'preset = "thesis"\nfile = "r.toml"'), "give one of preset"),
        (("[robot]", '[trailer]\nfile = "t.toml"\n[robot]'), "[trailer] is given but analysis"),
        (("t_end_s = 10", "t_end_s = 10 ="), "line 8: TOML syntax error"),
    ],
)
def test_one_problem_one_line(change, expect):
    old, new = change
    assert old in FIG24
    found = problems(FIG24.replace(old, new, 1))
    assert len(found) == 1 and expect in found[0], found
    assert found[0].startswith("s.toml: ")


def test_a_trailer_analysis_needs_a_trailer_and_names_its_keys():
    text = FIG24.replace('"forward"', '"trailer"')
    assert problems(text) == [
        "s.toml: [trailer] is missing: analysis 'trailer' needs a trailer (file = \"...\", or "
        "the keys of a trailer file's [trailer] table: rod_length_m, half_track_m, ...)"
    ]
    inline = text + "[trailer]\nrod_length_m = -0.3\nhalf_track_m = 0.1\nwheel_radius_m = 0.06\n"
    found = problems(inline + 'wheel_type = "conventional"\njoint = "free"\n')
    assert len(found) == 1 and found[0].startswith("s.toml: [trailer] rod_length_m must be > 0")


def test_an_inline_robot_is_checked_like_a_robot_file():
    text = FIG24.replace(
        'preset = "thesis"',
        'name = "tri"\n[[robot.wheels]]\nname = "a"\nx_m = 0.1\ny_m = 0\nradius = 0.05\n'
        "roller_angle_deg = 90",
    )
    found = problems(text)
    assert any(
        p.startswith(
            "s.toml: [robot]: wheels[1] (a): unknown key 'radius' (did you mean 'radius_m'"
        )
        for p in found
    ), found
    assert any("a robot needs at least 3 wheels" in p for p in found) or any(
        "radius_m is missing" in p for p in found
    ), found


def test_a_missing_file_is_named(tmp_path):
    found = problems(FIG24.replace('preset = "thesis"', 'file = "robots/none.toml"'), tmp_path)
    assert found == [
        f"s.toml: [robot] file 'robots/none.toml': no such robot file "
        f"({tmp_path / 'robots' / 'none.toml'}; relative to the scenario file's directory)"
    ]
    with pytest.raises(ConfigError, match=r"no-such\.toml: no such scenario file"):
        load_scenario(tmp_path / "no-such.toml")


# -- mecanum run: inputs, failures, outputs --------------------------------------------------------


def test_a_bad_scenario_exits_2_naming_the_key(tmp_path, capsys):
    path = write(tmp_path, FIG24.replace("dt_s = 0.5", "dt_s = -0.5"))
    assert_run_error(capsys, tmp_path, path, code=2, expect=f"{path}: [analysis] dt_s must be > 0")


def test_the_commands_own_checks_speak_in_the_scenarios_keys(tmp_path, capsys):
    # A repeated known wheel is caught by the forward command; the message names the key.
    path = write(tmp_path, FIG24.replace("known = [1, 2, 3]", "known = [1, 1, 2]"))
    lines = assert_run_error(capsys, tmp_path, path, code=2, expect="wheel 1 is given 2 times")
    assert lines[0] == f"mecanum: error: {path}: [analysis] known: wheel 1 is given 2 times"
    # An inline robot without [body] cannot be simulated: named by the library, no temp path.
    text = (
        'schema_version = 1\n[robot]\nname = "flat"\n'
        + "".join(
            f'[[robot.wheels]]\nname = "w{i}"\nx_m = {x}\ny_m = {y}\nradius_m = 0.05\n'
            f"roller_angle_deg = {d}\n"
            for i, (x, y, d) in enumerate(
                [(0.1, 0.1, 45), (0.1, -0.1, -45), (-0.1, 0.1, -45), (-0.1, -0.1, 45)], 1
            )
        )
        + '[analysis]\nkind = "simulate"\nt_end_s = 1\ndt_s = 0.5\n'
        + "[inputs]\ntorques_Nm = [1, 1, 1, 1]\n"
    )
    assert_run_error(capsys, tmp_path, write(tmp_path, text, "flat.toml"), code=2, expect="[body]")


def test_a_failed_computation_exits_1_and_writes_nothing(tmp_path, capsys):
    # ERRATA TR3 without stop_at_singular: the run meets the singular configuration at t*.
    text = Path(__file__).parents[2] / "examples" / "2.6-trailer-scenario-1-singular.toml"
    scenario = text.read_text("utf-8").replace("stop_at_singular = true", "")
    path = write(tmp_path, scenario)
    lines = assert_run_error(capsys, tmp_path, path, code=1, expect="t = 9.784139")
    assert lines[0].startswith(f"mecanum: error: {path}: t = 9.784139")


def test_existing_outputs_are_refused_without_force(tmp_path, capsys):
    path = write(tmp_path, FIG24)
    out = tmp_path / "out"
    assert run(capsys, "run", str(path), "--out", str(out))[0] == 0
    first = (out / "fig24.csv").read_bytes()
    code, _, err = run(capsys, "run", str(path), "--out", str(out))
    assert code == 2 and "exists already; give --force" in err
    assert run(capsys, "run", str(path), "--out", str(out), "--force")[0] == 0
    assert (out / "fig24.csv").read_bytes() == first
    code, _, err = run(capsys, "run", str(path), "--out", str(tmp_path / "no" / "dir"))
    assert code == 2 and "does not exist" in err


@pytest.mark.slow
def test_summary_table_when_piped_and_json_for_scripts(tmp_path, capsys):
    path = write(tmp_path, FIG24 + '[outputs]\nfigures = ["path"]\nreport = true\n')
    code, out, err = run(capsys, "run", str(path), "--out", str(tmp_path / "o"))
    assert code == 0 and err == ""
    lines = out.splitlines()
    assert lines[0] == f"fig24 ({path})"
    assert not any(line.startswith("wrote ") for line in lines)  # stdout is not a TTY here
    table = dict(line.split(None, 1) if "  " not in line.strip() else
                 line.strip().split("  ", 1) for line in lines[1:])  # fmt: skip
    assert table["analysis"].strip() == "forward"
    assert "x = 0.25 m, y = 0.25 m" in table["final pose"]
    code, out, err = run(
        capsys, "run", str(path), "--out", str(tmp_path / "o"), "--force", "--json"
    )
    data = json.loads(out)  # one JSON object, nothing else on stdout
    # x = R t²/4 = 0.25 m (thesis Fig 2.4) to the adaptive integrator's 1e-9 (DESIGN §5)
    assert data["summary"]["final_pose"]["x_m"] == pytest.approx(0.25, rel=1e-9)
    assert data["summary"]["rows"] == 21
    assert sorted(Path(f).name for f in data["files"]) == [
        "fig24-path.png", "fig24.csv", "fig24.csv.json", "report.html",
    ]  # fmt: skip
    for f in data["files"]:
        assert Path(f).is_file()
    page = (tmp_path / "o" / "report.html").read_text("utf-8")
    # The page of `mecanum report` for the run's CSV: offline, no external resource.
    assert "<title>mecanum run: fig24</title>" in page and "fig24.csv" in page
    assert re.search(r"<(script|img|link)[^>]*(src|href)=[\"']?(https?:)?//", page) is None
    cols = read_timeseries_csv(tmp_path / "o" / "fig24.csv")
    assert cols["t_s"][-1] == 10.0


def test_what_the_run_needs_of_the_robot_is_checked_when_the_file_is_read():
    text = FIG24.replace('"forward"', '"trailer"').replace("known = [1, 2, 3]\n", "")
    text += '[trailer]\nfile = "none.toml"\n[outputs]\nfigures = ["paths"]\n'
    found = problems(text)
    assert any(p.startswith("s.toml: [analysis] known is missing") for p in found), found
    kiwi = FIG24.replace('preset = "thesis"', 'preset = "kiwi"').replace('"forward"', '"simulate"')
    kiwi = kiwi.replace("known = [1, 2, 3]\n", "").replace("wheel_rates_rad_s", "torques_Nm")
    found = problems(kiwi + '[outputs]\nfigures = ["voltages"]\n')
    assert found == [
        "s.toml: [outputs] figures: voltages need a motor on every wheel, but robot 'kiwi' has "
        "none for wheel(s) 1, 2, 3 (add [motor])"
    ]


def test_on_a_terminal_the_commands_own_line_comes_first(tmp_path, capsys, monkeypatch):
    import sys

    path = write(tmp_path, FIG24)
    monkeypatch.setattr(sys.stdout, "isatty", lambda: True)
    code, out, _ = run(capsys, "run", str(path), "--out", str(tmp_path / "o"))
    assert code == 0
    lines = out.splitlines()
    # The forward command's own summary, with the final path (not the staging directory).
    assert lines[0].startswith(f"wrote {tmp_path / 'o' / 'fig24.csv'} (21 rows, 15 columns)")
    assert lines[1] == f"fig24 ({path})"


def test_one_rate_per_known_wheel():
    found = problems(FIG24.replace("known = [1, 2, 3]", "known = [1, 2, 4, 3]"))
    assert found == [
        "s.toml: [inputs] wheel_rates_rad_s gives 3 expression(s) but [analysis] known names "
        "4 wheel(s); give one rate per known wheel"
    ]
