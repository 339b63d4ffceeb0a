"""``build_demo``: the report, its figures and the CSVs behind them.

The CSV numbers are checked against the closed forms of the thesis' examples, the
Table 2.1 replay against the independent re-derivation (ERRATA.md R2), the printed
dynamics (8)–(10) against the power balance (ERRATA.md D11), the voltage-driven
run against the first-order lag of the motor model, and the §2.5 sections against the
corrected closed form of the symmetric robot (S4–S6), the voltage identity (S9), the
zero torque of uniform motion (S12) and an independent time scaling.
"""

from __future__ import annotations

import dataclasses
import html
import json
import math
import re
import shutil
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import simpson

from mecanum.allocation import ActuatorLimits, time_scaling
from mecanum.geometry import BodySpec, mecanum_robot, preset
from mecanum.io.results import read_sidecar, read_timeseries_csv
from mecanum.kinematics import KinematicModel
from mecanum.motor import MAXON_DCX16S
from mecanum.report import demo as demo_module
from mecanum.report.demo import STAGES, build_demo
from mecanum.report.html import Report, ReportFigure, ReportTable
from mecanum.studies.thesis import kinematics as kinematics_sections
from mecanum.trajectory import circle, diagonal_line, thesis_lissajous

R, L, D = 0.01, 0.1, 0.05
KEYS = [
    "fig2_4",
    "fig2_5",
    "fig2_6",
    "fig2_7",
    "fig2_8",
    "fig2_9",
    "roller_study",
    "fig2_10",
    "fig2_11",
    "printed_vs_corrected",
    "voltage_drive",
    "fig2_13",
    "fig2_12",
    "allocation_energy",
    "feasibility",
    "trailer_matrices",
    "trailer_singularity",
    "fig2_16",
    "fig2_19",
    "towing",
    "planning",
]
#: The sections of thesis §2.5 (keys above) and the start of their headings.
S25_SECTIONS = {
    "fig2_13": "'Figure 11' and Fig 2.13",
    "fig2_12": "Figs 2.12 and 2.14",
    "allocation_energy": "Energy — the min-ΣM² allocation",
    "feasibility": "Feasibility on the Maxon DCX 16 S",
}
#: The sections of thesis §2.6 (keys above) and the start of their headings.
S26_SECTIONS = {
    "trailer_matrices": "Robot–trailer constraint matrices (§2.6)",
    "trailer_singularity": "Scenario 1 — the rod folds onto the trailer axle",
    "fig2_16": "Figs 2.16–2.18 — scenario 2",
    "fig2_19": "Figs 2.19–2.21 — scenario 4",
}
SECTIONS = [
    "The robot and the conventions",
    "Where the printed thesis differs — a summary",
    "Fig 2.4",
    "Fig 2.5",
    "Fig 2.6",
    "Fig 2.7",
    "Fig 2.8",
    "Table 2.1 and Fig 2.9",
    "The roller-angle study",
    "Fig 2.10",
    "Fig 2.11",
    "The printed equations (8)–(10) against the corrected ones",
    "Voltage drive",
    *S25_SECTIONS.values(),
    *S26_SECTIONS.values(),
    "A dynamic towing example: where does the trailer go?",
    "A time-optimal plan within the real limits",
]
#: The demo's dynamic runs are DOP853 at rtol 1e-12; what the report promises (and the
#: tests hold it to) is 1e-9 relative. Measured: ≤ 2e-14 for the polynomial closed forms of
#: Figs 2.10/2.11 (order-8 steps integrate t², t³ exactly), ≤ 2e-12 for the exponential lag.
CLOSED_FORM = 1e-9
#: The power balance of the corrected runs (measured ≤ 1e-13) and the printed one (0.41).
POWER_BALANCE_CORRECT = 1e-8
POWER_BALANCE_PRINTED = 0.1
#: The `thesis` preset (docs/conventions.md): m_G = 0.8 kg, four 0.02 kg wheels with
#: J_w33 = ½ m_w R² = 1e-6 kg·m², R = 0.01 m; the Maxon DCX 16 S of thesis §2.5 at U_n = 6 V:
#: stall 10.5 mN·m, nominal 4.04 mN·m at 506.8 rad/s (ERRATA S7).
SI_M, SI_J, SI_R = 0.8 + 4 * 0.02, 1e-6, 0.01
C_U, C_V = 10.5e-3 / 6.0, (10.5e-3 - 4.04e-3) / 506.8
#: Oracle values rounded to 0.01 mm; see tests/studies/test_roller_study.py.
REPLAY_TOL = 0.006e-3
REPLAY_ORACLE = {
    10: (56.91, 36.85),
    20: (80.30, 51.62),
    30: (83.99, 62.27),
    45: (125.00, 125.00),
    50: (124.43, 147.32),
    60: (110.19, 204.50),
    70: (75.47, 312.63),
    80: (-1.19, 633.68),
}
_PNG = b"\x89PNG\r\n\x1a\n"


class _Page(HTMLParser):
    """Collects what the tests look at: tags, attributes, headings and table cells."""

    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.tags: list[str] = []
        self.attrs: list[tuple[str, str, str]] = []
        self.h2: list[str] = []
        self.cells: list[str] = []
        self._in: str | None = None
        self._text = ""

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        self.attrs += [(tag, k, v or "") for k, v in attrs]
        if tag in ("h2", "td"):
            self._in, self._text = tag, ""

    def handle_endtag(self, tag):
        if tag == self._in:
            (self.h2 if tag == "h2" else self.cells).append(self._text.strip())
            self._in = None

    def handle_data(self, data):
        if self._in:
            self._text += data


@pytest.fixture(scope="module")
def out(demo_build):
    assert (demo_build / "report.html").is_file()
    return demo_build


@pytest.fixture(scope="module")
def page(out):
    p = _Page()
    p.feed((out / "report.html").read_text(encoding="utf-8"))
    p.close()
    return p


# -- the page ------------------------------------------------------------------------------


def test_report_has_every_section(page):
    assert len(page.h2) == len(SECTIONS)
    for heading, start in zip(page.h2, SECTIONS, strict=True):
        assert heading.startswith(start)
    assert page.tags[0] == "html" and "body" in page.tags


def _static_pngs(body: str) -> list[str]:
    """The PNG files a page (or section) links as the static figure of its plots."""
    return re.findall(r'<p class="static-link">Static figure: <a href="([^"]+)">', body)


def test_report_links_one_image_per_figure(page, out):
    # The page draws each figure interactively; the PNG is linked beside it, not inlined
    # (issue 17: 4.9 MB of the 16 MB page were PNGs repeating the plots).
    assert [v for tag, k, v in page.attrs if tag == "img" and k == "src"] == []
    text = (out / "report.html").read_text(encoding="utf-8")
    assert _static_pngs(text) == [f"{key}.png" for key in KEYS]
    for key in KEYS:
        assert (out / f"{key}.png").read_bytes().startswith(_PNG)


def test_report_is_self_contained(page, out):
    text = (out / "report.html").read_text(encoding="utf-8")
    refs = [v for _, k, v in page.attrs if k in ("src", "href")]
    assert refs
    for v in refs:
        assert not v.lower().startswith(("http://", "https://", "//", "file:"))
    # plotly.js mentions URLs (SVG namespaces, its docs) in its code; outside the scripts none.
    outside = re.sub(r"<script\b[^>]*>.*?</script>", "", text, flags=re.S)
    assert "http://" not in outside and "https://" not in outside
    assert "link" not in page.tags and "iframe" not in page.tags
    # Every script is inline: plotly.js, ours, and the JSON data of figures and animations.
    scripts = [dict(a) for a in _tag_attrs(text, "script")]
    assert scripts and all("src" not in a for a in scripts)
    assert {a.get("type") for a in scripts} == {None, "application/json"}
    hrefs = [v for tag, k, v in page.attrs if tag == "a" and k == "href"]
    for v in hrefs:
        assert v.startswith("#") or (out / v).is_file(), v


def _tag_attrs(text: str, tag: str) -> list[list[tuple[str, str | None]]]:
    found: list[list[tuple[str, str | None]]] = []

    class P(HTMLParser):
        def handle_starttag(self, t, attrs):
            if t == tag:
                found.append(attrs)

    P().feed(text)
    return found


def _json_data(out) -> dict[str, dict]:
    """The page's embedded JSON (figure and animation data), by element id."""
    text = (out / "report.html").read_text(encoding="utf-8")
    pattern = r'<script type="application/json" id="([^"]+)">(.*?)</script>'
    return {m[1]: json.loads(m[2]) for m in re.finditer(pattern, text, flags=re.S)}


def test_difference_summary_names_sections_that_exist(page):
    ids = {v for _, k, v in page.attrs if k == "id"}
    assert [a for *_, a in demo_module.DIFFERENCES if a not in ids] == []
    for figures, _, errata, _ in demo_module.DIFFERENCES:
        assert figures in page.cells and errata in page.cells
    # Each row's last cell is the heading of a section of the page.
    titles = set(page.h2)
    assert sum(c in titles for c in page.cells) >= len(demo_module.DIFFERENCES)


