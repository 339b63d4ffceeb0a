"""``mecanum report`` and the interactive parts of a report, without a browser.

Independent facts: the CSV's own text (the embedded animation data must read back to
exactly the values ``read_timeseries_csv`` parses from the file), the closed-form normal
loads of a symmetric robot (N_i = m g / 4, so the slip highlight is |λ| > μ m g / 4), the
motor's rated voltage from its datasheet, and the HTML parser's view of the page (a robot
named ``</script>`` must not create or end any element). The browser checks are in
``tests/report/test_report_browser.py``.
"""

from __future__ import annotations

import base64
import dataclasses
import gzip
import json
import math
import re
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest

from cli_support import run as _run
from mecanum.animation import DEFAULT_MAX_FRAMES, scene_from_columns
from mecanum.cli import main
from mecanum.dynamics.traction import STANDARD_GRAVITY
from mecanum.geometry import BodySpec, preset
from mecanum.io.results import read_timeseries_csv, robot_to_dict, write_timeseries_csv
from mecanum.report import interactive
from mecanum.report.html import Report, ReportFigure
from mecanum.report.interactive import (
    PLOT_DIGITS,
    InteractiveFigure,
    PlotSpec,
    panels_from_columns,
    script_json,
)
from mecanum.report.results import build_results_report

_PNG = (
    b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\x00\x00\x00\x01\x00\x00\x00\x01\x08\x06\x00\x00"
    b"\x00\x1f\x15\xc4\x89\x00\x00\x00\rIDATx\x9cc\xf8\x0f\x00\x00\x01\x01\x00\x05\x18\xd8N"
    b"\x00\x00\x00\x00IEND\xaeB`\x82"
)


class _Scripts(HTMLParser):
    """The page as the browser's tokenizer sees it: script elements and their text."""

    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.scripts: list[tuple[dict[str, str], str]] = []
        self.tags: list[tuple[str, dict[str, str]]] = []
        self._attrs: dict[str, str] | None = None
        self._text = ""

    def handle_starttag(self, tag, attrs):
        a = {k: v or "" for k, v in attrs}
        self.tags.append((tag, a))
        if tag == "script":
            self._attrs, self._text = a, ""

    def handle_endtag(self, tag):
        if tag == "script" and self._attrs is not None:
            self.scripts.append((self._attrs, self._text))
            self._attrs = None

    def handle_data(self, data):
        if self._attrs is not None:
            self._text += data


def _parse(path: Path) -> _Scripts:
    p = _Scripts()
    p.feed(path.read_text(encoding="utf-8"))
    p.close()
    return p


def _json_scripts(page: _Scripts) -> dict[str, dict]:
    return {
        a["id"]: json.loads(text) for a, text in page.scripts if a.get("type") == "application/json"
    }


def _scenes(page: _Scripts) -> list[dict]:
    return [v for k, v in _json_scripts(page).items() if "--anim" in k]


@pytest.fixture(scope="module")
def simulated(tmp_path_factory) -> Path:
    """A dynamic run of the thesis robot through the CLI: 401 rows, torques, voltages."""
    d = tmp_path_factory.mktemp("sim")
    out = d / "sim.csv"
    code = main(
        [
            "simulate",
            "--voltages",
            "6",
            "5",
            "6",
            "-5",
            "--t-end",
            "2",
            "--dt",
            "0.005",
            "--out",
            str(out),
        ]
    )
    assert code == 0
    return out


# -- the embedded data ---------------------------------------------------------------------


def test_embedded_animation_data_are_the_csv_values_exactly(simulated, tmp_path):
    report = build_results_report([simulated], tmp_path / "r.html")
    scenes = _scenes(_parse(report))
    assert len(scenes) == 1
    scene = scenes[0]
    csv = read_timeseries_csv(simulated)
    rows = np.array(scene["rows"])
    n = csv["t_s"].size
    assert n == 401 and rows[0] == 0 and rows[-1] == n - 1
    assert rows.size <= DEFAULT_MAX_FRAMES and np.all(np.diff(rows) > 0)
    assert {"t_s", "x_m", "y_m", "psi_rad", "phidot1_rad_s", "U4_V"} <= set(scene["columns"])
    for name, values in scene["columns"].items():
        # Exact: the page shows the CSV's own numbers at its frames, not a re-rounding.
        np.testing.assert_array_equal(np.array(values, dtype=float), csv[name][rows], name)
    assert scene["name"] == "thesis" and len(scene["wheels"]) == 4


