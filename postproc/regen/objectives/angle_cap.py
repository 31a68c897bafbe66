"""``angle-cap``: the plain baseline -- the farthest point within a turning-angle cap."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..candidates import Candidates, angles_from
from .base import Objective
from .greedy import greedy_chain


def angle_cap_chain(c: Candidates, cap_deg: float = 2.0) -> list[int]:
    """Farthest candidate with chord error <= E and turning angle <= cap."""
    cap = math.radians(cap_deg)

    def choose(prev, cur, offs):
        al = angles_from(c, prev, cur, offs)
        ok = np.flatnonzero(al <= cap)
        return offs[ok[-1]] if ok.size else offs[int(np.argmin(al))]
    return greedy_chain(c, choose)


@dataclass(frozen=True)
class AngleCap(Objective):
    """Greedy (:mod:`.greedy`): the farthest candidate whose turning angle is <= ``cap_deg``
    (None: ``RegenSettings.angle_cap_deg``, 2 deg); the smallest angle when none is."""

    name = "angle-cap"
    description = "the farthest point whose turning angle is within a cap (2 deg)"
    cap_deg: float | None = None

    def chain(self, cands, settings, feed_mm_min, profile):
        return angle_cap_chain(cands, settings.angle_cap_deg if self.cap_deg is None else self.cap_deg)