def test_report_has_an_element_for_each_thesis_figure_and_table(page):
    ids = [v for _, k, v in page.attrs if k == "id"]
    for ident in demo_module.THESIS_IDS:
        assert ids.count(ident) == 1, ident
    assert len(demo_module.THESIS_IDS) == 18  # Figs 2.4–2.14, 2.16–2.21 and Table 2.1


#: Plotted values are the CSV's to PLOT_DIGITS significant digits (formatting only).
def _plotted(value: float) -> float:
    from mecanum.report.interactive import PLOT_DIGITS

    return float(f"{value:.{PLOT_DIGITS}g}")


def _figure_data(out, element: str) -> dict:
    text = (out / "report.html").read_text(encoding="utf-8")
    m = re.search(rf'<figure class="interactive" id="{element}">.*?data-spec="([^"]+)"', text)
    assert m, element
    return _json_data(out)[m[1]]


@pytest.mark.parametrize(
    ("element", "key", "columns"),
    [
        ("fig-2-18", "fig2_16", ["phidot5_rad_s", "phidot6_rad_s"]),
        ("fig-2-14", "fig2_12", [f"minU_U{i}_V" for i in range(1, 5)]),
        ("fig-2-21", "fig2_19", ["phidot4_rad_s"]),
    ],
)
def test_thesis_figures_plot_their_section_csv(out, element, key, columns):
    spec = _figure_data(out, element)
    csv = read_timeseries_csv(out / f"{key}.csv")
    assert [t["ycol"] for t in spec["traces"]] == columns
    assert {t["xcol"] for t in spec["traces"]} == {"t_s"}
    assert spec["rows"] == csv["t_s"].size
    t_shown = np.array(spec["data"]["t_s"])
    # The shown rows are CSV rows (nearest time: the rows are 0.01 s apart, the rounding of
    # t to PLOT_DIGITS is < 1e-5 s), increasing, first and last included.
    index = np.abs(csv["t_s"][None, :] - t_shown[:, None]).argmin(axis=1)
    assert index.size == spec["shown_rows"] and index[0] == 0
    assert index[-1] == csv["t_s"].size - 1 and np.all(np.diff(index) > 0)
    for c in ["t_s", *columns]:
        assert spec["data"][c] == [_plotted(v) for v in csv[c][index]], c


def test_fig_2_17_is_the_path_of_the_trailer_centre(out):
    spec = _figure_data(out, "fig-2-17")
    assert [(t["xcol"], t["ycol"]) for t in spec["traces"]] == [("xT_m", "yT_m")]
    assert spec["layout"]["yaxis"]["scaleanchor"] == "x"  # equal scales: a path
    csv = read_timeseries_csv(out / "fig2_16.csv")
    points = set(zip(map(_plotted, csv["xT_m"]), map(_plotted, csv["yT_m"]), strict=True))
    shown = list(zip(spec["data"]["xT_m"], spec["data"]["yT_m"], strict=True))
    assert set(shown) <= points
    assert shown[0] == (_plotted(csv["xT_m"][0]), _plotted(csv["yT_m"][0]))
    assert shown[-1] == (_plotted(csv["xT_m"][-1]), _plotted(csv["yT_m"][-1]))


def test_report_animates_the_robot_and_the_trailer(out):
    scenes = {k: v for k, v in _json_data(out).items() if "--anim" in k}
    assert len(scenes) >= 10
    towed = [k for k, v in scenes.items() if v["trailer"] is not None]
    assert {k.split("--")[0] for k in towed} >= {"fig-2-16", "fig-2-19", "towing"}
    scene = scenes["fig-2-8--anim0-data"]
    csv = read_timeseries_csv(out / "fig2_8.csv")
    rows = np.array(scene["rows"])
    assert rows.size == demo_module.DEMO_ANIMATION_FRAMES and rows[-1] == csv["t_s"].size - 1
    for name in ("t_s", "x_m", "y_m", "psi_rad", "phidot2_rad_s"):
        np.testing.assert_array_equal(scene["columns"][name], csv[name][rows])  # exact


def test_report_tables_show_table_2_1_beside_the_model(page):
    for value in ["49.97", "124.73", "139.43", "56.91", "36.85", "125.00", "633.68", "-1.19"]:
        assert value in page.cells
    # The robot's parameter table.
    assert "front_left" in page.cells and "+0.100" in page.cells


def test_report_quotes_the_checks_computed_in_the_run(out):
    text = (out / "report.html").read_text(encoding="utf-8")
    assert "x(10 s) = 0.25 m, closed form R t²/4 = 0.25 m, relative error" in text
    assert "Our choice (the thesis does not say)" in text


def test_every_figure_has_its_csv_and_sidecar(out):
    for key in KEYS:
        assert (out / f"{key}.png").read_bytes().startswith(_PNG)
        cols = read_timeseries_csv(out / f"{key}.csv")
        side = read_sidecar(out / f"{key}.csv")
        assert side["columns"] == list(cols)
        assert side["command"] == ["mecanum", "demo"]
    assert not [p.name for p in out.iterdir() if p.name.startswith(".")]  # no temp files


# -- the numbers behind the figures -----------------------------------------------------------


def test_fig_2_4_csv_is_x_equals_y_equals_r_t2_over_4(out):
    cols = read_timeseries_csv(out / "fig2_4.csv")
    t = cols["t_s"]
    for tc, expected in [(1.0, 0.0025), (2.0, 0.01), (5.0, 0.0625), (10.0, 0.25)]:
        i = int(np.argmin(np.abs(t - tc)))
        assert t[i] == tc
        assert R * t[i] ** 2 / 4 == pytest.approx(expected, rel=1e-15)
        # DOP853 at rtol 1e-12: the promise is 1e-9 relative.
        assert cols["x_m"][i] == pytest.approx(expected, rel=1e-9)
        assert cols["y_m"][i] == pytest.approx(expected, rel=1e-9)
    np.testing.assert_allclose(cols["x_m"], R * t**2 / 4, rtol=1e-9, atol=1e-15)
    assert np.abs(cols["psi_rad"]).max() < 1e-13
    assert np.abs(cols["phi4_rad"]).max() < 1e-12
    np.testing.assert_allclose(cols["phidot2_rad_s"], t, rtol=1e-15)


def test_fig_2_5_csv_heading_is_the_closed_form(out):
    cols = read_timeseries_csv(out / "fig2_5.csv")
    t = cols["t_s"]
    psi = R * (1 - np.cos(t) - np.sin(t)) / (2 * (L + D))
    np.testing.assert_allclose(cols["psi_rad"], psi, rtol=0, atol=1e-11)  # 1e-10 of max |ψ|
    np.testing.assert_allclose(cols["phi4_rad"], 1 - np.cos(t) - np.sin(t), rtol=0, atol=1e-10)
    np.testing.assert_allclose(cols["phidot3_rad_s"], np.cos(t), rtol=0, atol=1e-15)


@pytest.mark.parametrize(
    ("key", "trajectory"),
    [
        ("fig2_6", diagonal_line(demo_module.DIAGONAL_SPEED)),
        ("fig2_7", circle(demo_module.CIRCLE_RADIUS, demo_module.CIRCLE_PERIOD)),
        ("fig2_8", thesis_lissajous()),
    ],
)
def test_inverse_figures_are_the_inverse_kinematics_of_their_trajectory(out, key, trajectory):
    cols = read_timeseries_csv(out / f"{key}.csv")
    t = cols["t_s"]
    np.testing.assert_allclose(
        np.column_stack([cols["x_m"], cols["y_m"], cols["psi_rad"]]),
        trajectory.pose(t),
        rtol=0,
        atol=0,
    )
    J = KinematicModel.of(preset("thesis")).jacobian
    rates = trajectory.velocity(t) @ J.T  # ψ ≡ 0: body = world velocities
    angles = (trajectory.pose(t) - trajectory.pose(0.0)) @ J.T
    for i in range(4):
        np.testing.assert_allclose(
            cols[f"phidot{i + 1}_rad_s"], rates[:, i], rtol=1e-13, atol=1e-13
        )
        np.testing.assert_allclose(cols[f"phi{i + 1}_rad"], angles[:, i], rtol=1e-9, atol=1e-10)
    assert "trajectory" in read_sidecar(out / f"{key}.csv")["inputs"]


def test_fig_2_6_is_the_diagonal_that_turns_only_wheels_2_and_3(out):
    cols = read_timeseries_csv(out / "fig2_6.csv")
    v = demo_module.DIAGONAL_SPEED
    np.testing.assert_allclose(cols["phidot2_rad_s"], 2 * v / R, rtol=1e-14)
    assert np.abs(cols["phidot1_rad_s"]).max() < 1e-13
    assert cols["phi2_rad"][-1] == pytest.approx(20 * v / R, rel=1e-12)


