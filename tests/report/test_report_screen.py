"""What the interactive figures embed and how they are laid out (issue 17, items 14 and 15).

The demo page is under 5 MB with every element id it had before (all 18 thesis figures and
tables, each section's plots and animations); the rows a figure keeps draw every line of
the full data within a quarter pixel (checked here by interpolating the kept rows back onto
every row, independently of the selection); round-off is drawn flat with its bound; the
layout keeps titles, axis labels and legends apart; a wheel or a label has one colour.
"""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from mecanum.report import screen
from mecanum.report.html import Report, ReportFigure, ReportTable
from mecanum.report.interactive import PLOT_MAX_POINTS, InteractiveFigure, PlotSpec

#: Issue 17's bound on the demo page [bytes] (it was 16,066,085).
DEMO_MAX_BYTES = 5_000_000
#: The element ids of the demo page before issue 17, besides the thesis ids: the sections,
#: and per section its interactive plots (``--plotK``, with ``--plotK-data``) and
#: animations (``--animK``); each must still be there.
SECTION_IDS = ("the-robot-and-the-conventions", "differences", "fig-2-9", "fig-2-14",
               "fig-2-17", "fig-2-18", "fig-2-20", "fig-2-21")  # fmt: skip
PLOTS_AND_ANIMATIONS = {
    "fig-2-4": (2, 1), "fig-2-5": (2, 1), "fig-2-6": (3, 1), "fig-2-7": (2, 1),
    "fig-2-8": (2, 1), "table-2-1": (2, 0), "roller-study": (1, 0), "fig-2-10": (4, 1),
    "fig-2-11": (4, 1), "printed-vs-corrected": (5, 0), "voltage-drive": (3, 1),
    "fig-2-13": (5, 1), "fig-2-12": (5, 1), "allocation-energy": (1, 0), "feasibility": (4, 1),
    "trailer-matrices": (1, 0), "trailer-singularity": (3, 1), "fig-2-16": (6, 1),
    "fig-2-19": (4, 1), "towing": (4, 1),
}  # fmt: skip
#: A kept row set is checked by linear interpolation in screen pixels: the selection's
#: quarter pixel, plus float round-off of the pixel arithmetic.
PIXELS = screen.SCREEN_TOLERANCE_PX + 1e-9


def _ids(text: str) -> set[str]:
    return set(re.findall(r'\bid="([^"]+)"', text))


def test_demo_page_is_under_5_mb_with_every_element_of_before(demo_build):
    from mecanum.report.demo import THESIS_IDS

    path = demo_build / "report.html"
    assert path.stat().st_size < DEMO_MAX_BYTES
    ids = _ids(path.read_text(encoding="utf-8"))
    expected = {*THESIS_IDS, *SECTION_IDS, *PLOTS_AND_ANIMATIONS}
    for section, (plots, animations) in PLOTS_AND_ANIMATIONS.items():
        expected |= {f"{section}--plot{k}" for k in range(plots)}
        expected |= {f"{section}--plot{k}-data" for k in range(plots)}
        expected |= {f"{section}--anim{k}" for k in range(animations)}
    assert sorted(expected - ids) == []


def test_demo_page_embeds_no_png_and_plotly_once_gzipped(demo_build):
    text = (demo_build / "report.html").read_text(encoding="utf-8")
    assert "data:image/png" not in text
    assert text.count('window.mecanumPlotlyGzip = "') == 1


def _figure(n: int = 2001):
    t = np.linspace(0.0, 10.0, n)
    cols = {
        "t_s": t,
        "x_m": np.sin(t) + 0.01 * np.sin(40 * t),
        "y_m": np.cos(0.3 * t),
        "psi_rad": 1e-16 * np.sin(7 * t),  # round-off of a heading that is zero
        "phi1_rad": 30 * t,
        "I1_A": np.full(n, 0.6315386996904035) + 1e-16 * np.cos(t),  # constant
        "phidot1_rad_s": np.where(t < 5, 1.0, -1.0),  # a jump
    }
    panels = (
        PlotSpec("position", "t_s", ("x_m", "y_m")),
        PlotSpec("angles [rad]", "t_s", ("psi_rad", "phi1_rad")),
        PlotSpec("current", "t_s", ("I1_A",)),
        PlotSpec("rate", "t_s", ("phidot1_rad_s",)),
    )
    return InteractiveFigure("f", panels, cols), cols


