"""``optimal``: the global optimum of the junction time model over the candidates."""

from __future__ import annotations

from dataclasses import dataclass

from ..isochord import farthest_chain
from ..optimal import zoned_optimal_chain
from ..timing import corner_speed_fn
from .base import Objective
from .corner_speed import corner_speed_chain, penalty_s

#: the optimiser is O(samples x offsets^2); above this many samples a piece uses corner-speed
OPTIMAL_MAX_SAMPLES = 200_000


@dataclass(frozen=True)
class Optimal(Objective):
    """Dynamic programming over the candidates (:func:`postproc.regen.optimal.zoned_optimal_chain`,
    only where the iso-chord chain can gain), ``penalty_s`` per point (None:
    ``--point-penalty``, else 1e-4 s); pieces above :data:`OPTIMAL_MAX_SAMPLES` samples
    use the corner-speed objective."""

    name = "optimal"
    description = "the global optimum of the junction time model (dynamic programming)"
    penalty_s: float | None = None

    def chain(self, cands, settings, feed_mm_min, profile):
        F = min(feed_mm_min, profile.max_feed_mm_min) / 60.0
        corner, pen = corner_speed_fn(F), penalty_s(self.penalty_s, settings)
        if cands.m <= OPTIMAL_MAX_SAMPLES:
            return zoned_optimal_chain(cands, feed_mm_min, profile, corner, pen,
                                       farthest_chain(cands))
        return corner_speed_chain(cands, feed_mm_min, profile, corner, pen)
