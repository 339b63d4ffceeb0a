"""Helpers shared by the TOML readers and writers of robot and trailer files.

Messages show values the way the file spells them; degrees are written so that they read
back as the same radians bit for bit; values are written as TOML text without a library
(the standard library reads TOML but does not write it).
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from mecanum.errors import ConfigError

__all__ = ["exact_degrees", "read_text_file", "read_toml", "show", "toml_value", "unknown_keys"]

_TOML_POSITION = re.compile(r"\s*\(at line (\d+), column (\d+)\)$")
_TOML_END = re.compile(r"\s*\(at end of document\)$")


def read_text_file(path: str | os.PathLike, kind: str, *, missing: str | None = None) -> str:
    """The UTF-8 text of the ``kind`` file (``"robot"``, ``"trailer"``, ...) at ``path``.

    Every reader of the project's TOML files refuses the same things in the same words: an
    empty name, a directory, a missing file (``missing`` replaces "no such KIND file"), bytes
    that are not UTF-8 (with the byte), a file that cannot be read.

    Raises
    ------
    ConfigError
        Naming the path.

    Examples
    --------
    >>> read_text_file("no-such.toml", "scenario")
    Traceback (most recent call last):
    ...
    mecanum.errors.ConfigError: no-such.toml: no such scenario file
    """
    source = str(path)
    absent = missing or f"no such {kind} file"
    if not source.strip():  # Path("") is the working directory: say what was given
        raise ConfigError(f"{source!r}: {absent} (an empty file name)")
    p = Path(path)
    if p.is_dir():
        raise ConfigError(f"{source}: is a directory, not a {kind} file")
    if not p.is_file():
        raise ConfigError(f"{source}: {absent}")
    try:
        return p.read_bytes().decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(
            f"{source}: not a UTF-8 text file ({exc.reason} at byte {exc.start})"
        ) from None
    except OSError as exc:
        raise ConfigError(f"{source}: cannot read the {kind} file: {exc.strerror or exc}") from None


def show(value: Any) -> str:
    """A value as a message shows it, with its TOML kind when that is the problem."""
    if isinstance(value, bool):
        return f"{str(value).lower()} (a boolean)"
    if isinstance(value, str):
        return f"{value!r} (a string)"
    if isinstance(value, Mapping):
        return "a table"
    if isinstance(value, list):
        return "an array"
    return repr(value)


def unknown_keys(table: Mapping[str, Any], known, what: str, report) -> None:
    for key in table:
        if key not in known:
            import difflib  # for the message only

            close = difflib.get_close_matches(key, known, n=1)
            hint = f"did you mean {close[0]!r}? " if close else ""
            report(f"{what} {key!r} ({hint}known: {', '.join(known)})")


def exact_degrees(rad: float) -> float:
    """Degrees d with ``math.radians(d) == rad``, as short as possible.

    Tries the degrees rounded to 0..16 decimals, then the floats next to
    ``math.degrees(rad)``. Every angle read from a file (``radians(d)`` of some
    float d) has such a d; for about one float in ten no float d maps back
    exactly, and then ``math.degrees(rad)`` is returned (off by one ulp at most).
    """
    rad = float(rad)
    exact = math.degrees(rad)
    for ndigits in range(17):
        d = round(exact, ndigits) + 0.0
        if math.radians(d) == rad:
            return d
    up = down = exact
    for _ in range(4):
        up, down = math.nextafter(up, math.inf), math.nextafter(down, -math.inf)
        for d in (up, down):
            if math.radians(d) == rad:
                return d
    return exact


def toml_value(value: Any) -> str:
    if isinstance(value, bool):  # never produced by the writers; guard the order of checks
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(value)  # shortest text that reads back as the same float
    if isinstance(value, str):
        return _toml_string(value)
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    raise TypeError(f"cannot write {type(value).__name__} to a TOML file")


_TOML_ESCAPES = {'"': '\\"', "\\": "\\\\", "\b": "\\b", "\t": "\\t", "\n": "\\n",
                 "\f": "\\f", "\r": "\\r"}  # fmt: skip


def _toml_string(text: str) -> str:
    out = []
    for ch in text:
        if ch in _TOML_ESCAPES:
            out.append(_TOML_ESCAPES[ch])
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\u{ord(ch):04X}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def read_toml(text: str, *, source: str) -> dict[str, Any]:
    """The tables of a TOML text; a syntax error becomes one ConfigError line with its place."""
    import tomllib  # only where a file is read (a preset needs no parser)

    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        message = str(exc)
        match = _TOML_POSITION.search(message)
        if match:
            where = f"line {match.group(1)}"
            message = f"{message[: match.start()]} (column {match.group(2)})"
        elif _TOML_END.search(message):
            where = "end of file"
            message = message[: _TOML_END.search(message).start()]
        else:
            where = "file"
        raise ConfigError(f"{source}: {where}: TOML syntax error: {message}") from None
    return data
