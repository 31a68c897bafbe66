"""A test corner-model plugin: one module plus one registration (issue 15).

``exact-stop``: G61 exact-stop mode -- the tool comes to rest at every joint that
turns, with no blend.  Registered as ``exact-stop =
"plugin_corner_models:ExactStop"`` in the ``repost.corner_models.v1`` group of
``tests/plugins_regen`` (a ``.dist-info`` folder); a machine profile with
``transition = "exact-stop"`` chooses it; nothing else in repost changes.
"""

from __future__ import annotations

import numpy as np

from postproc.sim.corner_models.base import CornerModel


class ExactStop(CornerModel):
    name = "exact-stop"
    description = "G61 exact stop: rest at every joint that turns (test plugin)"

    def speed(self, l1, l2, alpha, profile, feed_mm_s):
        return np.zeros_like(alpha)

    def blend_distance(self, l1, l2, alpha, profile, feed_mm_s):
        return np.zeros_like(alpha)