@pytest.mark.parametrize("delta", sorted(REPLAY_ORACLE))
def test_table_2_1_replay_in_the_csv(out, delta):
    cols = read_timeseries_csv(out / "fig2_9.csv")
    x_mm, y_mm = REPLAY_ORACLE[delta]
    assert cols["t_s"][-1] == 10.0
    assert abs(cols[f"x_delta{delta}_m"][-1] - x_mm * 1e-3) <= REPLAY_TOL
    assert abs(cols[f"y_delta{delta}_m"][-1] - y_mm * 1e-3) <= REPLAY_TOL


def test_fig_2_9_wheel_4_is_a_ramp(out):
    cols = read_timeseries_csv(out / "fig2_9.csv")
    side = read_sidecar(out / "fig2_9.csv")
    t = cols["t_s"]
    for entry in side["inputs"]:
        a2 = float(entry["phidot2"].removesuffix("*t"))
        a3 = float(entry["phidot3"].removesuffix("*t"))
        d = f"{entry['delta_deg']:g}"
        np.testing.assert_allclose(cols[f"phidot4_delta{d}_rad_s"], (a2 - a3) * t, atol=1e-13)
        np.testing.assert_allclose(cols[f"phi4_delta{d}_rad"], (a2 - a3) * t**2 / 2, atol=1e-10)


def test_roller_study_csv(out):
    cols = read_timeseries_csv(out / "roller_study.csv")
    np.testing.assert_allclose(cols["delta_deg"], np.arange(10.0, 81.0, 5.0))
    i45 = int(np.argmin(np.abs(cols["delta_deg"] - 45)))
    assert cols["peak_phidot_rad_s"][i45] == pytest.approx(5.0, rel=1e-12)
    assert cols["wheel_travel_rad"][i45] == pytest.approx(50.0, rel=1e-12)
    d = np.radians(cols["delta_deg"])
    np.testing.assert_allclose(cols["rms_phidot_rad_s"] * np.sin(d), 2.5 / math.sqrt(3), rtol=1e-12)


# -- the dynamics (thesis §2.4) -----------------------------------------------------------------


def _power_balance_error(kinetic, work) -> float:
    """|ΔT − W| / max(|ΔT|, |W|) at the final time, as PrintedRun.power_balance_error."""
    dT, W = kinetic[-1] - kinetic[0], work[-1]
    return abs(dT - W) / max(abs(dT), abs(W))


@pytest.mark.parametrize(
    ("key", "torque", "closed_form"),
    [
        # Thesis units (ERRATA D12): ẍ (m + 4J/R²) = 4M/R, m = 1 + 4·1, 4J/R² = 4/10², R = 10.
        ("fig2_10", lambda t: 1.0 + 0 * t, lambda t: 0.4 * t**2 / (2 * 5.04)),
        ("fig2_11", lambda t: t, lambda t: 0.4 * t**3 / (6 * 5.04)),
    ],
)
def test_figs_2_10_2_11_follow_the_closed_form_in_thesis_units(out, key, torque, closed_form):
    cols = read_timeseries_csv(out / f"{key}.csv")
    t = cols["t_s"]
    assert t[-1] == 10.0
    x = closed_form(t)
    np.testing.assert_allclose(cols["x_mm"], x, rtol=CLOSED_FORM, atol=0)
    np.testing.assert_allclose(cols["x_closed_form_mm"], x, rtol=1e-15, atol=0)
    assert np.abs(cols["y_mm"]).max() < CLOSED_FORM * x.max()
    assert np.abs(cols["psi_rad"]).max() < CLOSED_FORM
    for i in range(1, 5):
        np.testing.assert_allclose(cols[f"M{i}_u_mm2_s2"], torque(t), rtol=0, atol=0)
    assert (
        _power_balance_error(cols["kinetic_energy_u_mm2_s2"], cols["input_work_u_mm2_s2"])
        < POWER_BALANCE_CORRECT
    )
    side = read_sidecar(out / f"{key}.csv")
    assert "thesis units" in side["units"] and "ERRATA D12" in side["units"]
    assert side["robot"]["wheels"][0]["radius_m"] == 10.0  # the numbers as printed
    assert side["inputs"]["torques"] == ["1" if key == "fig2_10" else "t"] * 4


@pytest.mark.parametrize(("key", "power"), [("fig2_10", 0), ("fig2_11", 1)])
def test_figs_2_10_2_11_si_twin_follows_the_si_closed_form(out, key, power):
    """x = 2M t²/(R (m + 4J_w33/R²)) for M = 1 N·mm, its double integral for M = t N·mm."""
    cols = read_timeseries_csv(out / f"{key}.csv")
    t = cols["t_s"]
    m_eff = SI_M + 4 * SI_J / SI_R**2
    if power == 0:
        x = 2 * 1e-3 * t**2 / (SI_R * m_eff)
    else:
        x = 2 * 1e-3 * t**3 / (3 * SI_R * m_eff)
    np.testing.assert_allclose(cols["si_x_m"], x, rtol=CLOSED_FORM, atol=0)
    np.testing.assert_allclose(cols["si_x_closed_form_m"], x, rtol=1e-14, atol=0)
    assert np.abs(cols["si_y_m"]).max() < CLOSED_FORM * x.max()
    np.testing.assert_allclose(cols["si_M1_Nm"], 1e-3 * t**power, rtol=1e-15, atol=0)


def test_printed_and_corrected_dynamics_diverge(out):
    """ERRATA D11 on the off-centre case of docs/theory/dynamics.md §12: the printed
    (8)–(10) end far from the corrected run and create energy; the corrected run balances."""
    cols = read_timeseries_csv(out / "printed_vs_corrected.csv")
    t = cols["t_s"]
    assert t[-1] == 5.0

    def pose(prefix):
        return np.column_stack([cols[f"{prefix}_{k}"] for k in ("x_m", "y_m", "psi_rad")])

    printed, corrected = pose("printed"), pose("corrected")
    travelled = np.sum(np.hypot(*np.diff(corrected[:, :2], axis=0).T))
    gap = math.hypot(*(printed[-1, :2] - corrected[-1, :2]))
    assert gap > 0.1 * travelled
    bad = _power_balance_error(cols["printed_kinetic_energy_J"], cols["printed_input_work_J"])
    good = _power_balance_error(cols["corrected_kinetic_energy_J"], cols["corrected_input_work_J"])
    assert bad > POWER_BALANCE_PRINTED
    assert good < POWER_BALANCE_CORRECT
    # simulate_printed(corrected=True) is the corrected dynamics: two DOP853 runs at rtol 1e-11
    # and 1e-12 of the same equations (measured 3e-11 m).
    np.testing.assert_allclose(pose("printed_corrected"), corrected, rtol=0, atol=1e-8)
    # The energy the printed form creates is its D9 and D10 parts (Simpson on 0.01 s rows).
    created = (
        cols["printed_kinetic_energy_J"]
        - cols["printed_kinetic_energy_J"][0]
        - cols["printed_input_work_J"]
    )
    parts = cols["printed_created_D9_J"] + cols["printed_created_D10_J"]
    np.testing.assert_allclose(parts, created, rtol=0, atol=1e-6 * np.abs(created).max())
    assert cols["printed_created_D9_J"][-1] > 0.9 * created[-1]  # D9 dominates
    # The table of docs/theory/dynamics.md §12, to the digits printed there.
    np.testing.assert_allclose(printed[-1], [1.8151, 1.6591, 6.7663], atol=5e-5)
    np.testing.assert_allclose(corrected[-1], [2.7739, 1.3063, 3.8594], atol=5e-5)
    side = read_sidecar(out / "printed_vs_corrected.csv")
    assert side["comparison"]["a33_printed_kg_m2"] == pytest.approx(14.84, rel=1e-12)
    assert side["comparison"]["a33_corrected_kg_m2"] == pytest.approx(25.24, rel=1e-12)


def test_voltage_drive_is_the_first_order_lag_of_the_motor_model(out):
    """6 V on every DCX 16 S from rest: m_eff v̇ = 4 (C_u U − C_v v/R)/R, so
    v = v_ss (1 − e^(−t/T)), v_ss = R C_u U/C_v, T = m_eff R²/(4 C_v), I = (U/R_a) e^(−t/T)."""
    cols = read_timeseries_csv(out / "voltage_drive.csv")
    t = cols["t_s"]
    U, m_eff = 6.0, SI_M + 4 * SI_J / SI_R**2
    v_ss, T = SI_R * C_U * U / C_V, m_eff * SI_R**2 / (4 * C_V)
    assert v_ss == pytest.approx(8.2375, abs=1e-4) and T == pytest.approx(1.8044, abs=1e-4)
    v = v_ss * (1 - np.exp(-t / T))
    np.testing.assert_allclose(cols["xdot_m_s"][1:], v[1:], rtol=CLOSED_FORM, atol=0)
    np.testing.assert_allclose(cols["phidot1_rad_s"][1:], v[1:] / SI_R, rtol=CLOSED_FORM, atol=0)
    x = v_ss * (t - T * (1 - np.exp(-t / T)))
    np.testing.assert_allclose(cols["x_m"][1:], x[1:], rtol=CLOSED_FORM, atol=0)
    assert np.abs(cols["y_m"]).max() < CLOSED_FORM * x.max()
    r_a = (C_V / C_U) / C_U  # k_e / C_u
    for i in range(1, 5):
        np.testing.assert_allclose(cols[f"U{i}_V"], U, rtol=1e-12)
        np.testing.assert_allclose(
            cols[f"I{i}_A"], U / r_a * np.exp(-t / T), rtol=0, atol=CLOSED_FORM * U / r_a
        )
    assert cols["xdot_m_s"][-1] > 0.99 * v_ss  # at the motor's no-load speed
    # Electrical energy = mechanical work (= ΔT) + copper loss; the copper loss in closed form.
    copper = 4 * U**2 / r_a * T / 2 * (1 - np.exp(-2 * t / T))
    np.testing.assert_allclose(cols["copper_loss_J"], copper, rtol=0, atol=1e-8 * copper[-1])
    e_el = cols["electrical_energy_J"]
    np.testing.assert_allclose(
        e_el, cols["input_work_J"] + copper, rtol=0, atol=CLOSED_FORM * e_el[-1]
    )
    assert (
        _power_balance_error(cols["kinetic_energy_J"], cols["input_work_J"]) < POWER_BALANCE_CORRECT
    )


