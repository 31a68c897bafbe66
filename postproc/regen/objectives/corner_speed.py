"""``corner-speed``: the machine profile's corner speed, greedy."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..candidates import Candidates, angles_from
from ..timing import corner_speed_fn
from .base import Objective
from .greedy import greedy_chain

#: default per-point time penalty of the corner-speed / optimal objectives (s)
DEFAULT_PENALTY_S = 1e-4


def penalty_s(own: float | None, settings) -> float:
    """An objective's own point penalty, else ``--point-penalty``, else the default."""
    if own is not None:
        return own
    return DEFAULT_PENALTY_S if settings.point_penalty_s is None else settings.point_penalty_s


def corner_speed_chain(c: Candidates, feed_mm_min: float, profile, corner,
                       penalty_s: float) -> list[int]:
    """Greedy on the profile's corner speed: maximise l / (l / min(F, v_c) + p)."""
    F = min(feed_mm_min, profile.max_feed_mm_min) / 60.0

    def choose(prev, cur, offs):
        ln = c.length[cur, offs - 1]
        lp = float(np.linalg.norm(c.sm.p[cur] - c.sm.p[prev]))
        al = angles_from(c, prev, cur, offs)
        v = np.minimum(F, corner(np.full_like(ln, lp), ln, al, profile))
        j = ln / (ln / np.maximum(v, 1e-9) + penalty_s)
        return offs[int(np.argmax(j))]
    return greedy_chain(c, choose)


@dataclass(frozen=True)
class CornerSpeed(Objective):
    """The machine profile directly: maximise the distance covered per unit time,
    J = l / (l / min(F, v_c(l_prev, l, alpha)) + p), v_c the profile's corner speed
    (:func:`postproc.sim.transitions.corner_speed_mm_s`), p = ``penalty_s`` the per-point
    time penalty (None: ``--point-penalty``, else 1e-4 s)."""

    name = "corner-speed"
    description = "the farthest distance per unit time at the profile's corner speeds, greedy"
    penalty_s: float | None = None

    def chain(self, cands, settings, feed_mm_min, profile):
        F = min(feed_mm_min, profile.max_feed_mm_min) / 60.0
        return corner_speed_chain(cands, feed_mm_min, profile, corner_speed_fn(F),
                                  penalty_s(self.penalty_s, settings))
