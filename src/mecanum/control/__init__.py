"""Driving a robot: following a planned trajectory and limiting the commands sent."""

from __future__ import annotations

from mecanum.control.limiter import SpeedLimiter

__all__ = ["SpeedLimiter"]
