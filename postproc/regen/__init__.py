"""Regeneration of cutter-location points on refit curves.

``process(items, settings, profile, stats=None)`` splits every run
(:mod:`.split`), refits each piece into a cubic NURBS (:mod:`postproc.fit`),
regenerates its CL points (:mod:`.isochord` for ``--points iso-chord``;
:mod:`.objectives` for ``--points corner-aware``, chosen by ``--objective``), checks the
guarantees (:mod:`.guarantees`) and yields runs whose points were replaced
(``Run.with_points``, ``origin`` set).  Every other item, and every piece that
is kept or fails a check, passes through unchanged.  ``stats`` (a
:class:`RegenStats`) collects what the pipeline reports.

Memory: items are consumed one at a time; a run is held only while it is processed.
"""

from .chains import (AUTO_INPUT_MARGIN, AUTO_MAX_POINT_RATIO, AUTO_PORTFOLIO, DEFAULT_OBJECTIVE,
                     DEFAULT_PENALTY_S, OPTIMAL_MAX_SAMPLES, Regenerated, auto_chain, choose_chain,
                     fix_tail, predicted_time_s, regenerate_curve, resolve_objective,
                     straight_bound_s)
from .objectives import objective_names
from .piece import (FAST_PATH_MARGIN, FAST_PATH_MARGIN_CONTEXT, PieceContext, regen_curve_block,
                    regen_piece)
from .settings import POINTS_MODES, RegenSettings
from .stage import GROUP_MOVES, KEEP_INLINE_MOVES, process
from .stats import RegenStats

__all__ = ["RegenSettings", "RegenStats", "process", "regenerate_curve", "DEFAULT_OBJECTIVE",
           "DEFAULT_PENALTY_S", "POINTS_MODES", "objective_names", "AUTO_PORTFOLIO", "AUTO_INPUT_MARGIN",
           "AUTO_MAX_POINT_RATIO", "OPTIMAL_MAX_SAMPLES", "FAST_PATH_MARGIN",
           "FAST_PATH_MARGIN_CONTEXT", "GROUP_MOVES", "KEEP_INLINE_MOVES", "Regenerated",
           "auto_chain", "choose_chain", "fix_tail", "predicted_time_s", "resolve_objective",
           "straight_bound_s", "regen_piece", "regen_curve_block", "PieceContext"]
