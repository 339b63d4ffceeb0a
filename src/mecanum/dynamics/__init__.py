"""Dynamics by Lagrange's equations with multipliers, for any wheel layout.

- :mod:`mecanum.dynamics.reduced` — the reduced (null-space) form in the body frame,
  used for simulation; the traction forces λ follow from the wheel equations.
- :mod:`mecanum.dynamics.kkt` — the full KKT system in world coordinates with the
  multipliers λ solved together with the accelerations; the cross-check.
- :mod:`mecanum.dynamics.printed` — the thesis' equations (8)–(10) exactly as printed,
  kept to show where they fail.

Derivation: ``docs/theory/dynamics.md``.
"""

from __future__ import annotations

from mecanum.dynamics.reduced import DynamicModel, MassProperties

__all__ = ["DynamicModel", "MassProperties"]
