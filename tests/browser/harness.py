"""A real browser for the report and explorer tests: the system Chromium driven by Playwright.

Chromium is Debian's package (``make browser``, run by ``make test``, installs it);
Playwright is the Python package of the ``test`` extra, launched with that executable
instead of a downloaded browser. The flags keep a headless Chromium from reaching out to
the network at start-up (the test machine has none) and give each page a fresh profile.

:func:`open_page` yields a page together with the console errors and page errors it
collected, so that a test can assert there were none. With ``record_canvas=True`` the page
also records what its scripts draw on a canvas (:data:`CANVAS_RECORDER`,
:func:`canvas_strokes`): the geometry a test compares with the conventions, read from the
calls the page makes rather than from pixels.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass, field

import pytest

#: Where ``make browser`` puts Chromium; MECANUM_CHROMIUM overrides it.
CHROMIUM = os.environ.get("MECANUM_CHROMIUM") or shutil.which("chromium") or "/usr/bin/chromium"

FLAGS = (
    "--headless=new",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-dev-shm-usage",
)


#: Run in the page before its own scripts: every ``stroke()`` on a 2-D canvas context is
#: recorded on the canvas element as ``{style, width, subpaths}``, the subpaths being the
#: ``moveTo``/``lineTo`` points of the path in canvas (CSS pixel) coordinates, before the
#: context's transform. ``canvas.__strokes`` holds them; a test empties it, makes the page
#: draw, and reads it (:func:`canvas_strokes`). Drawing itself is unchanged.
CANVAS_RECORDER = """
(() => {
  const P = CanvasRenderingContext2D.prototype;
  const beginPath = P.beginPath, moveTo = P.moveTo, lineTo = P.lineTo, stroke = P.stroke;
  P.beginPath = function () { this.__path = []; return beginPath.call(this); };
  P.moveTo = function (x, y) {
    (this.__path = this.__path || []).push([[x, y]]);
    return moveTo.call(this, x, y);
  };
  P.lineTo = function (x, y) {
    const path = (this.__path = this.__path || []);
    if (!path.length) path.push([]);
    path[path.length - 1].push([x, y]);
    return lineTo.call(this, x, y);
  };
  P.stroke = function (...args) {
    const canvas = this.canvas;
    (canvas.__strokes = canvas.__strokes || []).push(
      { style: this.strokeStyle, width: this.lineWidth, subpaths: this.__path || [] });
    return stroke.apply(this, args);
  };
})();
"""


def canvas_strokes(page, canvas_selector: str, redraw_js: str) -> list[dict]:
    """The strokes the page draws on a canvas while ``redraw_js`` runs (needs
    ``record_canvas=True``). ``redraw_js`` is a function of the canvas element that makes
    the page draw one frame synchronously (e.g. dispatches an ``input`` event)."""
    return page.locator(canvas_selector).evaluate(
        f"canvas => {{ canvas.__strokes = []; ({redraw_js})(canvas); return canvas.__strokes; }}"
    )


@dataclass
class PageLog:
    """What the page reported while it was open."""

    console_errors: list[str] = field(default_factory=list)
    page_errors: list[str] = field(default_factory=list)
    failed_requests: list[str] = field(default_factory=list)

    @property
    def problems(self) -> list[str]:
        return [*self.console_errors, *self.page_errors, *self.failed_requests]


def require_browser() -> None:
    """Fail (not skip) when the browser is missing: ``make test`` installs it."""
    if not (os.path.isfile(CHROMIUM) and os.access(CHROMIUM, os.X_OK)):
        pytest.fail(f"Chromium not found at {CHROMIUM}; run 'make browser' (part of 'make test')")


@contextlib.contextmanager
def open_page(
    url: str, *, viewport=(1280, 900), timeout_ms: int = 30_000, record_canvas: bool = False
) -> Iterator:
    """A loaded Playwright page at ``url`` and its :class:`PageLog`.

    ``record_canvas``: install :data:`CANVAS_RECORDER` before the page's scripts run.
    """
    require_browser()
    from playwright.sync_api import sync_playwright

    log = PageLog()
    with tempfile.TemporaryDirectory(prefix="mecanum-chromium-") as profile, sync_playwright() as p:
        context = p.chromium.launch_persistent_context(
            profile,
            executable_path=CHROMIUM,
            headless=True,
            args=list(FLAGS),
            viewport={"width": viewport[0], "height": viewport[1]},
        )
        try:
            page = context.pages[0] if context.pages else context.new_page()
            page.set_default_timeout(timeout_ms)
            if record_canvas:
                page.add_init_script(CANVAS_RECORDER)
            page.on(
                "console",
                lambda m: log.console_errors.append(m.text) if m.type == "error" else None,
            )
            page.on("pageerror", lambda e: log.page_errors.append(str(e)))
            page.on(
                "requestfailed",
                lambda r: log.failed_requests.append(f"request failed: {r.url}"),
            )
            page.goto(url, wait_until="load")
            yield page, log
        finally:
            context.close()


def screenshot_is_blank(png: bytes) -> bool:
    """Whether a PNG screenshot has (almost) one colour only."""
    import io

    from matplotlib import image

    pixels = image.imread(io.BytesIO(png), format="png")[..., :3]
    flat = pixels.reshape(-1, 3)
    return float(flat.std(axis=0).max()) < 1e-3
