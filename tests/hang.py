"""The hang guard of the safety and fuzz tests: a call that must return within a time."""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any

import pytest


def within(seconds: float, fn: Callable[[], Any]) -> Any:
    """``fn()`` run in a worker thread; fail the test if it has not returned in ``seconds``.

    A thread, not ``signal.alarm``: a signal is only handled between bytecodes, so it
    cannot interrupt one long C-level operation (a huge integer power), while a join
    with a timeout always returns.  Exceptions of ``fn`` are re-raised here.
    """
    box: dict[str, Any] = {}

    def target() -> None:
        try:
            box["value"] = fn()
        except BaseException as exc:  # re-raised in the test's thread
            box["error"] = exc

    worker = threading.Thread(target=target, daemon=True)
    worker.start()
    worker.join(seconds)
    if worker.is_alive():
        pytest.fail(f"did not finish within {seconds} s (taken to hang)")
    if "error" in box:
        raise box["error"]
    return box.get("value")
