"""The explorer page in a real browser: headless Chromium driven by Playwright.

A server runs on loopback in a thread; the page is loaded from it. Checked: the page loads
with no console or page errors and no failed request (plotly.js comes from the server, not
a CDN), a roller-angle edit redraws the wheel-rate plot with the rates the API gives for
the edited robot, a malformed input shows the server's message in the page while the
server goes on serving, the animation advances when played, and a screenshot is not blank;
and the rollers the animation draws lie along the roller axis of ``docs/conventions.md``
(read from the page's canvas calls, ``browser.harness.CANVAS_RECORDER``).
"""

from __future__ import annotations

import math
import threading

import numpy as np
import pytest

from browser.harness import canvas_strokes, open_page, screenshot_is_blank
from mecanum.geometry import preset
from mecanum.plotting import robot_outline
from mecanum.server import explore, make_server, preset_robot

pytestmark = pytest.mark.slow

#: How long to wait for the page to react to an edit (debounce 250 ms + a request) [ms].
#: A bound on a wait for a condition, not a timing assertion: generous for a loaded machine.
REACT_MS = 60_000
#: The canvas stroke colour of the explorer's rollers (explorer.js, as the canvas reports it).
ROLLER_STYLE = "#eeeeee"
#: Directions compared as unit vectors: the page computes the drawn points in float64 from
#: the same sines and cosines (times a pixel scale), so they agree to round-off; a mirrored
#: roller (the bug this catches) is off by sin 2δ = 1 for the thesis' ±45°.
DIRECTION = 1e-9
#: A constant heading [rad] for the roller test: the drawn axes must turn with the robot.
PSI = 0.5


def cross(a, b) -> float:
    """The z component of a × b for 2-D vectors: 0 for parallel axes."""
    return float(a[0] * b[1] - a[1] * b[0])


@pytest.fixture(scope="module")
def url():
    srv = make_server("127.0.0.1", 0)
    thread = threading.Thread(target=srv.serve_forever, daemon=True)
    thread.start()
    yield srv.url
    srv.shutdown()
    srv.server_close()


def wait_answers(page, count: int) -> None:
    page.wait_for_function(
        f"window.explorer && window.explorer.answers >= {count}", timeout=REACT_MS
    )


def plot_rates(page) -> list[list[float]]:
    return page.evaluate(
        "Array.from(document.getElementById('plot-rates').data, tr => Array.from(tr.y))"
    )


def test_explorer_in_chromium(url):
    with open_page(url) as (page, log):
        wait_answers(page, 1)
        assert page.locator("#errors").is_hidden()
        assert page.locator("#preset").input_value() == "thesis"
        assert page.locator("#plot-rates .main-svg").count() > 0  # plotly drew the plot
        before = plot_rates(page)
        revision = int(page.locator("#plot-rates").get_attribute("data-revision"))

        # Edit δ1 from 45° to 30°: the plot shows the API's rates for the edited robot.
        page.fill("#wheel-1-roller_angle_deg", "30")
        page.wait_for_function(
            f"Number(document.getElementById('plot-rates').dataset.revision) > {revision}",
            timeout=REACT_MS,
        )
        after = plot_rates(page)
        robot = preset_robot("thesis")
        robot["wheels"][0]["roller_angle_deg"] = 30
        expected = explore(
            {
                "robot": robot,
                "trajectory": {"x": "0.1*t", "y": "0.05*sin(t)", "psi": "0"},
                "t_end_s": 10,
                "dt_s": 0.02,
            }
        )["wheel_rates"]
        assert after == expected
        assert after[0] != before[0] and after[1:] == before[1:]

        assert log.problems == []
        # A malformed expression: the server's message in the page, the plot kept.
        answers = page.evaluate("window.explorer.answers")
        page.fill("#traj-x", "0.1*t +* 2")
        wait_answers(page, answers + 1)
        errors = page.locator("#errors")
        assert errors.is_visible()
        assert "traj" in errors.inner_text() and "0.1*t +* 2" in errors.inner_text()
        assert plot_rates(page) == after
        # ... and the server still serves: a good input clears the message.
        answers = page.evaluate("window.explorer.answers")
        page.fill("#traj-x", "0.1*t")
        wait_answers(page, answers + 1)
        assert errors.is_hidden()
        # The browser logs the one 400 answer as a failed resource; nothing else.
        assert log.problems == [
            "Failed to load resource: the server responded with a status of 400 (Bad Request)"
        ]
        log.console_errors.clear()

        # The animation advances when played, and the scrub bar moves with it.
        start = page.evaluate("window.explorer.frame")
        page.click("#anim-play")
        page.wait_for_function(f"window.explorer.frame > {start} + 5", timeout=REACT_MS)
        page.click("#anim-play")
        frame = page.evaluate("window.explorer.frame")
        assert int(page.locator("#anim-scrub").input_value()) == frame
        t_text = page.locator("#anim-time").inner_text()
        assert t_text == f"t = {0.02 * frame:.3f} s"

        assert not screenshot_is_blank(page.screenshot(full_page=True))
        assert log.problems == []