def test_report_explains_the_dynamics_with_the_numbers_of_the_run(out):
    text = html.unescape((out / "report.html").read_text(encoding="utf-8"))
    for phrase in [
        "in thesis units",
        "m + 4J/R² = 5.04",
        "4M/R = 0.4·M",
        "x = 0.4 t²/(2·5.04)",
        "x = 0.4 t³/(6·5.04)",
        "ERRATA D12",
        "u·mm²/s²",
        "D9 dominates",
        "printed 14.84 against 25.24 kg·m²",
        "v_ss = R C_u U/C_v = 8.2375 m/s",
        "T = m_eff R²/(4C_v) = 1.8044 s",
    ]:
        assert phrase in text, phrase
    assert "x(10 s) = 3.968253968 mm, closed form 0.4 t²/(2·5.04) = 3.968253968 mm" in text
    assert "printed ΔT = 113.34 J but W = 67.25 J" in text


# -- thesis §2.5: inverse dynamics, energy-optimal torques and voltages, motor limits -----------

#: Linear algebra on float64 data: the closed form (A18) and the pseudo-inverse agree to
#: round-off, as a fraction of the peak torque; the brief's absolute bound is 1e-12 N·m.
EXACT = 1e-12
#: The thesis preset's DCX 16 S (ERRATA S7): back-EMF constant k_e = C_v/C_u [V·s/rad].
K_E = C_V / C_U
#: The 100 mm-wheel robot of the feasibility example (tests/allocation/test_allocation.py robot_a).
R_A = 0.05


def _sections(out) -> dict[str, str]:
    """Each section's HTML by the start of its heading."""
    text = (out / "report.html").read_text(encoding="utf-8")
    parts = text.split("<section id=")[1:]
    return {html.unescape(part.split("<h2>", 1)[1].split("</h2>", 1)[0]): part for part in parts}


def _section(out, start: str) -> str:
    found = [body for title, body in _sections(out).items() if title.startswith(start)]
    assert len(found) == 1, start
    return found[0]


def _text(out, start: str) -> str:
    return html.unescape(_section(out, start))


def dcx16s_robot_for_test(gear_ratio: float = 1.0):
    """Built here from the documented numbers, not by the demo: nexus100 geometry and masses
    (3 kg chassis, four 0.3 kg 100 mm wheels), the DCX 16 S behind an ideal gearbox."""
    return mecanum_robot(
        l1=0.15,
        l2=0.15,
        d1=0.15,
        d2=0.15,
        radius=R_A,
        body=BodySpec(mass=3.0, inertia=0.05),
        motor=dataclasses.replace(MAXON_DCX16S, gear_ratio=float(gear_ratio)),
        wheel_mass=0.3,
        wheel_inertia_axle=3.75e-4,
        wheel_inertia_vertical=2.275e-4,
    )


@pytest.mark.parametrize("key", list(S25_SECTIONS))
def test_section_2_5_has_its_figure(out, key):
    body = _section(out, S25_SECTIONS[key])
    assert _static_pngs(body) == [f"{key}.png"]
    assert (out / f"{key}.png").read_bytes().startswith(_PNG)
    assert f'href="{key}.csv"' in body


def test_x_equals_y_equals_t_needs_no_torque_and_pure_back_emf(out):
    """ERRATA S12: x = y = t, ψ ≡ 0 on the thesis preset. ν = (1, 1, 0) and ν̇ = 0 exactly, so
    b = M_r ν̇ + c(ν) is zero in floating point (every term of c(ν) has a factor ω = 0, M_r·0
    = 0), and M = (J_Bᵀ)⁺ b = 0: exact algebra, no round-off to allow for. 1e-12 is the bound
    asked for; the run gives 0. The voltages are the back-EMF k_e φ̇ with φ̇2 = φ̇3 = 2/R."""
    cols = read_timeseries_csv(out / "fig2_13.csv")
    t = cols["t_s"]
    assert t[0] == 0.0 and t[-1] == 10.0
    for i in range(1, 5):
        assert np.max(np.abs(cols[f"M{i}_Nm"])) <= 1e-12
        assert np.max(np.abs(cols[f"I{i}_A"])) <= 1e-12
    np.testing.assert_allclose(cols["psi_rad"], 0.0, atol=0)
    for i in (2, 3):
        np.testing.assert_allclose(cols[f"phidot{i}_rad_s"], 2 / SI_R, rtol=1e-14)
        for name in (f"U{i}_V", f"minU_U{i}_V"):
            np.testing.assert_allclose(cols[name], K_E * 2 / SI_R, rtol=1e-12)  # 1.4568 V
    for i in (1, 4):
        # J_B holds 1/tan(π/4) ≠ 1 by an ulp: wheels 1, 4 turn at ~1e-14 rad/s.
        assert np.max(np.abs(cols[f"U{i}_V"])) <= 1e-12
        assert np.max(np.abs(cols[f"minU_U{i}_V"])) <= 1e-12
    assert round(K_E * 2 / SI_R, 4) == 1.4568
    np.testing.assert_allclose(cols["P_el_W"], 0.0, atol=1e-12)
    # ERRATA S12's SI robot (R = 50 mm): 40 rad/s, 0.2914 V.
    np.testing.assert_allclose(cols["dcx16s_robot_U2_V"], K_E * 2 / R_A, rtol=1e-12)
    assert round(float(cols["dcx16s_robot_U2_V"][0]), 4) == 0.2914
    text = _text(out, S25_SECTIONS["fig2_13"])
    assert "max |M_i| = 0 N·m, exactly" in text and "no friction" in text
    assert "U = (0, 1.4568, 1.4568, 0) V" in text and "U2 = U3 = 0.2914 V" in text


def test_x_equals_y_equals_t_variants_need_torque(out):
    """x = y = t with ψ = 0.5 t: M1 = M4 = (2J ψ̇/R) cos ψ, M2 = M3 = −(2J ψ̇/R) sin ψ (the
    wheels' spin inertia, ERRATA S2). x = y = t²/2: M2 = M3 = R m_eff/2, M1 = M4 = 0, and
    U2 = U3 = M/C_u + k_e 2t/R (m_eff = m + 4J/R² = 0.92 kg on the thesis preset)."""
    cols = read_timeseries_csv(out / "fig2_13.csv")
    t = cols["t_s"]
    psi = 0.5 * t
    np.testing.assert_allclose(cols["turning_psi_rad"], psi, rtol=1e-15, atol=0)
    amp = 2 * SI_J * 0.5 / SI_R  # 1e-4 N·m
    for i, expected in ((1, amp * np.cos(psi)), (2, -amp * np.sin(psi)), (3, -amp * np.sin(psi))):
        np.testing.assert_allclose(cols[f"turning_M{i}_Nm"], expected, rtol=0, atol=EXACT * amp)
    np.testing.assert_allclose(cols["turning_M4_Nm"], amp * np.cos(psi), rtol=0, atol=EXACT * amp)
    m_eff = SI_M + 4 * SI_J / SI_R**2
    assert m_eff == pytest.approx(0.92, rel=1e-15)
    M = SI_R * m_eff / 2
    for i in (2, 3):
        np.testing.assert_allclose(cols[f"accelerating_M{i}_Nm"], M, rtol=EXACT)
        U = M / C_U + K_E * 2 * t / SI_R
        np.testing.assert_allclose(cols[f"accelerating_U{i}_V"], U, rtol=EXACT)
        np.testing.assert_allclose(cols[f"accelerating_minU_U{i}_V"], U, rtol=EXACT)
    for i in (1, 4):
        assert np.max(np.abs(cols[f"accelerating_M{i}_Nm"])) <= EXACT * M
    text = _text(out, S25_SECTIONS["fig2_13"])
    assert f"U2 = U3 = M/C_u + k_e·2t/R = {M / C_U:.5g} + {2 * K_E / SI_R:.5g}·t V" in text
    assert f"t = {(6.0 - M / C_U) / (2 * K_E / SI_R):.4g} s" in text  # 6 V reached


