"""Spline transition: a G2 (curvature-continuous) cubic Bezier corner blend."""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from .base import CornerModel, nan_to_num, period_limits


@lru_cache(maxsize=1)
def bezier_tables(n: int = 721):
    """kappa_max * d and length / d of the unit corner Bezier, tabulated over alpha.

    Control points ``P - d u1, P, P, P + d u2``: ``B'(t) = 3 d ((1-t)^2 u1 + t^2 u2)``,
    ``B''(t) = 6 d (t u2 - (1-t) u1)``; curvature 0 at both ends (G2 with the lines).
    """
    al = np.linspace(0.0, math.pi * 0.999, n)
    t = np.linspace(0.0, 1.0, 801)[:, None]
    u1 = np.stack([np.ones_like(al), np.zeros_like(al)])
    u2 = np.stack([np.cos(al), np.sin(al)])
    d1x = 3 * ((1 - t) ** 2 * u1[0] + t ** 2 * u2[0])
    d1y = 3 * ((1 - t) ** 2 * u1[1] + t ** 2 * u2[1])
    d2x = 6 * (t * u2[0] - (1 - t) * u1[0])
    d2y = 6 * (t * u2[1] - (1 - t) * u1[1])
    speed = np.hypot(d1x, d1y)
    kappa = np.abs(d1x * d2y - d1y * d2x) / np.maximum(speed, 1e-12) ** 3
    # trapezoid rule, written out: np.trapezoid is numpy >= 2.0 only (minimum 1.24)
    length = np.sum(0.5 * (speed[1:] + speed[:-1]) * np.diff(t[:, 0])[:, None], axis=0)
    return al, kappa.max(axis=0), length


class Spline(CornerModel):
    """Control points ``P - d u1, P, P, P + d u2`` (the symmetric special case of the G2
    cubic line blends of Walton & Meek, J. Comput. Appl. Math. 2009, with both inner
    points at the corner: its end curvatures vanish, so it joins both lines with G2
    continuity).  Its deviation from the corner is ``d sin(alpha/2) / 4`` (at t = 1/2),
    so ``d = min(4 eps / sin(alpha/2), f min(l1, l2))``; the maximum curvature is
    ``kappa_max = k(alpha) / d`` (``k`` tabulated numerically).  ``v = min(F,
    sqrt(A / kappa_max), chord height of one period on radius 1 / kappa_max within eps,
    at least two periods on the blend length)``."""

    name = "spline"
    description = "a G2 cubic Bezier corner blend within eps of the corner"

    def speed(self, l1, l2, alpha, profile, feed_mm_s):
        T = profile.interpolation_period_s
        d = self.blend_distance(l1, l2, alpha, profile, feed_mm_s)
        al, kap, ln = bezier_tables()
        k_unit, len_unit = np.interp(alpha, al, kap), np.interp(alpha, al, ln)
        with np.errstate(divide="ignore", invalid="ignore"):
            rho = d / k_unit
            v = np.minimum(np.sqrt(profile.corner_accel_mm_s2 * rho),
                           period_limits(rho, d * len_unit, profile.corner_tolerance_mm, T))
        return nan_to_num(v, nan=np.inf)

    def blend_distance(self, l1, l2, alpha, profile, feed_mm_s):
        with np.errstate(divide="ignore"):
            d_eps = 4.0 * profile.corner_tolerance_mm / np.sin(alpha / 2.0)
        return np.minimum(d_eps, profile.blend_fraction * np.minimum(l1, l2))