def roller_axis_world(delta: float, heading: float, psi: float) -> np.ndarray:
    """docs/conventions.md: s_i = (sin θ_i, −cos θ_i) in W, θ_i = ψ + h_i + δ_i."""
    theta = psi + heading + delta
    return np.array([math.sin(theta), -math.cos(theta)])


def test_the_rollers_are_drawn_along_the_roller_axis_of_the_conventions(url):
    # The thesis robot, δ = (45, −45, −45, 45)°: its rollers form an X seen from above
    # (docs/conventions.md); drawn mirrored they would form an O.
    robot = preset("thesis")
    with open_page(url, record_canvas=True) as (page, log):
        wait_answers(page, 1)
        answers = page.evaluate("window.explorer.answers")
        page.fill("#traj-psi", str(PSI))
        wait_answers(page, answers + 1)
        strokes = canvas_strokes(
            page,
            "#anim-canvas",
            "canvas => { const s = document.getElementById('anim-scrub');"
            " s.value = '0'; s.dispatchEvent(new Event('input')); }",
        )
        assert page.evaluate("window.explorer.answer.pose.psi[0]") == PSI
        assert log.problems == []
    rollers = [s["subpaths"] for s in strokes if s["style"] == ROLLER_STYLE]
    assert len(rollers) == len(robot.wheels) and all(len(p) == 1 for p in rollers)
    segments = np.array([p[0] for p in rollers], dtype=float)  # (wheel, end, xy) canvas px
    assert segments.shape == (4, 2, 2)
    # Canvas y points down: world = (x, −y) up to a scale and a shift.
    world = segments * np.array([1.0, -1.0])
    mids = world.mean(axis=1)
    c, s = math.cos(PSI), math.sin(PSI)
    outline = robot_outline(robot)["rollers"]  # body frame, mecanum.plotting
    for i, wheel in enumerate(robot.wheels):
        # Drawn in wheel order, each through its wheel's centre: the centre's quadrant
        # relative to G, in the body frame, is the wheel's.
        rel = mids[i] - mids.mean(axis=0)
        body = np.array([c * rel[0] + s * rel[1], -s * rel[0] + c * rel[1]])
        assert np.array_equal(np.sign(body), np.sign([wheel.x, wheel.y])), i
        drawn = world[i, 1] - world[i, 0]
        drawn /= np.linalg.norm(drawn)
        expected = roller_axis_world(wheel.roller_angle, wheel.heading, PSI)
        plotted = outline[i, 1] - outline[i, 0]  # mecanum.plotting draws the same axis
        plotted = np.array([c * plotted[0] - s * plotted[1], s * plotted[0] + c * plotted[1]])
        plotted /= np.linalg.norm(plotted)
        # A segment has no direction: compare the axes by their cross product.
        assert abs(cross(drawn, expected)) < DIRECTION, (i, drawn, expected)
        assert abs(cross(plotted, expected)) < DIRECTION, (i, plotted, expected)