def _closed_form_a18(t, yaw: float):
    """(A18) for x = cos 2t, y = sin t, ψ = yaw·sin t on the thesis preset, the derivatives
    written out by hand: thesis §2.5 with ERRATA S4 (double dots) and S5 (the C corrected)."""
    robot = preset("thesis")
    w = robot.wheels[0]
    R, l, d = w.radius, w.x, w.y
    m, J = robot.body.mass + 4 * w.mass, w.inertia_axle
    Jc = robot.body.inertia + 4 * w.inertia_vertical + 4 * w.mass * (l**2 + d**2)  # S1
    xd, xdd = -2 * np.sin(2 * t), -4 * np.cos(2 * t)
    yd, ydd = np.cos(t), -np.sin(t)
    psi, psd, psdd = yaw * np.sin(t), yaw * np.cos(t), -yaw * np.sin(t)
    k = 4 * J / R**2
    X = xdd * (m + k) + k * yd * psd
    Y = ydd * (m + k) - k * xd * psd
    c, s = np.cos(psi + np.pi / 4), np.sin(psi + np.pi / 4)
    A = R * math.sqrt(2) / 2 * (X * c + Y * s)
    B = R * math.sqrt(2) / 2 * (X * s - Y * c)
    C = R / (l + d) * psdd * (Jc + 4 * J * (l + d) ** 2 / R**2)
    return np.stack([B / 2 - C / 4, A / 2 + C / 4, A / 2 - C / 4, B / 2 + C / 4], axis=1)


def test_fig_2_12_min_norm_is_the_corrected_closed_form(out):
    """ERRATA S6: M1 = B/2 − C/4, M2 = A/2 + C/4, M3 = A/2 − C/4, M4 = B/2 + C/4 (A, B, C
    corrected by S4, S5) is the minimum-norm allocation; to round-off, ≤ 1e-12 of the peak."""
    cols = read_timeseries_csv(out / "fig2_12.csv")
    t = cols["t_s"]
    assert t.size == 629 and t[-1] == pytest.approx(2 * np.pi, rel=1e-15)
    for prefix, yaw in (("", 0.0), ("yaw_", 0.3)):
        expected = _closed_form_a18(t, yaw)
        M = np.column_stack([cols[f"{prefix}M{i}_Nm"] for i in range(1, 5)])
        peak = np.max(np.abs(expected))
        assert peak > 0.01  # 11.5 mN·m, 13.1 mN·m
        np.testing.assert_allclose(M, expected, rtol=0, atol=EXACT * peak)
        assert np.max(np.abs(M - expected)) <= 1e-12  # the absolute bound, N·m
        shown = np.column_stack([cols[f"{prefix}closed_form_M{i}_Nm"] for i in range(1, 5)])
        np.testing.assert_allclose(shown, expected, rtol=0, atol=EXACT * peak)
    text = _text(out, S25_SECTIONS["fig2_12"])
    assert "is exactly the minimum-norm allocation" in text
    assert "the largest difference over the run is " in text and "ERRATA S11" in text


def test_fig_2_14_min_voltage_is_the_motor_model_of_the_min_torques(out):
    """ERRATA S9: argmin ΣU² = (argmin ΣM²/(ηN) + C_v N φ̇)/C_u (N = 1, η = 1 here)."""
    cols = read_timeseries_csv(out / "fig2_12.csv")
    U = np.column_stack([cols[f"minU_U{i}_V"] for i in range(1, 5)])
    M = np.column_stack([cols[f"M{i}_Nm"] for i in range(1, 5)])
    rates = np.column_stack([cols[f"phidot{i}_rad_s"] for i in range(1, 5)])
    expected = (M + C_V * rates) / C_U
    np.testing.assert_allclose(U, expected, rtol=0, atol=EXACT * np.max(np.abs(expected)))
    assert np.max(np.abs(U)) == pytest.approx(6.862, abs=5e-4)  # 14.4 % over the 6 V nominal
    # Currents I = M/k_t (k_t = k_e), copper loss and energy: E − copper = W (S8).
    np.testing.assert_allclose(cols["I1_A"], M[:, 0] / K_E, rtol=0, atol=1e-12)
    e_el, e_cu, work = (
        cols[k][-1] for k in ("electrical_energy_J", "copper_energy_J", "input_work_J")
    )
    assert e_el == pytest.approx(88.658, rel=1e-4)
    assert abs(e_el - e_cu - work) <= 1e-9 * e_el and abs(work) <= 1e-9 * e_el
    # The closed loop, torque and voltage drive: feed-forward tracking to round-off.
    for drive in ("torque", "voltage"):
        err = cols[f"closed_loop_{drive}_position_error_m"]
        assert err[0] == 0.0 and np.max(err) <= 1e-10  # path 9.29 m; measured 2e-13 m
    text = _text(out, S25_SECTIONS["fig2_12"])
    assert "torque drive: max position error" in text and "voltage drive" in text


def test_energy_section_compares_the_allocations(out, page):
    """compare_allocations on Fig 2.12: every allocation meets the same dynamics and costs
    exactly |z|² more ΣM² than min-norm; the preload z₀ w/|w| adds R_a/k_t² z₀² per second."""
    cols = read_timeseries_csv(out / "allocation_energy.csv")
    side = read_sidecar(out / "allocation_energy.csv")
    t = cols["t_s"]
    rows = {r["name"]: r for r in side["allocations"]}
    assert list(rows) == [
        "min-norm",
        "proportional",
        "min-voltage",
        "min-max",
        "idle-wheel",
        "preload",
    ]
    r_a = K_E / C_U
    for name, row in rows.items():
        slug = name.replace("-", "_")
        copper = simpson(cols[f"{slug}_copper_loss_W"], x=t)
        assert copper == pytest.approx(row["copper_energy_J"], rel=1e-9)
        M = np.column_stack([cols[f"{slug}_M{i}_Nm"] for i in range(1, 5)])
        np.testing.assert_allclose(
            cols[f"{slug}_copper_loss_W"], r_a / K_E**2 * np.sum(M**2, 1), rtol=1e-12
        )
        assert row["copper_energy_J"] >= rows["min-norm"]["copper_energy_J"] * (1 - 1e-12)
        assert row["dynamics_residual"] < 1e-10
    z = cols["preload_M1_Nm"] - cols["min_norm_M1_Nm"]  # z₀/2 on each wheel, constant
    np.testing.assert_allclose(z, z[0], rtol=1e-12)
    extra = rows["preload"]["copper_energy_J"] - rows["min-norm"]["copper_energy_J"]
    assert extra == pytest.approx(r_a / K_E**2 * (2 * z[0]) ** 2 * 2 * np.pi, rel=1e-9)
    assert rows["idle-wheel"]["copper_energy_J"] == pytest.approx(
        2 * rows["min-norm"]["copper_energy_J"], rel=1e-6
    )
    for name in rows:
        assert name in page.cells
    text = _text(out, S25_SECTIONS["allocation_energy"])
    assert f"saves {extra:.5g} J" in text and "ERRATA S8" in text


def test_feasibility_section_states_k_and_the_duration(out):
    """The DCX 16 S at 6 V on 100 mm wheels, x = cos 2t, y = sin t: infeasible everywhere,
    171.43 V at t = π/2; time_scaling recomputed here gives the k and duration the page shows;
    no gear ratio 1…60 makes the original speed feasible, and the power bound says why."""
    cols = read_timeseries_csv(out / "feasibility.csv")
    t = cols["t_s"]
    text = _text(out, S25_SECTIONS["feasibility"])
    limits = ActuatorLimits()
    res = time_scaling(dcx16s_robot_for_test(), thesis_lissajous(), t, limits=limits)
    assert res.k == pytest.approx(5.3454, abs=1e-4)
    assert f"the smallest feasible slow-down is k = {res.k:.5g}" in text
    assert f"becomes {res.duration:.5g} s" in text
    np.testing.assert_allclose(res.duration, res.k * 2 * np.pi, rtol=1e-12)
    side = read_sidecar(out / "feasibility.csv")
    assert side["time_scaling"]["k"] == pytest.approx(res.k, rel=1e-9)
    np.testing.assert_allclose(cols["scaled_t_s"], res.k * t, rtol=1e-9)
    assert np.max(np.abs([cols[f"scaled_U{i}_V"] for i in range(1, 5)])) <= 6.0 * (1 + 1e-9)
    # Before scaling: every sample over the limit; the peak at t = π/2 (at rest) is
    # M/C_u with M = R m_eff (ẍ − ÿ)/4 = 0.05 · 4.8 · 5/4 N·m.
    assert not np.any(cols["feasible"])
    peak = np.max(np.abs([cols[f"U{i}_V"] for i in range(1, 5)]))
    assert peak == pytest.approx(R_A * 4.8 * 5 / 4 / C_U, rel=1e-9)  # 171.43 V
    assert "|U| = 171.43 V" in text and "infeasible at 629 of 629 samples" in text
    # Gear ratios: none gives k = 1; the best is the one the page names.
    ks = {
        n: time_scaling(dcx16s_robot_for_test(n), thesis_lissajous(), t, limits=limits).k
        for n in demo_module.GEAR_RATIOS
    }
    assert min(ks.values()) > 1.0
    best = min(ks, key=ks.get)
    assert best == side["gear_scan"]["best_gear_ratio"] == 17
    assert f"The least slow-down is k = {ks[best]:.5g} at N = {best}" in text
    # The power bound: Σ M φ̇ = bᵀν ≤ 4 U²/(4 R_a), and it scales as 1/k³ under slowing down.
    r_a = K_E / C_U
    k_bound = (np.max(cols["P_mech_W"]) / (4 * 6.0**2 / (4 * r_a))) ** (1 / 3)
    assert all(k >= k_bound for k in ks.values())
    assert f"k ≥ ({np.max(cols['P_mech_W']):.4g}/" in text


