"""The converter tests' shared fixture: 1,000 random twists."""

from __future__ import annotations

import numpy as np
import pytest

#: Twists per check (the issue: 1,000 random twists).
N_TWISTS = 1000


@pytest.fixture(scope="session")
def twists() -> np.ndarray:
    """1,000 body twists (vx, vy, ω) of a competition robot's range: |v| ≲ 4 m/s, |ω| ≲ 6."""
    rng = np.random.default_rng(20261224)
    return rng.uniform(-1, 1, size=(N_TWISTS, 3)) * np.array([4.0, 4.0, 6.0])
