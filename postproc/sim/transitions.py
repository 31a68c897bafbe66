"""Corner speeds and blend distances of a profile's corner-transition model.

The models themselves are plugins of ``repost.corner_models.v1``
(:mod:`postproc.sim.corner_models`: ``direct``, ``line``, ``arc``, ``spline``,
``linuxcnc``); the profile chooses one (:func:`~postproc.sim.corner_models.model_for`:
``transition``, or ``linuxcnc`` for ``planner = "linuxcnc"``).  Every function
here is vectorised over numpy arrays: ``l1``/``l2`` are the lengths (mm) of the
two segments meeting at the corner, ``alpha`` the turning angle (rad, 0 =
straight on, pi = reversal), ``feed_mm_s`` the feed (capped at the profile's
max feed).  A joint with ``alpha = 0`` (or below ``min_corner_angle_deg``) is
free (speed ``F``).  Every speed is capped at ``F`` and is monotone: a smaller
angle or longer neighbours never give a lower speed.  :func:`blend_distance_mm`
gives the distance from the corner at which the model leaves / rejoins the
lines (used by the trajectory to round the corner).
"""

from __future__ import annotations

import math

import numpy as np

from .corner_models import model_for
from .corner_models.base import finish_blend, finish_speed, prepare
from .profile import MachineProfile


def _free_small(a, profile: MachineProfile):
    return np.where(a < math.radians(profile.min_corner_angle_deg), 0.0, a)


def corner_speed_mm_s(l1, l2, alpha, profile: MachineProfile, feed_mm_s=None):
    """Max corner speed (mm/s) of the profile's transition model (vectorised)."""
    l1, l2, a, f = prepare(l1, l2, alpha, profile, feed_mm_s)
    a = _free_small(a, profile)
    return finish_speed(model_for(profile).speed(l1, l2, a, profile, f), a, f, l1, l2)


def blend_distance_mm(l1, l2, alpha, profile: MachineProfile, feed_mm_s=None):
    """Distance from the corner where the model's blend leaves / rejoins the lines."""
    l1, l2, a, f = prepare(l1, l2, alpha, profile, feed_mm_s)
    return finish_blend(model_for(profile).blend_distance(l1, l2, a, profile, f), a, l1, l2)


def corner_speed_and_blend(l1, l2, alpha, profile: MachineProfile, feed_mm_s=None):
    """``(corner_speed_mm_s(...), blend_distance_mm(...))`` of the same corners, the model
    evaluated once for both (``CornerModel.speed_and_blend``) when no joint is below
    ``min_corner_angle_deg``."""
    l1, l2, a, f = prepare(l1, l2, alpha, profile, feed_mm_s)
    if profile.min_corner_angle_deg > 0 and bool(np.any(a < math.radians(profile.min_corner_angle_deg))):
        return (corner_speed_mm_s(l1, l2, alpha, profile, feed_mm_s),
                blend_distance_mm(l1, l2, alpha, profile, feed_mm_s))
    v, d = model_for(profile).speed_and_blend(l1, l2, a, profile, f)
    return finish_speed(v, a, f, l1, l2), finish_blend(d, a, l1, l2)
