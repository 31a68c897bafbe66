"""The chain of one refit curve: the point-choice objective (:func:`choose_chain`, objectives
in :mod:`.objectives`) and the regeneration of a curve's points (:func:`regenerate_curve`).

The chain helpers live below this module and are re-exported here: judging a chain by
the motion model (:mod:`.judge`), its closing segment (:mod:`.tail`) and objective
auto's portfolio (:mod:`.objectives.auto`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .judge import predicted_time_s, straight_bound_s
from .objectives import Objective, get_objective, objective_for
from .objectives.auto import AUTO_INPUT_MARGIN, AUTO_MAX_POINT_RATIO, AUTO_PORTFOLIO, auto_chain
from .objectives.corner_speed import DEFAULT_PENALTY_S
from .objectives.iso_chord import IsoChord
from .objectives.optimal import OPTIMAL_MAX_SAMPLES
from .settings import RegenSettings
from .tail import fix_tail

#: objective="auto": the portfolio judged by the motion model (see docs/method.md)
DEFAULT_OBJECTIVE = "auto"

__all__ = ["AUTO_INPUT_MARGIN", "AUTO_MAX_POINT_RATIO", "AUTO_PORTFOLIO", "DEFAULT_OBJECTIVE",
           "DEFAULT_PENALTY_S", "OPTIMAL_MAX_SAMPLES", "Regenerated", "auto_chain", "choose_chain",
           "fix_tail", "predicted_time_s", "regenerate_curve", "resolve_objective",
           "straight_bound_s"]


def resolve_objective(settings: RegenSettings, mode: Objective | str | None = None) -> Objective:
    """The objective of a chain: ``mode`` (an :class:`~.objectives.Objective`, or a name:
    ``iso-chord`` or a registered ``--objective``), else ``--points iso-chord``'s, else
    the one ``settings.objective`` names."""
    if isinstance(mode, Objective):
        return mode
    if mode == "iso-chord" or (mode is None and settings.points == "iso-chord"):
        return IsoChord()
    if mode is None:
        return objective_for(settings)
    return get_objective(mode).from_settings(settings)


def choose_chain(cands, settings: RegenSettings, feed_mm_min: float, profile,
                 mode: Objective | str | None = None) -> list[int]:
    """Sample indices of the regenerated points chosen by ``mode`` (:func:`resolve_objective`)."""
    return resolve_objective(settings, mode).chain(cands, settings, feed_mm_min, profile)


@dataclass
class Regenerated:
    points: np.ndarray | None   # (n, 3) new targets (start excluded); None: input fastest
    u: np.ndarray | None        # curve parameters of the polyline (start included)
    idx: list[int] | None
    cands: object
    #: objective -> (polyline with start, curve parameters) of each requested alternative chain
    alts: dict = field(default_factory=dict)


def regenerate_curve(spline, settings: RegenSettings, feed_mm_min: float, profile,
                     mode: Objective | str | None = None, end_point: np.ndarray | None = None,
                     original: np.ndarray | None = None,
                     t_original_s: float | None = None,
                     before: np.ndarray | None = None,
                     after: np.ndarray | None = None,
                     alternatives: tuple[Objective, ...] = ()) -> Regenerated | None:
    """New CL points on ``spline`` (the regeneration of one fitted piece or curve block);
    ``None`` when a judged objective (auto) finds the ``original`` polyline fastest (with
    ``alternatives``: a Regenerated whose ``points`` is None).  ``before`` / ``after``:
    the program's moves around the piece, to judge it as the program runs it
    (:func:`~.objectives.auto.auto_chain`).  ``alternatives``: objectives whose chains
    are also returned (``Regenerated.alts``, for :mod:`.portfolio`)."""
    from .candidates import build_candidates

    min_len = feed_mm_min / 60.0 * profile.min_block_time_s
    cands = build_candidates(spline, settings.tolerance_mm, per_segment=settings.samples_per_segment,
                             min_len_mm=min_len, max_len_mm=settings.max_segment_mm)
    objective = resolve_objective(settings, mode)
    if mode is None and settings.points == "corner-aware" and objective.judged:
        idx, _ = objective.choose(cands, settings, feed_mm_min, profile, original=original,
                                  t_original_s=t_original_s, end_stop=after is None,
                                  before=before, after=after)
        if idx is None and not alternatives:
            return None
    else:
        idx = fix_tail(cands, objective.chain(cands, settings, feed_mm_min, profile), min_len)

    def chain(ix):
        pts = cands.sm.p[ix].copy()
        if end_point is not None:
            pts[-1] = end_point
        return pts, cands.sm.u[ix]

    alts = {}
    for alt in alternatives:
        alts[alt] = chain(fix_tail(cands, alt.chain(cands, settings, feed_mm_min, profile), min_len))
    if idx is None:
        return Regenerated(None, None, None, cands, alts)
    pts, u = chain(idx)
    return Regenerated(pts[1:], u, idx, cands, alts)
