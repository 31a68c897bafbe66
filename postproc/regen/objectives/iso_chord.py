"""The iso-chord chain as an objective (``--points iso-chord``, and in auto's portfolio)."""

from __future__ import annotations

from dataclasses import dataclass

from ..isochord import farthest_chain
from .base import Objective


@dataclass(frozen=True)
class IsoChord(Objective):
    """The farthest feasible candidate every time (:func:`postproc.regen.isochord.farthest_chain`).
    Not a ``--objective`` name: ``--points iso-chord`` chooses it."""

    name = "iso-chord"
    description = "the classic baseline: the farthest point within the chord tolerance"

    def chain(self, cands, settings, feed_mm_min, profile):
        return farthest_chain(cands)