# -- thesis §2.6: the robot towing a trailer ---------------------------------------------------

#: ERRATA TR3 (tests/trailers/test_articulated.py): scenario 1, known {1, 2, 3, 5}, φ̇5 = 0.05 t,
#: β0 = 0.4, θ0 = 0.1 meets β − θ = −90° at t* = 9.78413919 s.
T_STAR = 9.78413919
#: ERRATA TR11, the demo's trailer: rod, half track, wheel radius [m]; rollers ±45°.
L_ROD, P_HALF, R_T = 0.3, 0.1, 0.0645
#: The towed start of Figs 2.16–2.18, θ0 [rad] (the demo's choice).
THETA0 = 0.5


class _Tables(HTMLParser):
    """The tables of some HTML: caption, header, rows of cells and the marked cells."""

    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.tables: list[dict] = []
        self._tag: str | None = None
        self._text = ""
        self._marked = False
        self._row: list[str] = []

    def handle_starttag(self, tag, attrs):
        if tag == "table":
            self.tables.append({"caption": "", "header": [], "rows": [], "marked": set()})
        elif tag == "tr":
            self._row = []
        elif tag in ("caption", "th", "td"):
            self._tag, self._text = tag, ""
            self._marked = "marked" in (dict(attrs).get("class") or "").split()

    def handle_endtag(self, tag):
        table = self.tables[-1] if self.tables else None
        if tag == self._tag and table is not None:
            text = self._text.strip()
            if tag == "caption":
                table["caption"] = text
            elif tag == "th":
                table["header"].append(text)
            else:
                if self._marked:
                    table["marked"].add((len(table["rows"]), len(self._row)))
                self._row.append(text)
            self._tag = None
        elif tag == "tr" and table is not None and self._row:
            table["rows"].append(self._row)

    def handle_data(self, data):
        if self._tag:
            self._text += data


def _tables(out, start: str) -> list[dict]:
    parser = _Tables()
    parser.feed(_section(out, start))
    parser.close()
    return parser.tables


@pytest.mark.parametrize("key", list(S26_SECTIONS))
def test_section_2_6_has_its_figure(out, key):
    body = _section(out, S26_SECTIONS[key])
    assert _static_pngs(body) == [f"{key}.png"]
    assert (out / f"{key}.png").read_bytes().startswith(_PNG)
    assert f'href="{key}.csv"' in body


def test_towed_straight_csv_follows_the_closed_form(out):
    """Figs 2.16–2.18, ERRATA TR4: φ̇1..3 = 0.5 t drive G along x = R t²/4 and the trailer
    obeys tan(θ/2) = tan(θ0/2) e^(−x_G/l) (docs/theory/trailers.md (T13)) — exact, so the
    report's 1e-9 relative promise is the tolerance."""
    cols = read_timeseries_csv(out / "fig2_16.csv")
    t, x, theta = cols["t_s"], cols["x_m"], cols["theta_rad"]
    np.testing.assert_allclose(x, R * t**2 / 4, rtol=CLOSED_FORM, atol=0)
    towed = 2 * np.arctan(math.tan(THETA0 / 2) * np.exp(-x / L_ROD))
    np.testing.assert_allclose(theta, towed, rtol=CLOSED_FORM, atol=0)
    assert theta[-1] == pytest.approx(0.2210379, abs=1e-7)  # ERRATA TR4: 0.221
    # T = G − l e1(θ) (hitch at G, joint at T).
    np.testing.assert_allclose(cols["xT_m"], x - L_ROD * np.cos(theta), rtol=0, atol=1e-15)
    np.testing.assert_allclose(cols["yT_m"], -L_ROD * np.sin(theta), rtol=0, atol=1e-15)
    # Rolling rows with θ̇ = −ẋ sin θ / l: φ̇5,6 = ẋ (cos θ ± (p/l) sin θ) / R_t.
    xd = cols["xdot_m_s"]
    for k, sign in ((5, 1), (6, -1)):
        rate = xd * (np.cos(theta) + sign * P_HALF / L_ROD * np.sin(theta)) / R_T
        np.testing.assert_allclose(cols[f"phidot{k}_rad_s"], rate, rtol=0, atol=1e-12)
    side = read_sidecar(out / "fig2_16.csv")
    assert side["inputs"]["theta0_rad"] == THETA0 and side["inputs"]["known_wheels"] == [1, 2, 3]
    assert side["trailer"]["trailer"]["rod_length_m"] == L_ROD


def test_the_printed_lateral_row_pushes_the_trailer_away(out):
    """ERRATA TR4: with +l the trailer obeys tan(θ/2) = tan(θ0/2) e^(+x_G/l) and swings out."""
    cols = read_timeseries_csv(out / "fig2_16.csv")
    x, theta = cols["printed_x_m"], cols["printed_theta_rad"]
    # The robot does not feel the trailer (the steps differ: the trailer's state sets them).
    np.testing.assert_allclose(x, R * cols["t_s"] ** 2 / 4, rtol=CLOSED_FORM, atol=0)
    assert np.all(np.diff(theta) > 0)
    pushed = 2 * np.arctan(math.tan(THETA0 / 2) * np.exp(+x / L_ROD))
    np.testing.assert_allclose(theta, pushed, rtol=CLOSED_FORM, atol=0)
    assert theta[-1] == pytest.approx(1.0624082, abs=1e-7)  # ERRATA TR4: 1.06
    text = _text(out, S26_SECTIONS["fig2_16"])
    assert "θ(10 s) = 1.06241 rad" in text and "instead of 0.221038 rad" in text


def test_singularity_section_reports_the_time_and_the_message(out):
    text = _text(out, S26_SECTIONS["trailer_singularity"])
    found = re.search(r"So t\* = ([0-9.]+) s", text)
    assert found is not None
    assert abs(float(found.group(1)) - T_STAR) <= 1e-6
    # mecanum's own message, verbatim (SingularConfigurationError).
    assert "t = 9.78413919 s: the motion reaches a singular configuration" in text
    assert "β − θ = -90°" in text and "known wheels {1, 2, 3, 5} no longer determine it" in text
    cols = read_timeseries_csv(out / "trailer_singularity.csv")
    gamma = cols["beta_minus_theta_rad"]
    np.testing.assert_array_equal(gamma, cols["beta_rad"] - cols["theta_rad"])
    assert np.all(np.diff(gamma) < 0)
    assert T_STAR - cols["t_s"][-1] == pytest.approx(1e-6, abs=1e-8)
    # At 1 µs before the fold, cos(β − θ) ≈ 1.14 √(t* − t): β − θ is 0.065° from −90°.
    assert gamma[-1] == pytest.approx(-math.pi / 2, abs=2e-3)
    side = read_sidecar(out / "trailer_singularity.csv")
    assert abs(side["singular_configuration"]["t_star_s"] - T_STAR) <= 1e-6


def test_dof_table_reads_4_3_5_4(out):
    """The model's DOF from the rank, the thesis' counts beside them, and TR10."""
    tables = _tables(out, S26_SECTIONS["trailer_matrices"])
    dof = next(t for t in tables if t["caption"].startswith("Degrees of freedom"))
    column = {h: [row[j] for row in dof["rows"]] for j, h in enumerate(dof["header"])}
    assert column["scenario"] == ["1", "2", "3", "4"]
    assert column["DOF (model)"] == ["4", "3", "5", "4"]
    assert column["DOF (thesis)"] == ["4", "3", "5", "4"]
    assert column["trailer wheel rates needed"] == ["1", "0", "2", "1"]  # TR10
    assert column["known sets of DOF wheels (model)"][0].startswith("15: 0 always, 14 except")
    side = read_sidecar(out / "trailer_matrices.csv")
    assert side["dof"] == {"scenario_1": 4, "scenario_2": 3, "scenario_3": 5, "scenario_4": 4}


def _marked(table) -> set[tuple[str, str]]:
    return {(table["rows"][i][1], table["header"][j]) for i, j in table["marked"]}


