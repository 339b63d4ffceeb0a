"""The explorer page in a real browser: headless Chromium driven by Playwright.

A server runs on loopback in a thread; the page is loaded from it. Checked: the page loads
with no console or page errors and no failed request (plotly.js comes from the server, not
a CDN), a roller-angle edit redraws the wheel-rate plot with the rates the API gives for
the edited robot, a malformed input shows the server's message in the page while the
server goes on serving, the animation advances when played, and a screenshot is not blank.
"""

from __future__ import annotations

import threading

import pytest

from browser.harness import open_page, screenshot_is_blank
from mecanum.server import explore, make_server, preset_robot

pytestmark = pytest.mark.slow

#: How long to wait for the page to react to an edit (debounce 250 ms + a request) [ms].
REACT_MS = 15_000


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
