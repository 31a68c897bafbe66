"""``paper``: the reconstructed objective of the corner-aware paper."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..candidates import Candidates, angles_from
from .base import Objective
from .greedy import ALPHA_FLOOR, greedy_chain


def paper_chain(c: Candidates, weight: float = 0.5) -> list[int]:
    """The reconstructed paper objective J = w l/l_max + (1-w) alpha_min/alpha."""
    def choose(prev, cur, offs):
        ln = c.length[cur, offs - 1]
        al = np.maximum(angles_from(c, prev, cur, offs), ALPHA_FLOOR)
        j = weight * ln / ln.max() + (1 - weight) * al.min() / al
        return offs[int(np.argmax(j))]
    return greedy_chain(c, choose)


@dataclass(frozen=True)
class Paper(Objective):
    """The paper's eq. 16 is lost from our copy; reconstructed as J = w l / l_max +
    (1 - w) alpha_min / alpha over the feasible region (l: segment length, alpha: turning
    angle with the previous segment, l_max / alpha_min: their extremes over the region),
    greedy (:mod:`.greedy`).  ``weight``: w (None: ``--weight``)."""

    name = "paper"
    description = "the paper's greedy objective J = w l/l_max + (1-w) alpha_min/alpha (--weight)"
    weight: float | None = None

    def chain(self, cands, settings, feed_mm_min, profile):
        return paper_chain(cands, settings.weight if self.weight is None else self.weight)