def test_plotted_values_are_the_csv_values_to_plot_digits(simulated, tmp_path):
    report = build_results_report([simulated], tmp_path / "r.html")
    data = _json_scripts(_parse(report))
    plots = [v for k, v in data.items() if "--plot" in k]
    assert plots
    csv = read_timeseries_csv(simulated)
    # 401 rows <= PLOT_MAX_POINTS: every row is plotted.
    for spec in plots:
        assert spec["rows"] == spec["shown_rows"] == 401
        for name, values in spec["data"].items():
            expect = [float(f"{v:.{PLOT_DIGITS}g}") for v in csv[name]]
            assert values == expect, name
    plotted = {t["ycol"] for spec in plots for t in spec["traces"]}
    assert set(csv) - {"t_s"} <= plotted  # every column is drawn somewhere


def test_decimated_plots_keep_first_and_last_row():
    t = np.linspace(0.0, 1.0, 5001)
    fig = InteractiveFigure("x", (PlotSpec("x", "t_s", ("x_m",)),), {"t_s": t, "x_m": t**2})
    spec, data = fig.spec()
    shown = json.loads(data["t_s"])
    assert spec["shown_rows"] == len(shown) <= interactive.PLOT_MAX_POINTS
    assert shown[0] == 0.0 and shown[-1] == 1.0
    assert "Lines show" in fig.render("p")


def test_script_json_cannot_end_its_element_and_reads_back():
    nasty = {"name": "</script><script>alert(1)</script>", "s": "<!-- & -->", "x": [1.5, math.nan]}
    text = script_json(nasty)
    assert "<" not in text and ">" not in text and "&" not in text
    assert json.loads(text) == {**nasty, "x": [1.5, None]}


def test_a_robot_named_script_cannot_break_out(simulated, tmp_path):
    robot = dataclasses.replace(preset("thesis"), name="</script><script>alert(1)</script>")
    csv = read_timeseries_csv(simulated)
    src = tmp_path / "evil.csv"
    write_timeseries_csv(src, csv, {"command": ["x", "</script>"], "robot": robot_to_dict(robot)})
    report = build_results_report([src], tmp_path / "r.html", title="<b>title</b>")
    page = _parse(report)
    # No script element runs that name: every script is ours (inline code or JSON data).
    assert not any(
        "alert(1)" in text for a, text in page.scripts if a.get("type") != "application/json"
    )
    assert all(tag != "b" for tag, _ in page.tags)
    scene = _scenes(page)[0]
    assert scene["name"] == robot.name  # and the data still read back to the name itself


# -- highlights: slip and motor limits -------------------------------------------------------


def _symmetric(mu: float):
    robot = preset("thesis")
    return dataclasses.replace(
        robot, friction_coefficient=mu, body=BodySpec(mass=1.0, inertia=0.01)
    )


def test_slip_highlight_is_lambda_above_mu_n_of_the_closed_form_loads():
    mu = 0.5
    robot = _symmetric(mu)
    m = robot.body.mass + sum(w.mass for w in robot.wheels)
    limit = mu * m * STANDARD_GRAVITY / 4  # symmetric robot: a quarter of the weight each
    t = np.arange(6, dtype=float)
    cols = {"t_s": t, "x_m": 0 * t, "y_m": 0 * t, "psi_rad": 0 * t}
    lam = np.zeros((6, 4))
    lam[2, 0] = 1.001 * limit
    lam[3, 2] = -1.001 * limit
    lam[4, 1] = 0.999 * limit
    for i in range(4):
        cols[f"lambda{i + 1}_N"] = lam[:, i]
    scene = scene_from_columns(cols, robot)
    expect = np.zeros((6, 4), dtype=bool)
    expect[2, 0] = expect[3, 2] = True
    np.testing.assert_array_equal(scene.slipping, expect)
    assert scene.limits["normal_loads_N"] == pytest.approx([m * STANDARD_GRAVITY / 4] * 4)


def test_voltage_highlight_is_the_rated_voltage_and_current_the_continuous_current():
    robot = preset("thesis")  # Maxon DCX 16 S: U_n = 6 V, M_n = 4.04 mN·m, k_t = k_e
    motor = robot.motor
    i_n = 4.04e-3 / motor.torque_constant
    t = np.arange(4, dtype=float)
    cols = {"t_s": t, "x_m": 0 * t, "y_m": 0 * t, "psi_rad": 0 * t}
    u = np.array([[6.0, 5.99, -6.0, 0.0], [0, 0, 0, 0], [6.5, 0, 0, 0], [0, 0, 0, -6.0]])
    cur = np.zeros((4, 4))
    cur[1, 3] = 1.01 * i_n
    cur[2, 2] = 0.99 * i_n
    for i in range(4):
        cols[f"U{i + 1}_V"], cols[f"I{i + 1}_A"] = u[:, i], cur[:, i]
    scene = scene_from_columns(cols, robot)
    np.testing.assert_array_equal(scene.at_voltage_limit, np.abs(u) >= 6.0)
    expect = np.zeros((4, 4), dtype=bool)
    expect[1, 3] = True
    np.testing.assert_array_equal(scene.over_current, expect)
    assert scene.slipping is None  # no traction columns: nothing to say about slip
    assert scene.notes == ("wheel-rate arrows: the result has no phidot{i}_rad_s columns",)


