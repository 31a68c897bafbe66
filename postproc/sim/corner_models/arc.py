"""Arc transition: a tangent arc of radius ``R`` replaces the corner."""

from __future__ import annotations

import numpy as np

from .base import CornerModel, nan_to_num, period_limits


class Arc(CornerModel):
    """``R = min(eps cos(alpha/2) / (1 - cos(alpha/2)), f min(l1, l2) / tan(alpha/2))`` so
    that the deviation ``R (1/cos(alpha/2) - 1) <= eps`` and the tangent length
    ``R tan(alpha/2) <= f min(l1, l2)``;  ``v = min(F, sqrt(A R), 2 sqrt(2 R eps - eps^2) / T,
    R alpha / (2 T))`` -- curvature limit, chord height of one period within eps, at
    least two interpolation points on the arc.  The blend leaves the lines at the
    tangent length ``R tan(alpha/2)``."""

    name = "arc"
    description = "a tangent arc within eps of the corner: v <= sqrt(A R)"

    @staticmethod
    def radius(l1, l2, a, p):
        c = np.cos(a / 2.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            r_eps = p.corner_tolerance_mm * c / (1.0 - c)
            r_len = p.blend_fraction * np.minimum(l1, l2) / np.tan(a / 2.0)
        return nan_to_num(np.minimum(r_eps, r_len), nan=np.inf, posinf=np.inf)

    def speed(self, l1, l2, alpha, profile, feed_mm_s):
        T = profile.interpolation_period_s
        r = self.radius(l1, l2, alpha, profile)
        with np.errstate(invalid="ignore"):
            v = np.minimum(np.sqrt(profile.corner_accel_mm_s2 * r),
                           period_limits(r, r * alpha, profile.corner_tolerance_mm, T))
        return nan_to_num(v, nan=np.inf)

    def blend_distance(self, l1, l2, alpha, profile, feed_mm_s):
        with np.errstate(invalid="ignore"):
            return self.radius(l1, l2, alpha, profile) * np.tan(alpha / 2.0)
