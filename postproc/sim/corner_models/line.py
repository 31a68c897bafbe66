"""Line-segment transition: a straight chord between two transition points."""

from __future__ import annotations

import numpy as np

from .base import CornerModel


class Line(CornerModel):
    """The points lie at distance ``d = min(eps / cos(alpha/2), f l1, f l2)`` from the
    corner (the chord then stays within ``eps`` of it: deviation ``d cos(alpha/2)``;
    ``f = 1/2`` leaves half of each line).  The path turns twice by ``alpha/2``:
    ``v <= A T / (2 sin(alpha/4))``; the chord, of length ``c = 2 d cos(alpha/2)``,
    must take at least one period: ``v <= c / T``."""

    name = "line"
    description = "a straight chord between two transition points within eps of the corner"

    def speed(self, l1, l2, alpha, profile, feed_mm_s):
        T = profile.interpolation_period_s
        chord = 2.0 * self.blend_distance(l1, l2, alpha, profile, feed_mm_s) * np.cos(alpha / 2.0)
        with np.errstate(divide="ignore"):
            return np.minimum(profile.corner_accel_mm_s2 * T / (2.0 * np.sin(alpha / 4.0)),
                              chord / T)

    def blend_distance(self, l1, l2, alpha, profile, feed_mm_s):
        with np.errstate(divide="ignore"):
            d_eps = profile.corner_tolerance_mm / np.cos(alpha / 2.0)
        return np.minimum(d_eps, np.minimum(l1, l2) * profile.blend_fraction)
