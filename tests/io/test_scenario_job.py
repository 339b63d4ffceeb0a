"""A scenario file is the job of its analysis: ``mecanum run`` builds it, checks it, runs it.

Independent facts: the job classes' own fields (``dataclasses.fields``), the scenario's text,
the plain command line (its CSV, byte for byte), and a singular configuration raised with its
time ``t``.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from mecanum.cli import main
from mecanum.cli import run as run_command
from mecanum.errors import SingularConfigurationError
from mecanum.io.scenario import load_scenario, parse_scenario_toml
from mecanum.jobs import JOBS

EXAMPLES = Path(__file__).parents[2] / "examples"
SCENARIOS = sorted(p for p in EXAMPLES.glob("*.toml") if not p.name.startswith("sweep-"))

TRAILER = """\
schema_version = 1
[trailer]
rod_length_m = 0.3
half_track_m = 0.1
wheel_radius_m = 0.0645
wheel_type = "conventional"
joint = "free"
[analysis]
kind = "trailer"
known = [1, 1, 9, 5]
t_end_s = 2
dt_s = 0.5
[inputs]
wheel_rates_rad_s = ["t", "t", "t", "0"]
"""


@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_every_example_is_the_job_of_its_analysis(path):
    scenario = load_scenario(path)
    job = run_command.scenario_job(scenario)
    assert job.kind == scenario.analysis.kind
    assert job.problems() == []
    assert job.robot == scenario.robot and job.robot_source == scenario.robot_label
    for key, value in scenario.analysis.settings:
        if key != "stop_at_singular":
            assert getattr(job, run_command._ANALYSIS_FIELDS[key]) == value, key


def test_every_key_of_the_scenario_is_a_field_of_a_job():
    fields = {f.name for cls in JOBS.values() for f in dataclasses.fields(cls)}
    assert set(run_command._ANALYSIS_FIELDS.values()) <= fields
    assert {job_field for _, job_field in run_command._INPUT_FIELDS.values()} <= fields
    # and the scenario's words name each of them
    names = run_command.scenario_names()
    assert names["t_end"] == "[analysis] t_end_s"
    assert names["rates"] == "[inputs] wheel_rates_rad_s"
    assert names["robot"] == "[robot]"


def test_the_jobs_problems_come_together_in_the_scenarios_words(tmp_path, capsys):
    path = tmp_path / "t.toml"
    path.write_text(TRAILER, encoding="utf-8")
    code = main(["run", str(path), "--out", str(tmp_path / "o")])
    _, err = capsys.readouterr()
    assert code == 2
    lines = err.splitlines()
    assert lines[0] == (
        f"mecanum: error: {path}: [analysis] known: wheel 9 does not exist; robot 'thesis' "
        "has wheels 1..4 and the trailer wheels 5 (left) and 6 (right)"
    )
    assert f"mecanum: error: {path}: [analysis] known: wheel 1 is given 2 times" in lines
    assert not (tmp_path / "o").exists()


def test_the_equivalent_command_is_the_jobs_fields_as_flags(tmp_path, capsys):
    path = EXAMPLES / "2.6-trailer-scenario-2-figure-2.16.toml"
    scenario = load_scenario(path)
    job = run_command.scenario_job(scenario)
    argv = run_command.equivalent_command(scenario, job, tmp_path / "plain.csv")
    assert argv[:3] == ["mecanum", "trailer", "--robot"]
    assert argv[argv.index("--t-end") + 1] == repr(job.t_end)
    assert argv[argv.index("--known") + 1 : argv.index("--known") + 4] == ["1", "2", "3"]
    # another t_end, as a run stopped at a singular configuration has
    shorter = dataclasses.replace(job, t_end=1.25)
    again = run_command.equivalent_command(scenario, shorter, "x.csv")
    assert again[again.index("--t-end") + 1] == "1.25"
    # the plain command writes the scenario's CSV
    assert main([*argv[1:]]) == 0
    assert main(["run", str(path), "--out", str(tmp_path / "o")]) == 0
    capsys.readouterr()
    csv = tmp_path / "o" / scenario.outputs.csv
    assert (tmp_path / "plain.csv").read_bytes() == csv.read_bytes()


def test_an_inline_robot_has_no_equivalent_command():
    text = (EXAMPLES / "2.4-dynamics-off-centre.toml").read_text(encoding="utf-8")
    scenario = parse_scenario_toml(text, source="s.toml", base=EXAMPLES)
    assert scenario.robot_source is None
    job = run_command.scenario_job(scenario)
    assert job.robot_source == "s.toml [robot]"
    assert run_command.equivalent_command(scenario, job, "x.csv") is None


@dataclasses.dataclass(frozen=True)
class _SingularUntil:
    """A stand-in job that meets a singular configuration at t* unless it ends before."""

    t_star: float
    t_end: float
    t_start: float = 0.0
    kind: str = "trailer"

    def run(self, *, naming=None):
        if self.t_end >= self.t_star:
            raise SingularConfigurationError("the rates grow without bound", t=self.t_star)
        return _Result(self)


@dataclasses.dataclass(frozen=True)
class _Result:
    job: _SingularUntil
    warnings: tuple[str, ...] = ()


class _Scenario:
    source = "s.toml"

    def __init__(self, stop: bool):
        self.analysis = parse_scenario_toml(
            TRAILER.replace("known = [1, 1, 9, 5]", "known = [1, 2, 3, 5]").replace(
                "dt_s = 0.5", f"dt_s = 0.5\nstop_at_singular = {str(stop).lower()}"
            ),
            source="s.toml",
        ).analysis


def test_stop_at_singular_ends_the_rows_before_the_errors_time():
    done = run_command._run(_Scenario(stop=True), _SingularUntil(t_star=1.234567891234, t_end=2.0))
    t_star = 1.23456789  # as the message prints it: 9 significant digits
    assert done["singular"]["t_s"] == t_star
    assert done["job"].t_end == t_star - run_command.STOP_MARGIN_S
    assert done["result"].job is done["job"]
    with pytest.raises(SingularConfigurationError, match=r"^s\.toml: the rates grow") as info:
        run_command._run(_Scenario(stop=False), _SingularUntil(t_star=1.5, t_end=2.0))
    assert info.value.t == 1.5  # the structured fields survive the scenario's prefix
