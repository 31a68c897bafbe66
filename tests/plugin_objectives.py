"""A test objective plugin: one module plus one registration (issue 15).

``least-turn``: greedy, the feasible candidate with the smallest turning angle
(ties: the farthest).  Registered as ``least-turn = "plugin_objectives:LeastTurn"``
in the ``repost.objectives.v1`` group of ``tests/plugins_regen`` (a ``.dist-info``
folder); ``--objective least-turn`` chooses it; nothing else in repost changes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from postproc.regen.candidates import angles_from
from postproc.regen.objectives.base import Objective
from postproc.regen.objectives.greedy import greedy_chain


@dataclass(frozen=True)
class LeastTurn(Objective):
    name = "least-turn"
    description = "the feasible point with the smallest turning angle (test plugin)"
    #: angles within this of the smallest count as ties (rad)
    tie_rad: float = 1e-9

    def chain(self, cands, settings, feed_mm_min, profile):
        def choose(prev, cur, offs):
            al = angles_from(cands, prev, cur, offs)
            return offs[np.flatnonzero(al <= al.min() + self.tie_rad)[-1]]
        return greedy_chain(cands, choose)