def test_kept_rows_draw_every_line_within_a_quarter_pixel():
    fig, cols = _figure()
    spec, data = fig.spec()
    t_shown = np.array(json.loads(data["t_s"]))
    rows = np.searchsorted(cols["t_s"], t_shown - 1e-9)
    assert spec["rows"] == 2001 and 2 < spec["shown_rows"] < PLOT_MAX_POINTS
    assert rows[0] == 0 and rows[-1] == 2000 and np.all(np.diff(rows) > 0)
    layout = spec["layout"]
    paper_w = screen.PAGE_WIDTH_PX - layout["margin"]["l"] - layout["margin"]["r"]
    paper_h = layout["height"] - layout["margin"]["t"] - layout["margin"]["b"]
    for k, names in enumerate((("x_m", "y_m"), ("phi1_rad",), ("phidot1_rad_s",))):
        sfx = {0: "", 1: "2", 2: "4"}[k]
        xd, yd = layout[f"xaxis{sfx}"]["domain"], layout[f"yaxis{sfx}"]["domain"]
        w, h = (xd[1] - xd[0]) * paper_w, (yd[1] - yd[0]) * paper_h
        ys = np.concatenate([cols[c] for c in names])
        sy = h / (ys.max() - ys.min())
        sx = w / 10.0
        for c in names:
            px, py = cols["t_s"] * sx, cols[c] * sy
            # Each row's distance to the line the page draws through the kept rows (the
            # segment of the kept rows around it): at most the tolerance.
            seg = np.clip(
                np.searchsorted(rows, np.arange(px.size), side="right") - 1, 0, rows.size - 2
            )
            a, b = rows[seg], rows[seg + 1]
            dx, dy = px[b] - px[a], py[b] - py[a]
            u = np.clip(((px - px[a]) * dx + (py - py[a]) * dy) / (dx * dx + dy * dy), 0, 1)
            gap = np.hypot(px - px[a] - u * dx, py - py[a] - u * dy)
            assert gap.max() <= PIXELS, c


def test_roundoff_is_drawn_flat_with_its_bound():
    fig, cols = _figure()
    spec, data = fig.spec()
    traces = {t["ycol"]: t for t in spec["traces"]}
    psi = traces["psi_rad"]
    assert psi["zero_bound"] == pytest.approx(np.abs(cols["psi_rad"]).max())
    assert set(json.loads(data["psi_rad"])) == {0.0}
    assert psi["name"] == "ψ = 0 ± 1e-16"
    current = traces["I1_A"]
    assert set(json.loads(data["I1_A"])) == {float(np.median(cols["I1_A"]))}
    assert current["zero_bound"] == pytest.approx(np.ptp(cols["I1_A"]))
    # The panel of one line says what it is on its axis, and the constant with its bound.
    assert spec["layout"]["yaxis3"]["title"]["text"].startswith("I1 = 0.631539 ± ")
    # A real signal far above round-off is drawn as it is.
    assert "zero_bound" not in traces["phi1_rad"] and "zero_bound" not in traces["x_m"]


def test_a_heading_alone_is_zero_only_below_the_absolute_bound():
    t = np.linspace(0, 1, 11)
    small = {"t_s": t, "psi_rad": 1e-8 * t}  # a real 10 nrad heading, nothing to compare
    spec, _ = InteractiveFigure("f", (PlotSpec("ψ", "t_s", ("psi_rad",)),), small).spec()
    assert "zero_bound" not in spec["traces"][0]
    noise = {"t_s": t, "psi_rad": 1e-15 * np.sin(9 * t)}
    spec, _ = InteractiveFigure("f", (PlotSpec("ψ", "t_s", ("psi_rad",)),), noise).spec()
    assert spec["traces"][0]["zero_bound"] < screen.ROUNDOFF_ABS