def test_matrix_tables_mark_where_the_printed_rows_differ(out):
    """At ψ = 0.3, β = 0.9, θ = 0.2 rad: the marked cells are exactly the errata's entries."""
    tables = _tables(out, S26_SECTIONS["trailer_matrices"])
    by = {int(t["caption"].split()[1]): t for t in tables if t["caption"].startswith("Scenario ")}
    rhs = "× φ̇_k on the right"
    assert _marked(by[1]) == {("printed: scalar equation (line 819)", "β̇")}  # TR1
    assert _marked(by[2]) == {("printed: matrix, row 7 (lines 866, 870)", "θ̇")}  # TR4
    assert _marked(by[3]) == {  # TR6, TR7
        ("printed: matrix, row 5 (line 899)", "θ̇"),
        ("printed: matrix, row 5 (line 899)", rhs),
        ("printed: scalar equation (line 893), ẋ_G for ẋ_O5", rhs),
        ("printed: matrix, row 6 (line 899)", "β̇"),
        ("printed: matrix, row 6 (line 899)", "θ̇"),
        ("printed: matrix, row 6 (line 899)", rhs),
        ("printed: scalar equation (line 895), ẋ_G for ẋ_O6", "β̇"),
        ("printed: scalar equation (line 895), ẋ_G for ẋ_O6", "θ̇"),
        ("printed: scalar equation (line 895), ẋ_G for ẋ_O6", rhs),
    }
    assert _marked(by[4]) == {  # TR9: the matrix is right; its scalar equations use R
        ("printed: scalar equation (line 909), ẋ_G for ẋ_O5", rhs),
        ("printed: scalar equation (line 911), ẋ_G for ẋ_O6", rhs),
    }
    robot = next(t for t in tables if t["caption"].startswith("Rows 1–4"))
    assert not robot["marked"]
    # The cells' numbers, computed here: l sin(β − θ) = 0.3 sin 0.7, and the lateral −l.
    cells = {(row[1], h): row[j] for row in by[1]["rows"] for j, h in enumerate(by[1]["header"])}
    assert cells[("printed: scalar equation (line 819)", "β̇")] == (
        f"−l sin(β − θ) = {-L_ROD * math.sin(0.7):.5g}"
    )
    lateral = next(row for row in by[2]["rows"] if row[0].startswith("wheel 5 no side slip"))
    assert lateral[1] == "model (T7)" and lateral[5] == "−l = -0.3"


def test_determinant_sweeps(out):
    """det A_U of the thesis' known sets (docs/theory/trailers.md §4), model and printed."""
    cols = read_timeseries_csv(out / "trailer_matrices.csv")
    a = cols["angle_rad"]
    exact = dict(rtol=0, atol=1e-12)  # normalised determinants of 7 × 7 blocks, κ ≲ 1e3
    # Scenario 1, {1, 2, 3, 5}: det ∝ cos(β − θ); printed the same.
    np.testing.assert_allclose(np.abs(cols["s1_det_model_normalised"]), np.abs(np.cos(a)), **exact)
    np.testing.assert_allclose(
        cols["s1_det_printed_normalised"], cols["s1_det_model_normalised"], **exact
    )
    # Scenario 3, {1, 2, 3, 5, 6}: det ∝ sin(β − θ) (TR8); the printed rows never solve.
    np.testing.assert_allclose(np.abs(cols["s3_det_model_normalised"]), np.abs(np.sin(a)), **exact)
    assert np.max(np.abs(cols["s3_det_printed_normalised"])) < 1e-9
    # Scenario 4, {1, 2, 3, 6}: constant, l cos δ6 + p sin δ6 ≠ 0 (TR9); printed the same.
    assert np.ptp(cols["s4_det_model_normalised"]) < 1e-12
    np.testing.assert_allclose(
        cols["s4_det_printed_normalised"], cols["s4_det_model_normalised"], **exact
    )
    # Scenario 2, {1, 2, 5}: singular at ψ − θ = −atan(p/l) (TR5); +l mirrors it.
    sweeps = read_sidecar(out / "trailer_matrices.csv")["sweeps"]["scenario_2"]
    at = math.atan(P_HALF / L_ROD)
    for zeros, expect in (
        (sweeps["zeros_model_rad"], [-at, math.pi - at]),
        (sweeps["zeros_printed_rad"], [at - math.pi, at]),
    ):
        np.testing.assert_allclose(sorted(zeros), expect, rtol=0, atol=1e-12)


def test_scenario_4_follows_row_6(out):
    """Figs 2.19–2.21: φ̇6 = 0.05 t given; θ from an independent integration of row 6 in
    s = x_G, dθ/ds = (a − sin(θ + δ6))/k6 (the demo uses the closed form of the same ODE)."""
    from scipy.integrate import solve_ivp

    cols = read_timeseries_csv(out / "fig2_19.csv")
    t, theta = cols["t_s"], cols["theta_rad"]
    np.testing.assert_allclose(cols["phidot6_rad_s"], 0.05 * t, rtol=1e-15, atol=0)
    phi4 = cols["phidot1_rad_s"] + cols["phidot2_rad_s"] - cols["phidot3_rad_s"]
    np.testing.assert_allclose(cols["phidot4_rad_s"], phi4, rtol=0, atol=1e-12)  # Fig 2.21
    d6 = -math.pi / 4
    a = 2 * 0.05 * R_T * math.sin(d6) / R
    k6 = L_ROD * math.cos(d6) + P_HALF * math.sin(d6)
    sol = solve_ivp(
        lambda s, th: (a - np.sin(th + d6)) / k6,
        (0.0, cols["x_m"][-1]),
        [0.0],
        method="DOP853",
        rtol=1e-13,
        atol=1e-15,
    )
    assert theta[-1] == pytest.approx(sol.y[0, -1], rel=CLOSED_FORM)
    assert np.all(np.diff(theta) > 0) and theta[-1] < math.asin(a) - d6  # below the crab angle
    np.testing.assert_allclose(cols["theta_closed_form_rad"], theta, rtol=0, atol=1e-10)


# -- writing -----------------------------------------------------------------------------------


#: What the writing tests' figures render to: a PNG signature, no pixels.
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@pytest.fixture
def kinematics_only(monkeypatch):
    """build_demo computes §2.2–2.3 only (the other stages announce themselves and add
    nothing) and renders no figure's pixels (each PNG is its signature): what the writing
    tests check does not depend on which sections the report has nor on what its figures
    look like, and the whole build costs ~7× as much (the PNGs of §2.2–2.3 alone as much
    again as their runs). The figures themselves are checked on the session's build."""
    for name in ("dynamics", "allocation", "trailers", "towing", "planning"):
        monkeypatch.setattr(getattr(demo_module, name), "pieces", lambda *a, **k: [])
    monkeypatch.setattr(demo_module.kinematics, "figure_png", lambda fig, dpi: PNG_SIGNATURE)


def test_a_failed_write_leaves_no_report(tmp_path, monkeypatch, kinematics_only):
    def fail(files):
        raise OSError("disk full")

    monkeypatch.setattr(demo_module, "write_together", fail)
    with pytest.raises(OSError, match="disk full"):
        build_demo(tmp_path / "new", dt=1.0, dpi=20, workers=1)
    assert not (tmp_path / "new" / "report.html").exists()
    assert not [p for p in (tmp_path / "new").iterdir() if p.suffix in (".png", ".tmp")]


def test_a_failed_computation_writes_nothing(tmp_path, monkeypatch):
    def fail(*args, **kwargs):
        raise RuntimeError("integrator failure")

    monkeypatch.setattr(kinematics_sections, "simulate_forward", fail)
    with pytest.raises(RuntimeError):
        build_demo(tmp_path / "new", dt=1.0, dpi=20, workers=1)
    assert not (tmp_path / "new").exists()


def test_rebuilding_replaces_the_files(tmp_path, out, kinematics_only):
    target = tmp_path / "again"
    shutil.copytree(out, target)
    before = (target / "fig2_4.csv").read_bytes()
    stages: list[str] = []
    built = build_demo(target, dt=1.0, dpi=20, progress=stages.append, workers=1)
    assert built == target / "report.html"
    assert tuple(stages) == STAGES  # each stage announced once, in order
    assert (target / "fig2_4.csv").read_bytes() != before  # dt = 1 s: other rows
    assert read_timeseries_csv(target / "fig2_4.csv")["t_s"].size == 11
    names = sorted(p.name for p in target.iterdir())
    assert names == sorted(
        ["report.html"]
        + [f"{k}.png" for k in KEYS]
        + [f"{k}.csv" for k in KEYS]
        + [f"{k}.csv.json" for k in KEYS]
    )
    json.loads((target / "fig2_4.csv.json").read_text(encoding="utf-8"))


def _stub_stages(monkeypatch, *calls):
    """Let build_demo's stages be ``calls`` (of tests/report/demo_stubs.py)."""
    monkeypatch.setattr(demo_module, "_stage_calls", lambda robot, dt, dpi: calls)


