"""Write docs/api.md, the API reference, from the docstrings of mecanum's public modules.

    python tools/api_reference.py            # rewrite docs/api.md
    python tools/api_reference.py --check    # exit 1 if docs/api.md is not current

The page lists, module by module, every name of the module's ``__all__``: its signature
and its docstring as written (numpydoc), methods and properties of classes with their
first lines. The text depends only on the code: no addresses, no paths, no dates.
``tests/project/test_newuser_api_reference.py`` fails when the page is out of date.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import inspect
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "api.md"

#: The public modules, in the order of the page (a user's path through the library).
MODULES = (
    "mecanum",
    "mecanum.geometry",
    "mecanum.kinematics",
    "mecanum.motor",
    "mecanum.expressions",
    "mecanum.trajectory",
    "mecanum.dynamics",
    "mecanum.simulate",
    "mecanum.integrate",
    "mecanum.allocation",
    "mecanum.articulated",
    "mecanum.studies.towing",
    "mecanum.io",
    "mecanum.io.measured",
    "mecanum.jobs",
    "mecanum.verify.mounting",
    "mecanum.verify.calibrate",
    "mecanum.verify.mass_properties",
    "mecanum.errors",
)
#: Packages of later releases: listed when they exist.
LATER = ("mecanum.planning", "mecanum.control", "mecanum.estimation", "mecanum.convert")
_ADDRESS = re.compile(r" at 0x[0-9a-fA-F]+")
_MAX_VALUE = 100


def _modules() -> list[str]:
    later = [m for m in LATER if importlib.util.find_spec(m) is not None]
    return [*MODULES, *later]


def _clean(text: str) -> str:
    return _ADDRESS.sub("", text)


def _signature(obj) -> str:
    try:
        return _clean(str(inspect.signature(obj)))
    except (TypeError, ValueError):
        return "(...)"


def _doc(obj) -> str:
    return inspect.cleandoc(obj.__doc__) if isinstance(obj.__doc__, str) else ""


def _first_line(obj) -> str:
    doc = _doc(obj)
    return doc.split("\n\n", 1)[0].replace("\n", " ") if doc else ""


def _members(cls) -> list[str]:
    """``name`` — first line, for the public methods and properties a class defines."""
    out = []
    for name, value in vars(cls).items():
        if name.startswith("_"):
            continue
        if isinstance(value, property):
            out.append(f"- `{name}` (property) — {_first_line(value)}")
        elif isinstance(value, staticmethod | classmethod):
            func = value.__func__
            out.append(f"- `{name}{_signature(func)}` — {_first_line(func)}")
        elif inspect.isfunction(value):
            out.append(f"- `{name}{_signature(value)}` — {_first_line(value)}")
    return out


def _entry(module: str, name: str, obj) -> list[str]:
    lines = [f"### `{module}.{name}`", ""]
    if inspect.isclass(obj) or inspect.isfunction(obj) or inspect.isbuiltin(obj):
        kind = "class" if inspect.isclass(obj) else "def"
        lines += ["```python", f"{kind} {name}{_signature(obj)}", "```", ""]
        doc = _doc(obj)
        if doc:
            lines += ["```text", doc, "```", ""]
        if inspect.isclass(obj):
            members = _members(obj)
            if members:
                lines += [*members, ""]
    else:
        value = _clean(repr(obj))
        if len(value) > _MAX_VALUE:
            value = value[: _MAX_VALUE - 1] + "…"
        lines += ["```python", f"{name} = {value}", "```", ""]
    return lines


def render() -> str:
    """The text of docs/api.md."""
    sys.path.insert(0, str(ROOT / "src"))
    out = [
        "# API reference",
        "",
        "Generated from the docstrings by `python tools/api_reference.py`; "
        "`tests/project/test_newuser_api_reference.py` checks that it is current. Every name "
        "below is importable from the module it is listed under; the conventions (frames, "
        "signs, units, shapes) are those of [conventions.md](conventions.md), the file formats "
        "those of [formats.md](formats.md).",
        "",
    ]
    names = _modules()
    out += ["Modules: " + ", ".join(f"[`{m}`](#{m.replace('.', '')})" for m in names), ""]
    for module in names:
        mod = importlib.import_module(module)
        public = list(getattr(mod, "__all__", ()))
        out += [f"## `{module}`", ""]
        doc = _doc(mod)
        if doc:
            out += ["```text", doc, "```", ""]
        if module == "mecanum":  # the entry points: where each is documented in full
            out += ["| name | defined in | summary |", "|---|---|---|"]
            for name in sorted(public, key=str.lower):
                obj = getattr(mod, name)
                home = getattr(obj, "__module__", None) or "mecanum"
                if not (inspect.isclass(obj) or inspect.isfunction(obj)):
                    home = "mecanum"
                summary = _first_line(obj) if home != "mecanum" else ""
                summary = summary.replace("|", "\\|")
                out.append(f"| `{name}` | `{home}` | {summary} |")
            out.append("")
            continue
        for name in sorted(public, key=str.lower):
            out += _entry(module, name, getattr(mod, name))
    return "\n".join(out).rstrip() + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="exit 1 if docs/api.md is stale")
    args = parser.parse_args(argv)
    text = render()
    if args.check:
        current = PAGE.read_text(encoding="utf-8") if PAGE.exists() else ""
        if current != text:
            print(f"{PAGE} is not current: run python tools/api_reference.py", file=sys.stderr)
            return 1
        return 0
    PAGE.write_text(text, encoding="utf-8")
    print(f"wrote {PAGE} ({len(text.splitlines())} lines)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