# -- the user's robot: a file, six wheels, wheels added and removed, masses, motor ----------

#: A six-wheel Mecanum robot as a user writes its file: three axles 0.2 m apart, the
#: rollers of each side alternating (an X seen from above on each pair), a chassis and a
#: motor (the competition robot's REV NEO at 12:1).
SIX_WHEELS = [(0.2, 0.2, 45), (0.2, -0.2, -45), (0.0, 0.2, -45), (0.0, -0.2, 45),
              (-0.2, 0.2, 45), (-0.2, -0.2, -45)]  # fmt: skip


def six_wheel_toml() -> str:
    wheels = "".join(
        f'[[wheels]]\nname = "w{i + 1}"\nx_m = {x}\ny_m = {y}\nradius_m = 0.05\n'
        f"roller_angle_deg = {d}\nmass_kg = 0.4\n"
        for i, (x, y, d) in enumerate(SIX_WHEELS)
    )
    motor = "\n".join(f"{k} = {v!r}" for k, v in preset_robot("competition")["motor"].items())
    return (
        'schema_version = 1\nname = "hexa"\n[body]\nmass_kg = 20.0\ninertia_kg_m2 = 0.6\n'
        f"{wheels}[motor]\n{motor}\n"
    )


#: The time step of the six-wheel test [s]: 101 samples a request keep the test quick.
COARSE_DT = 0.1


def _api(robot, trajectory=("0.1*t", "0.05*sin(t)", "0")) -> dict:
    x, y, psi = trajectory
    return explore(
        {
            "robot": robot,
            "trajectory": {"x": x, "y": y, "psi": psi},
            "t_end_s": 10,
            "dt_s": COARSE_DT,
        }
    )


def _plotted(page, plot_id: str) -> list[list[float]]:
    return page.evaluate(
        f"Array.from(document.getElementById('{plot_id}').data, tr => Array.from(tr.y))"
    )


def _edit(page, selector: str, value: str) -> None:
    answers = page.evaluate("window.explorer.answers")
    page.fill(selector, value)
    wait_answers(page, answers + 1)


def _click(page, selector: str) -> None:
    answers = page.evaluate("window.explorer.answers")
    page.click(selector)
    wait_answers(page, answers + 1)


