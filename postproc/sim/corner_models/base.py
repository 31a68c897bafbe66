"""The corner-transition model base class and the helpers every model shares.

A model answers two questions about a joint of two straight moves: the
highest speed the controller passes it at (:meth:`CornerModel.speed`, mm/s)
and how far from the corner its blend leaves / rejoins the lines
(:meth:`CornerModel.blend_distance`, mm).  Both are vectorised over numpy
arrays and get prepared inputs (:func:`prepare`): ``l1`` / ``l2`` the lengths
(mm) of the two segments, ``alpha`` the turning angle (rad, ``|alpha|``
clipped to [0, pi]: 0 = straight on, pi = reversal), ``feed_mm_s`` the feed
cap (the feed, at most the profile's max feed).  They return the model's own
limit; :mod:`postproc.sim.transitions` then makes ``alpha = 0`` joints free,
caps speeds at the feed and clamps them at 0 (:func:`finish_speed`), and keeps
a blend within half the shorter neighbour (:func:`finish_blend`).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from ..profile import MachineProfile


class CornerModel(ABC):
    """One corner-transition model (subclass and register under ``repost.corner_models.v1``;
    the machine profile's ``transition`` key names it)."""

    name = ""
    description = ""

    @abstractmethod
    def speed(self, l1, l2, alpha, profile: "MachineProfile", feed_mm_s):
        """The highest speed (mm/s) at the corners (prepared inputs, module docstring)."""

    @abstractmethod
    def blend_distance(self, l1, l2, alpha, profile: "MachineProfile", feed_mm_s):
        """Distance (mm) from each corner where the blend leaves / rejoins the lines."""

    def speed_and_blend(self, l1, l2, alpha, profile: "MachineProfile", feed_mm_s):
        """``(speed, blend_distance)`` of the same corners (override to share work)."""
        return (self.speed(l1, l2, alpha, profile, feed_mm_s),
                self.blend_distance(l1, l2, alpha, profile, feed_mm_s))


def nan_to_num(x, **kw):
    """``np.nan_to_num(x, **kw)``, without its cost when ``x`` is already finite."""
    return x if np.isfinite(x).all() else np.nan_to_num(x, **kw)


def prepare(l1, l2, alpha, profile: "MachineProfile", feed_mm_s):
    """``(l1, l2, |alpha| clipped to [0, pi], feed cap)`` as float arrays / float."""
    l1 = np.asarray(l1, dtype=float)
    l2 = np.asarray(l2, dtype=float)
    a = np.minimum(np.abs(np.asarray(alpha, dtype=float)), np.pi)   # = clip(|alpha|, 0, pi)
    f = profile.max_feed_mm_s if feed_mm_s is None else np.minimum(
        np.asarray(feed_mm_s, dtype=float), profile.max_feed_mm_s)
    return l1, l2, a, f


def finish_speed(v, a, f, l1, l2):
    """A model's speeds made final: free at ``alpha = 0``, at most ``f``, at least 0, shaped
    like the corners (a float for scalar inputs)."""
    v = np.minimum(np.where(a <= 1e-12, np.inf, v), f)
    shape = np.broadcast_shapes(np.shape(v), np.shape(l1), np.shape(l2))
    if np.shape(v) != shape:
        v = np.broadcast_to(v, shape).copy()
    return np.maximum(v, 0.0) if np.ndim(v) else float(max(v, 0.0))


def finish_blend(d, a, l1, l2):
    """A model's blend distances made final: 0 at straight joints, within half the shorter
    neighbour."""
    if not np.isfinite(d).all():
        d = np.nan_to_num(d, nan=0.0, posinf=0.0)
    d = np.where(a <= 1e-9, 0.0, d)
    return np.minimum(d, 0.5 * np.minimum(l1, l2))


def period_limits(radius, length, eps, T):
    """Chord height of one period within ``eps`` on ``radius``, and two interpolation points
    on a blend of ``length``: ``min(2 sqrt(2 R h - h^2) / T, length / 2T)``, ``h = min(eps, R)``."""
    h = np.minimum(eps, radius)
    chord = 2.0 * np.sqrt(np.maximum(2.0 * radius * h - h * h, 0.0))
    return np.minimum(chord / T, length / (2.0 * T))
