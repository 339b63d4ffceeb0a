"""The problems of a sweep file: each line starting with the file's name, and a number's check."""

from __future__ import annotations

import math
from typing import Any

__all__: list[str] = []


class _Report:
    """Collects the problems of a file, each line starting with the file's name."""

    def __init__(self, source: str) -> None:
        self.source = source
        self.problems: list[str] = []

    def __call__(self, line: str) -> None:
        self.problems.append(f"{self.source}: {line}")


def _number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)
