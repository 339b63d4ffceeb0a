"""How results are written in summary lines: numbers and lists cut short."""

from __future__ import annotations

from collections.abc import Sequence

__all__ = ["at_most", "fmt"]


def fmt(value: float) -> str:
    """A number for a summary line: 6 significant digits, no negative zero.

    Examples
    --------
    >>> fmt(-0.0), fmt(1 / 3)
    ('0', '0.333333')
    """
    return f"{float(value) + 0.0:.6g}"


def at_most(items: Sequence[str], limit: int, indent: str = "  ") -> list[str]:
    """``items`` up to ``limit`` of them, then ``… and N more`` for the rest.

    Examples
    --------
    >>> at_most(["a", "b", "c"], 2)
    ['a', 'b', '  … and 1 more']
    """
    shown = list(items[:limit])
    if len(items) > limit:
        shown.append(f"{indent}… and {len(items) - limit} more")
    return shown
