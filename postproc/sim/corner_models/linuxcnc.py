"""LinuxCNC 2.9 corners (src/emc/tp/blendmath.c blendComputeParameters, tp.c tpSetupTangent)."""

from __future__ import annotations

import math

import numpy as np

from .base import CornerModel, nan_to_num

_SHARP_CORNER_RAD = math.radians(178.0)   # LinuxCNC SHARP_CORNER_DEG = 2 (tp.c tpSetupTangent)


class LinuxCNC(CornerModel):
    """A tangent blend arc, or a "kink" for nearly tangent joints (the model of
    ``planner = "linuxcnc"``, whatever the profile's ``transition``).

    Blend arc (blendComputeParameters): tolerance ``T_b = min(G64 P, l1/4, l2/4)``,
    ``theta = (pi - alpha)/2``, ``d = min(f l1, f l2, cos(theta) T_b / (1 - sin(theta)))``,
    ``R = d tan(theta)``, ``v = min(F, sqrt(a_n R))`` with ``a_n = 0.866 A``
    (BLEND_ACC_RATIO_NORMAL); the arc is shortened to ``max(v^2/a_n, R_parabolic)``
    and its speed clamped to one period per arc length.  Kink (tpSetupTangent):
    ``s = F 2 sin(alpha/2) / (T A)``; below ``kink_ratio`` the joint is tangent (full
    ``F``), else ``v = max(v_blend, F kink_ratio / s)``.  Reversals beyond 178 deg stop.
    """

    name = "linuxcnc"
    description = "LinuxCNC 2.9: tangent blend arc within G64 P, or a kink (tp.c)"

    def speed(self, l1, l2, alpha, profile, feed_mm_s):
        return self.speed_and_blend(l1, l2, alpha, profile, feed_mm_s)[0]

    def blend_distance(self, l1, l2, alpha, profile, feed_mm_s):
        return self.speed_and_blend(l1, l2, alpha, profile, feed_mm_s)[1]

    def speed_and_blend(self, l1, l2, alpha, profile, feed_mm_s):
        p, a, f = profile, alpha, feed_mm_s
        A = p.corner_accel_mm_s2 if p.axis_max_accel_mm_s2 is None else min(p.axis_max_accel_mm_s2)
        T = p.interpolation_period_s
        a_n = A * p.arc_normal_accel_fraction
        theta = (math.pi - a) / 2.0
        big = np.inf
        tol = np.minimum(np.minimum(p.corner_tolerance_mm if p.corner_tolerance_mm > 0 else big,
                                    0.25 * l1), 0.25 * l2)
        with np.errstate(divide="ignore", invalid="ignore"):
            h_tol = tol / (1.0 - np.sin(theta))
            d_tol = np.cos(theta) * h_tol
            d_geom = np.minimum(np.minimum(l1, l2) * p.blend_fraction, d_tol)
            r_geom = np.tan(theta) * d_geom
            v_plan = np.minimum(np.sqrt(a_n * r_geom), f)
            a_par = 0.5 * A
            t_blend = np.minimum(np.sqrt(2.0 * a_par * d_geom), v_plan) / a_par
            r_blend = np.minimum(t_blend * v_plan / a, r_geom)
            r_plan = np.maximum(v_plan ** 2 / a_n, r_blend)
            v_blend = np.minimum(v_plan, r_plan * a / T)        # tcClampVelocityByLength on the arc
            d_plan = r_plan / np.tan(theta)
            # "kink": treat as tangent when the one-period velocity jump is small
            acc_scale = f * 2.0 * np.sin(a / 2.0) / (T * A)
            kink_vel = np.where(acc_scale > 0, f * p.kink_ratio / acc_scale, f)
        tangent = acc_scale < p.kink_ratio
        v = np.where(tangent, f, np.maximum(nan_to_num(v_blend), kink_vel))
        d = np.where(tangent | (v_blend < kink_vel), 0.0, nan_to_num(d_plan))
        v = np.where(a > _SHARP_CORNER_RAD, 0.0, v)
        return v, d
