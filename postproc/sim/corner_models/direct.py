"""Direct transition: the tool turns at the corner point itself."""

from __future__ import annotations

import numpy as np

from .base import CornerModel


class Direct(CornerModel):
    """The velocity vector changes by ``2 v sin(alpha/2)`` within one period, which the
    corner acceleration must allow: ``v <= A T / (2 sin(alpha/2))``; no blend."""

    name = "direct"
    description = "the tool turns at the corner point: v <= A T / (2 sin(alpha/2))"

    def speed(self, l1, l2, alpha, profile, feed_mm_s):
        s = np.sin(alpha / 2.0)
        with np.errstate(divide="ignore"):
            return profile.corner_accel_mm_s2 * profile.interpolation_period_s / (2.0 * s)

    def blend_distance(self, l1, l2, alpha, profile, feed_mm_s):
        return np.zeros_like(alpha)
