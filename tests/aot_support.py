"""The ahead-of-time builds in tests: the installed module, or one built for the test run."""

from __future__ import annotations

import importlib.util
from types import ModuleType


def current_or_built(build, directory) -> ModuleType:
    """``build``'s installed module if it is current, else one built into ``directory`` and
    loaded from there (as ``make install`` builds it). ``build`` is a ``*_build`` module."""
    installed = build.current_module()
    if installed is not None:
        return installed
    path = build.build(directory)
    spec = importlib.util.spec_from_file_location(build.MODULE, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