def test_traction_without_friction_says_why_there_is_no_slip_highlight():
    t = np.arange(3, dtype=float)
    cols = {"t_s": t, "x_m": t, "y_m": t, "psi_rad": t, **{f"lambda{i}_N": t for i in range(1, 5)}}
    scene = scene_from_columns(cols, preset("thesis"))
    assert scene.slipping is None and any("friction_coefficient" in n for n in scene.notes)


# -- the panels of whatever columns a result has ---------------------------------------------


def test_panels_group_the_contract_columns():
    t = np.zeros(3)
    names = ["t_s", "x_m", "y_m", "psi_rad", "xdot_m_s", "ydot_m_s", "psidot_rad_s",
             "phidot1_rad_s", "phidot2_rad_s", "M1_Nm", "U1_V", "I1_A", "lambda1_N",
             "beta_rad", "theta_rad", "xT_m", "yT_m", "kinetic_energy_J", "si_x_m", "si_y_m",
             "beta_minus_psi_rad"]  # fmt: skip
    panels = panels_from_columns(dict.fromkeys(names, t))
    by_title = {p.title: p.ys for p in panels}
    assert by_title["path of G"] == ("y_m",)
    assert by_title["path of the trailer centre T"] == ("yT_m",)
    assert by_title["si: path of G"] == ("si_y_m",)
    assert by_title["wheel rates φ̇_i [rad/s]"] == ("phidot1_rad_s", "phidot2_rad_s")
    assert by_title["motor voltages U_i [V]"] == ("U1_V",)
    assert by_title["rod direction β and trailer heading θ [rad]"] == ("beta_rad", "theta_rad")
    assert by_title["other columns [J]"] == ("kinetic_energy_J",)
    # beta_minus_ is no run prefix (no wheels, no path): it goes with the other angles
    assert by_title["other columns [rad]"] == ("beta_minus_psi_rad",)
    assert {c for p in panels for c in p.columns} == set(names)  # every column is drawn


# -- the static fallback ---------------------------------------------------------------------


def test_without_plotly_the_report_is_static_and_says_so(monkeypatch):
    monkeypatch.setattr("mecanum.report.html.plotly_source", lambda: None)
    t = np.linspace(0, 1, 3)
    r = Report("r")
    r.add_section(
        "s",
        figures=[ReportFigure(_PNG, "the figure")],
        plots=[InteractiveFigure("x", (PlotSpec("x", "t_s", ("x_m",)),), {"t_s": t, "x_m": t})],
    )
    page = r.render()
    assert 'id="static-notice"' in page and "pip install mecanum[report]" in page
    assert 'class="plot"' not in page and "<details" not in page and "<script" not in page
    assert page.count("data:image/png;base64,") == 1


def test_with_plotly_the_pngs_fold_away_and_plotly_is_inlined():
    if interactive.plotly_source() is None:  # pragma: no cover - the report extra is installed
        pytest.fail("plotly is part of the test set-up (pip install mecanum[report])")
    t = np.linspace(0, 1, 3)
    r = Report("r")
    r.add_section(
        "s",
        figures=[ReportFigure(_PNG, "the figure")],
        plots=[InteractiveFigure("x", (PlotSpec("x", "t_s", ("x_m",)),), {"t_s": t, "x_m": t})],
    )
    page = r.render()
    assert 'class="plot"' in page and '<details class="static">' in page
    # plotly.js is inlined gzipped (report.js unpacks it after the page has loaded): the
    # page holds the installed bundle byte for byte.
    packed = re.search(r'window\.mecanumPlotlyGzip = "([A-Za-z0-9+/=]+)";', page)
    assert packed and "static-notice" not in page
    unpacked = gzip.decompress(base64.b64decode(packed[1])).decode("utf-8")
    assert unpacked == interactive.plotly_source()


# -- mecanum report: inputs ----------------------------------------------------------------


