"""How a report embeds text and data: HTML escaping, and JSON safe inside ``<script>``.

Shared by :mod:`mecanum.report.interactive` (the plots) and :mod:`mecanum.report.scene`
(the animation), so that neither imports the other.
"""

from __future__ import annotations

import html
import json
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

__all__ = ["script_json"]


def _esc(text: object) -> str:
    return html.escape(str(text), quote=True)


def script_json(obj: Any) -> str:
    """``obj`` as JSON that is safe inside ``<script type="application/json">``.

    Non-finite floats become ``null`` (JSON has none). ``<``, ``>``, ``&`` become
    ``\\u003c``, ``\\u003e``, ``\\u0026``: they can occur only inside JSON strings, where
    the escape means the same character, so the text reads back identically with
    ``JSON.parse`` / ``json.loads``.
    """
    text = json.dumps(_finite(obj), ensure_ascii=False, allow_nan=False)
    return text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


def _finite(obj: Any) -> Any:
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, Mapping):
        return {str(k): _finite(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_finite(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _finite(obj.tolist())
    if isinstance(obj, np.generic):
        return _finite(obj.item())
    return obj


def _exact(values: np.ndarray) -> list:
    """A list of Python floats/ints (exact through ``repr``), non-finite → None."""
    return _finite(np.asarray(values).tolist())
