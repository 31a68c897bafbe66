"""Judging a chain by the motion model: its predicted time (:func:`predicted_time_s`)
and the lower bound no chain between the same ends can beat (:func:`straight_bound_s`)."""

from __future__ import annotations

import numpy as np


def predicted_time_s(poly: np.ndarray, feed_mm_min: float, profile,
                     before: np.ndarray | None = None, after: np.ndarray | None = None) -> float:
    """Rest-to-rest time of a polyline under the motion model (postproc.sim); with the
    program's moves around it (``before`` / ``after``, see :func:`postproc.regen.objectives.auto.auto_chain`) the time of
    its own moves when the program runs them between those
    (:func:`postproc.regen.timing.piece_time_s`)."""
    if before is not None or after is not None:
        from .timing import piece_time_s
        return piece_time_s(poly, feed_mm_min, profile, before, after)
    from ..sim import polyline_time_s       # = simulate_polyline(...).total_time_s, lean
    return polyline_time_s(poly, feed_mm_min, profile)


def straight_bound_s(poly: np.ndarray, feed_mm_min: float, profile, at_speed: bool = False) -> float:
    """A lower bound of the predicted time of any polyline as long as ``poly`` between its
    ends.  Generic planners: the motion model's own time for one straight block of that
    length along the chord start -> end (no corners, one block: nothing of that length is
    faster).  LinuxCNC (half acceleration into a stop on a lone block) and profiles with
    axis limits: the kinematic bound L/F + F/A (2 sqrt(L/A) when F is not reached), A the
    largest acceleration of the profile.  ``at_speed`` (the program joins both ends at
    speed, :func:`postproc.regen.timing.piece_time_s`): L/F."""
    length = float(np.linalg.norm(np.diff(poly, axis=0), axis=1).sum())
    if length <= 0:
        return 0.0
    if at_speed:
        return length / (min(feed_mm_min, profile.max_feed_mm_min) / 60.0)
    axis = profile.axis_max_accel_mm_s2
    if profile.planner == "generic" and not axis:
        d = poly[-1] - poly[0]
        n = float(np.linalg.norm(d))
        d = d / n if n > 1e-9 else np.array([1.0, 0.0, 0.0])
        return predicted_time_s(np.vstack([poly[:1], poly[:1] + length * d]), feed_mm_min, profile)
    F = min(feed_mm_min, profile.max_feed_mm_min) / 60.0
    A = max(profile.max_accel_mm_s2, float(np.linalg.norm(axis)) if axis else 0.0)
    return length / F + F / A if length >= F * F / A else 2.0 * float(np.sqrt(length / A))