def test_report_of_two_results_through_the_cli(simulated, tmp_path, capsys):
    other = tmp_path / "copy.csv"
    write_timeseries_csv(other, read_timeseries_csv(simulated))  # a sidecar without robot
    out = tmp_path / "r.html"
    code, stdout, err = _run(capsys, "report", str(simulated), str(other), "--out", str(out))
    assert (code, err) == (0, "") and stdout == f"wrote {out}\n"
    page = _parse(out)
    assert len(_scenes(page)) == 1  # the copy's sidecar has no robot: no animation
    text = out.read_text(encoding="utf-8")
    assert "No animation: " in text and "records no robot" in text


def test_a_csv_without_sidecar_gets_plots_and_says_why_no_animation(simulated, tmp_path):
    bare = tmp_path / "bare.csv"
    bare.write_bytes(simulated.read_bytes())
    out = build_results_report([bare], tmp_path / "r.html")
    text = out.read_text(encoding="utf-8")
    assert "no sidecar bare.csv.json next to it" in text
    assert not _scenes(_parse(out)) and 'class="plot"' in text


#: (how to make the bad input in directory d, what the message says), per case.
BAD_INPUTS = [
    (lambda d: d / "missing.csv", "RESULT.csv {d}/missing.csv: no such file"),
    (
        lambda d: _write(d / "a.csv", "a,b\n1,2\n"),
        "{d}/a.csv: not a result CSV: expected a t_s column",
    ),
    (lambda d: _write(d / "t.csv", "t_s\n0\n"), "{d}/t.csv: not a result CSV"),
    (
        lambda d: _write(d / "h.csv", "t_s,x_m\n"),
        "{d}/h.csv: not a result CSV: a header but no rows",
    ),
    (
        lambda d: _write(d / "n.csv", "t_s,x_m\n0,zero\n"),
        "{d}/n.csv: line 2 (row 1), column 'x_m': 'zero' is not a number",
    ),
    (
        lambda d: _write(d / "s.csv", "t_s,x_m\n0,1\n", sidecar="{not json"),
        "{d}/s.csv.json: line 1: invalid JSON",
    ),
    (lambda d: d, "RESULT.csv {d}: not a file"),
]


@pytest.mark.parametrize(("make", "expect"), BAD_INPUTS)
def test_report_bad_inputs_exit_2_and_write_nothing(tmp_path, capsys, make, expect):
    src = make(tmp_path)
    out = tmp_path / "r.html"
    code, stdout, err = _run(capsys, "report", str(src), "--out", str(out))
    assert code == 2 and stdout == ""
    assert expect.format(d=tmp_path) in err, err
    assert "Traceback" not in err and not out.exists()


def test_report_refuses_an_existing_output_and_a_wrong_suffix(simulated, tmp_path, capsys):
    out = tmp_path / "r.html"
    out.write_text("keep")
    code, _, err = _run(capsys, "report", str(simulated), "--out", str(out))
    assert code == 2 and "exists already; give --force" in err and out.read_text() == "keep"
    code, _, err = _run(capsys, "report", str(simulated), "--out", str(tmp_path / "r.pdf"))
    assert code == 2 and "expected an .html file, got '.pdf'" in err
    assert not (tmp_path / "r.pdf").exists()
    assert _run(capsys, "report", str(simulated), "--out", str(out), "--force")[0] == 0
    assert out.read_text(encoding="utf-8").startswith("<!DOCTYPE html>")


def _write(path: Path, text: str, sidecar: str | None = None) -> Path:
    path.write_text(text)
    if sidecar is not None:
        path.with_name(path.name + ".json").write_text(sidecar)
    return path


def test_slip_flags_of_a_run_with_mu_are_the_csv_flags(tmp_path):
    out = tmp_path / "mu.csv"
    argv = ["simulate", "--voltages", "6", "5", "6", "-5", "--t-end", "1", "--dt", "0.01"]
    assert main([*argv, "--mu", "0.05", "--out", str(out)]) == 0
    scene = _scenes(_parse(build_results_report([out], tmp_path / "r.html")))[0]
    csv = read_timeseries_csv(out)
    rows = np.array(scene["rows"])
    flags = np.column_stack([csv[f"slip{i}"] for i in range(1, 5)])[rows]
    assert flags.any()  # μ = 0.05 is far too little for these voltages: they slip
    np.testing.assert_array_equal(np.array(scene["flags"]["slip"]), flags)
    assert scene["limits"]["friction_coefficient"] == 0.05


def test_our_scripts_are_package_files_inlined_verbatim(simulated, tmp_path):
    from importlib import resources

    static = resources.files("mecanum.report") / "static"
    page = build_results_report([simulated], tmp_path / "r.html").read_text(encoding="utf-8")
    for name in ("report.js", "animation.js", "report.css"):
        text = (static / name).read_text(encoding="utf-8")
        assert len(text) > 500 and text in page, name