def test_the_stages_run_in_other_processes_and_come_back_in_order(monkeypatch):
    import os

    import demo_stubs

    names = [f"s{k}" for k in range(len(STAGES) - 1)]
    _stub_stages(monkeypatch, *[(demo_stubs.stage, (n,), k) for k, n in enumerate(names)])
    stages: list[str] = []
    robot, pieces = demo_module._compute(1.0, 20, stages.append, 2)
    assert robot == preset("thesis")
    assert [name for name, _ in pieces] == names  # submitted longest first, returned in order
    assert tuple(stages) == STAGES[:-1]
    processes = {pid for _, pid in pieces}
    assert os.getpid() not in processes and 1 <= len(processes) <= 2


def test_a_stage_that_fails_in_its_process_fails_the_build(monkeypatch, tmp_path):
    import demo_stubs

    calls = [(demo_stubs.stage, (f"s{k}",), 1.0) for k in range(len(STAGES) - 1)]
    calls[2] = (demo_stubs.failing, ("s2",), 1.0)
    _stub_stages(monkeypatch, *calls)
    with pytest.raises(RuntimeError, match="stage s2 failed"):
        build_demo(tmp_path / "new", dt=1.0, dpi=20, workers=2)
    assert not (tmp_path / "new").exists()


#: Machines where no pool of processes can start, each made real in a fresh interpreter
#: before the demo runs there, as (code run before mecanum is imported, code run after): a
#: Python built without named semaphores (its _multiprocessing has no SemLock, so
#: concurrent.futures refuses the pool with NotImplementedError), and a process with no file
#: descriptors to spare (the pool's pipes fail with EMFILE).
_NO_POOL = {
    "no sem_open": ("""
import _multiprocessing, types
built = types.ModuleType("_multiprocessing")
built.__dict__.update({k: v for k, v in vars(_multiprocessing).items()
                       if k not in ("SemLock", "sem_unlink")})
sys.modules["_multiprocessing"] = built
""", ""),
    "no file descriptors": ("", """
import resource
spare = len(os.listdir("/proc/self/fd"))  # those open now, and the listing's own: one spare
resource.setrlimit(resource.RLIMIT_NOFILE, (spare, resource.getrlimit(resource.RLIMIT_NOFILE)[1]))
"""),
}  # fmt: skip


@pytest.mark.parametrize("machine", sorted(_NO_POOL))
def test_the_stages_run_here_where_no_pool_can_start(machine):
    import os
    import subprocess
    import sys

    if machine == "no file descriptors" and not os.path.isdir("/proc/self/fd"):
        pytest.skip("counts the open descriptors in /proc")
    before, after = _NO_POOL[machine]
    script = f"""
import json, os, sys
{before}
sys.path.insert(0, {str(Path(__file__).parent)!r})
import demo_stubs
from mecanum.report import demo
calls = [(demo_stubs.stage, (f"s{{k}}",), float(k)) for k in range(len(demo.STAGES) - 1)]
demo._stage_calls = lambda robot, dt, dpi: calls
{after}
refused = demo._submitted(calls, 2) is None
robot, pieces = demo._compute(1.0, 20, lambda stage: None, 2)
print(json.dumps({{"refused": refused, "names": [n for n, _ in pieces],
                  "processes": sorted({{p for _, p in pieces}}), "here": os.getpid()}}))
"""
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=120, check=False)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out["refused"]  # the pool could not start there
    assert out["names"] == [f"s{k}" for k in range(len(STAGES) - 1)]
    assert out["processes"] == [out["here"]]


def test_workers_below_one_are_refused(tmp_path):
    with pytest.raises(ValueError, match="workers must be >= 1, got 0"):
        build_demo(tmp_path / "new", workers=0)
    assert not (tmp_path / "new").exists()


# -- the page builder ------------------------------------------------------------------------


def _png() -> bytes:
    from mecanum.plotting import figure_png, new_figure

    return figure_png(new_figure(figsize=(1, 1)), dpi=10)


def test_report_escapes_all_text():
    r = Report("<b>title</b>", subtitle="a & b", footer="<i>")
    r.add_section(
        "<script>alert(1)</script>",
        ['x < y and "quoted"'],
        figures=[ReportFigure(_png(), caption="<img src=x>", alt='" onload="')],
        tables=[ReportTable(["<th>"], [["<td>"]], caption="<c>")],
    )
    page = r.render()
    for raw in ["<script>", "<b>title", "<img src=x>", '" onload="', "<th><th>", "<i>"]:
        assert raw not in page
    assert "&lt;script&gt;alert(1)&lt;/script&gt;" in page
    assert "x &lt; y and &quot;quoted&quot;" in page


def test_report_sections_append_and_anchors_are_unique():
    r = Report("t")
    a = r.add_section("Dynamics")
    b = r.add_section("Dynamics")
    assert (a.anchor, b.anchor) == ("dynamics", "dynamics-2")
    assert [s.title for s in r.sections] == ["Dynamics", "Dynamics"]
    page = r.render()
    assert page.count("<section") == 2 and 'href="#dynamics-2"' in page


def test_report_refuses_external_links_and_bad_images():
    r = Report("t")
    with pytest.raises(ValueError, match="relative"):
        r.add_section("s", files=[("x", "https://example.org/x.csv")])
    with pytest.raises(ValueError, match="relative"):
        r.add_section("s", files=[("x", "/etc/passwd")])
    with pytest.raises(ValueError, match="PNG"):
        ReportFigure(b"GIF89a", "c")
    with pytest.raises(ValueError, match="cells"):
        ReportTable(["a", "b"], [["1"]])


def test_report_tables_mark_cells():
    table = ReportTable(["a", "b"], [["1", "x"], ["2", "y"]], marked=[(1, 0), (0, 1)])
    html_text = table.render()
    assert html_text.count("marked") == 2
    assert '<td class="num marked">2</td>' in html_text and '<td class="marked">x</td>' in html_text
    assert '<td class="num">1</td>' in html_text
    with pytest.raises(ValueError, match=r"marked cells \[\(2, 0\)\] are outside"):
        ReportTable(["a"], [["1"]], marked=[(2, 0)])


def test_report_write_is_atomic(tmp_path):
    r = Report("t")
    r.add_section("s", ["p"])
    p = r.write(tmp_path / "r.html")
    assert p.read_text(encoding="utf-8") == r.render()
    assert [f.name for f in tmp_path.iterdir()] == ["r.html"]


# -- beyond the thesis: the dynamic towing example -----------------------------------------------

TOWING_TITLE = "A dynamic towing example: where does the trailer go?"


def test_towing_section_has_its_figure(out):
    body = _section(out, TOWING_TITLE)
    assert _static_pngs(body) == ["towing.png"]
    assert (out / "towing.png").read_bytes().startswith(_PNG)
    assert 'href="towing.csv"' in body


def test_towing_csv_keeps_its_power_balance(out):
    cols = read_timeseries_csv(out / "towing.csv")
    side = read_sidecar(out / "towing.csv")
    assert side["checks"]["power_balance_error"] < POWER_BALANCE_CORRECT
    # The balance T(t) − T(0) = W − D holds in the written columns too.
    kinetic = cols["kinetic_energy_J"] - cols["kinetic_energy_J"][0]
    residual = kinetic - cols["input_work_J"] + cols["dissipated_energy_J"]
    scale = max(np.max(np.abs(kinetic)), np.max(np.abs(cols["input_work_J"])))
    assert np.max(np.abs(residual)) / scale < POWER_BALANCE_CORRECT


def test_towing_states_the_swept_width_recomputed_here(out):
    from types import SimpleNamespace

    from mecanum.report.sections import towing
    from mecanum.studies.towing import swept_path

    cols = read_timeseries_csv(out / "towing.csv")
    side = read_sidecar(out / "towing.csv")
    keep = cols["t_s"] >= side["swept_path"]["t_from_s"] - 1e-9
    run = SimpleNamespace(
        t=cols["t_s"][keep],
        pose=np.column_stack([cols[k][keep] for k in ("x_m", "y_m", "psi_rad")]),
        beta=cols["beta_rad"][keep],
        theta=cols["theta_rad"][keep],
        trailer_centre=np.column_stack([cols["xT_m"][keep], cols["yT_m"][keep]]),
    )
    swept = swept_path(preset("thesis"), towing.towing_trailer(towing.DRAWBAR), run)
    text = _text(out, TOWING_TITLE)
    assert f"The largest width, {swept.max_width:.4g} m," in text
    assert swept.max_width == pytest.approx(side["swept_path"]["max_width_m"], rel=1e-12)
    # Settled: β − θ = 22.07° (docs/theory/trailers.md §6).
    assert "settles at the hitch angle β − θ = 22.07°" in text
    assert math.degrees(cols["beta_minus_theta_rad"][-1]) == pytest.approx(22.07, abs=0.01)


def test_towing_states_the_jam_time_of_the_pin_at_the_axle_centre(out):
    text = _text(out, TOWING_TITLE)
    side = read_sidecar(out / "towing.csv")
    jam = side["pin_at_axle_centre"]["jam_time_s"]
    assert jam == pytest.approx(3.2622938, abs=1e-7)  # docs/theory/trailers.md §6: 3.262 s
    assert "the trailer jams at t = 3.2622938 s" in text
    assert "t = 3.2622938 s: the motion reaches a singular configuration" in text