def test_titles_axis_labels_and_legends_have_their_own_bands():
    t = np.linspace(0, 1, 5)
    cols = {"t_s": t, **{f"phidot{i}_rad_s": i * t for i in range(1, 17)}}
    cols |= {f"M{i}_Nm": -i * t for i in range(1, 17)}
    panels = (
        PlotSpec("wheel rates φ̇_i [rad/s]", "t_s", tuple(f"phidot{i}_rad_s" for i in range(1, 17))),
        PlotSpec("torques M_i [N·m]", "t_s", tuple(f"M{i}_Nm" for i in range(1, 17))),
        PlotSpec("rate 1 again", "t_s", ("phidot1_rad_s",)),
    )
    spec, _ = InteractiveFigure("f", panels, cols).spec()
    layout = spec["layout"]
    paper_h = layout["height"] - layout["margin"]["t"] - layout["margin"]["b"]
    # 16 legend entries fit beside their axes: the row is as tall as the legend.
    assert (layout["yaxis"]["domain"][1] - 0.0) * paper_h >= 16 * screen.LEGEND_ENTRY_PX
    for k, sfx in enumerate(("", "2")):
        axes = layout[f"xaxis{sfx}"]["domain"]
        legend = layout["legend" if k == 0 else f"legend{k + 1}"]
        assert legend["x"] > axes[1] and legend["xanchor"] == "left"  # beside, not over
    # The title of a panel of the second row sits above its axes, below the first row's
    # axis band: the gap between the rows is at least the title and axis-label bands.
    top_of_row2 = layout["yaxis3"]["domain"][1]
    bottom_of_row1 = layout["yaxis"]["domain"][0]
    gap_px = (bottom_of_row1 - top_of_row2) * paper_h
    assert gap_px >= screen.TITLE_PX + screen.AXIS_PX - 1e-6
    assert layout["xaxis"]["title"]["text"] == "t [s]"
    names = [t["name"] for t in spec["traces"]]
    assert names[:2] == ["φ̇1", "φ̇2"] and names[16:18] == ["M1", "M2"]
    # One colour per wheel, in every panel.
    colour = {}
    for tr in spec["traces"]:
        wheel = re.search(r"\d+", tr["ycol"])[0]
        assert colour.setdefault(wheel, tr["line"]["color"]) == tr["line"]["color"]


def test_the_same_label_has_the_same_colour_in_adjacent_panels(demo_build):
    text = (demo_build / "report.html").read_text(encoding="utf-8")
    m = re.search(r'<figure class="interactive" id="fig-2-9">.*?data-spec="([^"]+)"', text)
    spec = json.loads(re.search(rf'id="{m[1]}">(.*?)</script>', text, flags=re.S)[1])
    by_name: dict[str, set[str]] = {}
    for tr in spec["traces"]:
        # φ4 does not turn at 45° (Table 2.1): that line is drawn as zero, named so.
        label = tr["name"].split(" = 0 ± ")[0]
        by_name.setdefault(label, set()).add(tr["line"]["color"])
    assert set(by_name) == {"δ = 10°", "δ = 30°", "δ = 45°", "δ = 60°"}
    assert all(len(c) == 1 for c in by_name.values())
    assert len({next(iter(c)) for c in by_name.values()}) == 4


def test_the_summary_links_each_row_to_its_section(demo_build):
    from mecanum.report.demo import DIFFERENCES

    text = (demo_build / "report.html").read_text(encoding="utf-8")
    section = text.split('<section id="differences">', 1)[1].split("</section>", 1)[0]
    links = re.findall(r'<td><a href="#([^"]+)">', section)
    assert links == [anchor for *_, anchor in DIFFERENCES]
    assert all(f'<section id="{a}">' in text for a in links)


def test_pngs_are_inlined_only_where_asked():
    png = _png()
    t = np.linspace(0, 1, 3)
    plot = InteractiveFigure("x", (PlotSpec("x", "t_s", ("x_m",)),), {"t_s": t, "x_m": t})
    for embed, inlined in ((False, 0), (True, 1)):
        r = Report("r", embed_png=embed)
        r.add_section("s", figures=[ReportFigure(png, "cap", file="s.png")], plots=[plot])
        page = r.render()
        assert page.count("data:image/png") == inlined
        assert ('<p class="static-link">Static figure: <a href="s.png">' in page) is not embed
    # A page without interactive plots (``mecanum run``'s) shows its PNGs: nothing repeats them.
    r = Report("r")
    r.add_section("s", figures=[ReportFigure(png, "cap", file="s.png")])
    assert r.render().count("data:image/png") == 1


def test_table_links_must_be_cells_and_local():
    with pytest.raises(ValueError, match="outside"):
        ReportTable(("a",), [("1",)], links={(1, 0): "#x"})
    with pytest.raises(ValueError, match="relative"):
        ReportTable(("a",), [("1",)], links={(0, 0): "https://example.org"})


def _png() -> bytes:
    from mecanum.plotting import figure_png, new_figure

    return figure_png(new_figure(figsize=(1, 1)), dpi=10)
