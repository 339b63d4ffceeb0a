"""Stand-in stages for the demo's pool of processes (tests/report/test_demo.py).

Module-level functions, so that the pool's processes import them by name: this directory is
on ``sys.path`` in the test run (pytest's "prepend" import mode), and the processes inherit it.
"""

from __future__ import annotations

import os


def stage(name: str) -> list[tuple[str, int]]:
    """One "piece": the stage's name and the process that computed it."""
    return [(name, os.getpid())]


def failing(name: str) -> list:
    raise RuntimeError(f"stage {name} failed")