def test_the_explorer_takes_a_robot_file_and_a_six_wheel_robot(url, tmp_path):
    from mecanum.server import robot_file

    path = tmp_path / "hexa.toml"
    path.write_text(six_wheel_toml(), encoding="utf-8")
    hexa = robot_file({"name": "hexa.toml", "text": path.read_text(encoding="utf-8")})["robot"]
    with open_page(url, record_canvas=True) as (page, log):
        wait_answers(page, 1)
        _edit(page, "#dt", str(COARSE_DT))
        # Kiwi, a robot without [body]: its note beside the plot, and the robot drawn as
        # the triangle of its wheel centres, not a box.
        page.select_option("#preset", "kiwi")
        page.wait_for_function(
            "window.explorer.answer && window.explorer.answer.robot.name === 'kiwi'",
            timeout=REACT_MS,
        )
        note = page.locator("#torques-note")
        assert note.is_visible() and note.inner_text().startswith("no torques")
        assert page.locator("#plot-torques").is_hidden()
        strokes = canvas_strokes(
            page,
            "#anim-canvas",
            "canvas => { const s = document.getElementById('anim-scrub');"
            " s.value = '0'; s.dispatchEvent(new Event('input')); }",
        )
        body = [s["subpaths"] for s in strokes if s["style"] == "#3c5aa0" and s["width"] == 2]
        assert len(body[0][0]) == 4  # a closed triangle: three corners and the first again
        # Back to a robot with a body: no stale message over its valid plot.
        page.select_option("#preset", "thesis")
        page.wait_for_function(
            "window.explorer.answer && window.explorer.answer.torques !== null", timeout=REACT_MS
        )
        assert note.is_hidden() and page.locator("#plot-torques").is_visible()
        assert "no torques" not in page.locator("#plot-torques").inner_text()
        assert page.locator("#plot-torques .main-svg").count() > 0

        # The user's six-wheel robot file: six rows, six lines, the API's rates and torques.
        answers = page.evaluate("window.explorer.answers")
        page.set_input_files("#robot-file", str(path))
        wait_answers(page, answers + 1)
        page.wait_for_function(
            "window.explorer.answer && window.explorer.answer.robot.name === 'hexa'",
            timeout=REACT_MS,
        )
        assert page.locator("#wheels tbody tr").count() == 6
        assert "hexa.toml" in page.locator("#robot-name").inner_text()
        expected = _api(hexa)
        assert _plotted(page, "plot-rates") == expected["wheel_rates"]
        assert _plotted(page, "plot-torques") == expected["torques"]
        assert len(expected["wheel_rates"]) == 6
        strokes = canvas_strokes(
            page,
            "#anim-canvas",
            "canvas => { const s = document.getElementById('anim-scrub');"
            " s.value = '0'; s.dispatchEvent(new Event('input')); }",
        )
        assert len([s for s in strokes if s["style"] == ROLLER_STYLE]) == 6

        # Remove wheel 3, then add one back: five, then six wheels, each the API's answer.
        _click(page, "#remove-wheel-3")
        assert page.locator("#wheels tbody tr").count() == 5
        five = dict(hexa, wheels=[w for i, w in enumerate(hexa["wheels"]) if i != 2])
        assert _plotted(page, "plot-rates") == _api(five)["wheel_rates"]
        _click(page, "#add-wheel")
        assert page.locator("#wheels tbody tr").count() == 6
        # The new wheel: a copy of the last, three radii behind the rearmost wheel.
        added = page.evaluate("window.explorer.answer.robot.wheels[5]")
        last = five["wheels"][-1]
        assert added["x_m"] == -0.2 - 3 * last["radius_m"] and added["y_m"] == last["y_m"]
        six = dict(five, wheels=[*five["wheels"], dict(last, name="wheel6", x_m=added["x_m"])])
        assert _plotted(page, "plot-rates") == _api(six)["wheel_rates"]

        # Edit a heading, a mass and the motor: each answer is the API's for the edit.
        _edit(page, "#wheel-1-heading_deg", "10")
        _edit(page, "#body-mass_kg", "30")
        _edit(page, "#motor-gear_ratio", "20")
        robot = page.evaluate("window.explorer.answer.robot")
        assert robot["wheels"][0]["heading_deg"] == 10
        assert robot["body"]["mass_kg"] == 30 and robot["motor"]["gear_ratio"] == 20
        edited = _api(robot)
        assert _plotted(page, "plot-rates") == edited["wheel_rates"]
        assert _plotted(page, "plot-torques") == edited["torques"]
        assert f"peak voltage {edited['summary']['peak_voltage_V']:.4g}" in page.locator(
            "#status"
        ).inner_text().replace("e+", "e")
        assert page.locator("#errors").is_hidden()

        # A bad file: its messages, naming the file and the key; the robot stays.
        bad = tmp_path / "bad.toml"
        bad.write_text(six_wheel_toml().replace("radius_m = 0.05", "radius_m = -0.05", 1))
        answers = page.evaluate("window.explorer.answers")
        page.set_input_files("#robot-file", str(bad))
        wait_answers(page, answers + 1)
        errors = page.locator("#errors").inner_text()
        assert "bad.toml: wheels[1] (w1): radius_m must be > 0, got -0.05" in errors
        assert page.locator("#wheels tbody tr").count() == 6
        assert log.problems == [
            "Failed to load resource: the server responded with a status of 400 (Bad Request)"
        ]
