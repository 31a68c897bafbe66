"""``auto``: a portfolio of objectives, each chain judged by the motion model.

See :func:`auto_chain` and docs/method.md ("objective auto").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..judge import predicted_time_s, straight_bound_s
from ..tail import fix_tail, tail_variants
from .angle_cap import AngleCap
from .base import Objective
from .corner_speed import CornerSpeed
from .iso_chord import IsoChord
from .optimal import Optimal

#: the chains objective auto compares per piece (plus the piece's own input points)
#: (``CornerSpeed(3e-4)``: point penalty 3e-4 s, measured best on the S-curve on the real
#: LinuxCNC planner, docs/method.md)
AUTO_PORTFOLIO = (Optimal(), CornerSpeed(), CornerSpeed(penalty_s=3e-4), AngleCap(cap_deg=1.0),
                  AngleCap(cap_deg=2.0), AngleCap(cap_deg=3.0), IsoChord())
#: the piece's own input points are kept when predicted faster by more than this share
AUTO_INPUT_MARGIN = 5e-3
#: auto never picks a chain with more than this times the iso-chord points
AUTO_MAX_POINT_RATIO = 1.5


def _portfolio_chains(cands, settings, feed_mm_min, profile, portfolio, min_len):
    """Every portfolio chain, last objective first, and the iso-chord chain's point count
    (the portfolio's own, or built for the cap)."""
    chains, n_iso = [], None
    for obj in portfolio[::-1]:
        chains.append(fix_tail(cands, obj.chain(cands, settings, feed_mm_min, profile), min_len))
        if n_iso is None and isinstance(obj, IsoChord):
            n_iso = len(chains[-1])
    if n_iso is None:
        n_iso = len(fix_tail(cands, IsoChord().chain(cands, settings, feed_mm_min, profile), min_len))
    return chains, n_iso


def auto_chain(cands, settings, feed_mm_min: float, profile,
               original: np.ndarray | None = None,
               t_original_s: float | None = None,
               end_stop: bool = True,
               before: np.ndarray | None = None,
               after: np.ndarray | None = None,
               portfolio: tuple[Objective, ...] = AUTO_PORTFOLIO) -> tuple[list[int] | None, float]:
    """Build the chain of every objective of ``portfolio``, predict each one's time with
    the profile's motion model and return the fastest (ties -> fewer points; never more
    than AUTO_MAX_POINT_RATIO x the iso-chord points).
    ``None`` when the piece's ``original`` polyline (its predicted time ``t_original_s``
    when already known) is predicted faster than all of them.  Identical chains are
    predicted once, all chains of a round in one model run
    (:func:`postproc.regen.timing.batch_times_s`).

    The winner is then improved by :func:`postproc.regen.optimal.refine_chain` (local search
    against the same model, a budget of evaluations proportional to the piece's predicted
    slack above :func:`~postproc.regen.judge.straight_bound_s`).

    A piece is judged rest to rest unless its neighbouring moves are given: ``before``
    ((k, 3), ending at the piece's start) and ``after`` (starting at its end), the moves
    the program runs before and after it (the piece is then judged as the program joins
    it: every chain, and ``original``, is predicted between them, and the returned time
    is that of the whole).  ``end_stop`` (the piece ends in a stop; false when ``after``
    is given): on planners that run the block into a parabolic stop at half
    acceleration (LinuxCNC, tp.c ``tpGetScaledAccel``) the winner's last segment is also
    tried split once (:func:`postproc.regen.tail.tail_variants`), so that only a short
    block decelerates at half rate."""
    from ..optimal import refine_budget, refine_chain
    from ..timing import batch_times_s, with_context

    min_len = feed_mm_min / 60.0 * profile.min_block_time_s
    chains, n_iso = _portfolio_chains(cands, settings, feed_mm_min, profile, portfolio, min_len)
    max_points = int(AUTO_MAX_POINT_RATIO * n_iso)
    times: dict[tuple, float] = {}
    best = None

    def judge(idxs) -> None:                            # one model run for all new chains
        nonlocal best
        new = list({tuple(i): i for i in idxs if len(i) <= max_points and tuple(i) not in times}.values())
        if not new:
            return
        polys = [with_context(cands.sm.p[i], before, after) for i in new]
        for idx, t in zip(new, batch_times_s(polys, feed_mm_min, profile)):
            times[tuple(idx)] = float(t)
            key = (round(float(t), 6), len(idx))
            if best is None or key < best[0]:
                best = (key, idx)

    judge(chains)                                       # identical chains: judged once
    if end_stop and after is None and profile.planner == "linuxcnc":
        judge(tail_variants(cands, best[1], min_len))
    bound = straight_bound_s(with_context(cands.sm.p[best[1]], before, after), feed_mm_min, profile)
    budget = refine_budget(best[0][0], bound)
    if budget > 0:
        idx, t = refine_chain(cands, best[1], feed_mm_min, profile, budget, max_points, min_len,
                              t_idx=best[0][0], before=before, after=after)
        if (round(t, 6), len(idx)) < best[0]:
            best = ((round(t, 6), len(idx)), idx)
    if original is not None:
        if before is not None or after is not None:
            t0 = float(batch_times_s([with_context(original, before, after)], feed_mm_min, profile)[0])
        else:
            t0 = predicted_time_s(original, feed_mm_min, profile) if t_original_s is None else t_original_s
        # the input wins only when measurably faster (ties -> fewer points, as above)
        if t0 < best[0][0] * (1 - AUTO_INPUT_MARGIN) or (t0 <= best[0][0] and len(original) <= len(best[1])):
            return None, t0
    return best[1], best[0][0]


@dataclass(frozen=True)
class Auto(Objective):
    """The measured best (the default): every objective of ``portfolio`` builds a chain,
    the motion model predicts each (:func:`auto_chain`); the piece flow also predicts the
    input points, keeps a piece near the straight-line bound as programmed, and offers the
    group choice of :mod:`postproc.regen.portfolio` (``judged``)."""

    name = "auto"
    description = "the fastest of a portfolio of objectives, judged by the motion model (default)"
    judged = True
    portfolio: tuple[Objective, ...] = AUTO_PORTFOLIO

    def chain(self, cands, settings, feed_mm_min, profile):
        return self.choose(cands, settings, feed_mm_min, profile)[0]

    def choose(self, cands, settings, feed_mm_min, profile, **judging) -> tuple[list[int] | None, float]:
        """:func:`auto_chain` with this portfolio (``judging``: its ``original``,
        ``t_original_s``, ``end_stop``, ``before``, ``after``)."""
        return auto_chain(cands, settings, feed_mm_min, profile, portfolio=self.portfolio, **judging)
