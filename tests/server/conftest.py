"""The explorer's tests run with a roomy time limit per computation.

``mecanum serve`` refuses a computation that takes longer than
``Limits.max_seconds`` (5 s) of wall time. That limit is about the machine's time, not
the request: on a loaded machine (the suite on every core, a second CPU-bound process) a
small request can take longer, and a test of what the answer says must not fail for it.
The limit itself is tested with explicit ``Limits`` (``max_seconds=0``).
"""

from __future__ import annotations

import dataclasses

import pytest

from mecanum.server import api

#: Wall time allowed per computation in the tests [s]: far above any request of the tests.
TEST_MAX_SECONDS = 600.0


@pytest.fixture(scope="session", autouse=True)
def roomy_time_limit():
    """Before any server fixture of these tests is built (session scope comes first)."""
    roomy = dataclasses.replace(api.DEFAULT_LIMITS, max_seconds=TEST_MAX_SECONDS)
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(api, "DEFAULT_LIMITS", roomy)
        yield
