"""Predicted machining time before and after, for the summary line and the batch table.

A post asked to predict (``PostSettings.predict``) times its input and output while it
verifies: the input from the grouped items the post already holds, the output in the
verification child that reads it back, on the two cores at once
(``postproc.pipeline_verify``, ``postproc.sim.predicted``); ``PostResult.predicted``
holds the figures.  :func:`predict_times` reads and times the files instead, with the
same figures (tests/test_predict_reuse.py): for a post that did not verify.

:class:`Predicting` wraps a per-file post function and adds ``time_before_s`` /
``time_after_s`` to the figures, on the machine profile of the post settings
(``settings.machine`` / ``settings.machine_set``; else the dialect's default profile,
the one regeneration uses).  It runs inside the worker, before the output is committed,
so prediction is spread over the workers like the posting.  A program the motion model
cannot time leaves both figures empty; it never fails the file.  ``--no-predict`` skips
it.  The motion model holds a program's segments in arrays, so inputs larger than
``max_bytes`` (default ``postproc.sim.predicted.PREDICT_MAX_BYTES``, 1 MiB, about 40k
lines) are not timed:
posting streams in bounded memory, prediction would not (``repost compare IN OUT``
times any size).
"""

from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass
from typing import Any, Callable

from ..errors import ReposError
from .outcome import stats_from_result, warnings_from_result


def _simulate(path: str, read_settings, profile):
    """The motion model of the program at ``path``, from its grouped items (the same
    segments as block by block, built as arrays: ``postproc.sim.predicted``)."""
    from ..parse import read_program
    from ..runs import group_runs
    from ..sim import simulate

    return simulate(group_runs(read_program(path, read_settings).items), profile)


def _time(path: str, read_settings, profile) -> float:
    return float(_simulate(path, read_settings, profile).total_time_s)


def predict_mode(settings: Any, explain: bool) -> str:
    """``PostSettings.predict`` for a post whose summary gives the predicted times, and
    with ``explain`` the line saying why (:func:`explain_saving`): that line needs the
    shares at >= 95 % of F unless ``--points original`` keeps every point."""
    regen = getattr(settings, "regen", None)
    if explain and getattr(regen, "points", "original") != "original":
        return "explain"
    return "times"


def with_predict(settings: Any, mode: str) -> Any:
    """``settings`` asking the post to predict (``mode``), where its settings have the
    field (a :class:`postproc.pipeline.PostSettings`); else unchanged."""
    if dataclasses.is_dataclass(settings) and any(
            f.name == "predict" for f in dataclasses.fields(settings)):
        return dataclasses.replace(settings, predict=mode)
    return settings


def post_times(result: Any, in_path: str, out_path: str, settings: Any,
               max_bytes: int | None = None) -> tuple[float, float] | None:
    """The ``(before, after)`` times of a post: those it predicted while verifying
    (``result.predicted``), else :func:`predict_times` of the files."""
    pred = getattr(result, "predicted", None)
    if pred is not None:
        return pred.times_s
    return predict_times(in_path, out_path, settings, max_bytes)


def predict_times(in_path: str, out_path: str, settings: Any,
                  max_bytes: int | None = None) -> tuple[float, float] | None:
    """Predicted machining time ``(before, after)`` in s of ``in_path`` and the posted
    ``out_path`` with the post's machine profile (``settings.machine`` /
    ``settings.machine_set``; else the dialect's default profile, as regeneration
    uses: ``postproc.sim.profiles.settings_machine``).  ``None`` where the motion model
    cannot time a program or a file is larger than ``max_bytes`` (None: ``PREDICT_MAX_BYTES``);
    never raises a ReposError, because a prediction must not fail a post."""
    if max_bytes is None:
        from ..sim.predicted import PREDICT_MAX_BYTES

        max_bytes = PREDICT_MAX_BYTES
    try:
        if os.path.getsize(in_path) > max_bytes or os.path.getsize(out_path) > max_bytes:
            return None
    except OSError:
        return None
    try:
        profile, read_in, read_out = _setup(settings)
        return _time(in_path, read_in, profile), _time(out_path, read_out, profile)
    except (ReposError, ImportError, ValueError, ArithmeticError, AttributeError):
        return None


def _setup(settings: Any):
    """``(profile, input read settings, output read settings)`` of a post's settings."""
    from ..dialects import get_dialect
    from ..parse.settings import ReadSettings
    from ..sim.profiles import settings_machine

    d = get_dialect(getattr(settings, "dialect", ""), getattr(settings, "dialect_config", None))
    read_in = getattr(settings, "read", None) or ReadSettings()
    return (settings_machine(settings, d), read_in,
            ReadSettings(format="gcode", input_dialect=d))   # its own read rules


@dataclass(frozen=True)
class Predicting:
    """``post`` plus predicted times (picklable when ``post`` is module-level)."""

    post: Callable[[str, str, Any], Any]
    max_bytes: int | None = None            # None: postproc.sim.predicted.PREDICT_MAX_BYTES

    def __call__(self, in_path: str, out_path: str, settings: Any) -> dict[str, Any]:
        if self.max_bytes is None:          # the post times while it verifies
            settings = with_predict(settings, "times")
        result = self.post(in_path, out_path, settings)
        stats: dict[str, Any] = dict(stats_from_result(result))
        stats["warnings"] = warnings_from_result(result)    # kept for the batch report
        if stats.get("time_before_s") is not None and stats.get("time_after_s") is not None:
            return stats
        times = post_times(result, in_path, out_path, settings, self.max_bytes)
        if times is None:
            return stats
        before, after = times
        stats["time_before_s"] = round(before, 6)
        stats["time_after_s"] = round(after, 6)
        return stats


#: below this predicted saving (in %) a post "changes nothing" and says why
NO_GAIN_PCT = 0.5


def _share(path: str, read, profile, predicted=None) -> float:
    """Share of the feed path run at >= 95 % of F (``shares_at_95pct_feed``): the one the
    post computed (``predicted``, a :class:`~postproc.sim.predicted.Predicted`), else
    from the file."""
    from ..sim.predicted import share_at_95pct_feed

    share = getattr(predicted, "share_at_95pct_feed", None)
    if share is not None:
        return share
    return share_at_95pct_feed(_simulate(path, read, profile))


def explain_saving(in_path: str, out_path: str, settings: Any, result: Any,
                   saving_pct: float) -> str:
    """One line saying why a post saved time, or why it saved (almost) none.

    Below :data:`NO_GAIN_PCT`, in order: ``--points original`` keeps every
    point; no run was refit; else the share of the input's feed path that
    already runs at >= 95 % of F on the post's profile -- what corner-aware
    points can gain on.  Otherwise that share before and after (and, where the
    output is predicted slower, that it is).  First of all: where the ``--tolerance``
    split (``result.budget``, :class:`postproc.budget.split.Budget`) kept the points,
    its reason."""
    budget = getattr(result, "budget", None)
    if getattr(budget, "keep_points", False) and getattr(budget, "reason", None):
        return budget.reason
    gain = abs(saving_pct) >= NO_GAIN_PCT
    regen = getattr(settings, "regen", None)
    if not gain and getattr(regen, "points", "original") == "original":
        return ("--points original keeps every CL point (a pure re-post): "
                "use --points corner-aware to regenerate them")
    runs = int(getattr(result, "runs", 0) or 0)
    if not gain and runs == 0:
        return "no run of short G1 moves to refit: the program has nothing corner-aware points can change"
    ex = getattr(result, "executed", None)
    tol = getattr(ex, "tolerance_mm", None)
    if (not gain and tol and getattr(result, "points_in", -1) == getattr(result, "points_out", -2)
            and getattr(ex, "bound_mm", 0.0) >= 0.9 * tol):
        return (f"every CL point was kept: the executed-path bound {ex.bound_mm:.6f} mm already "
                f"uses --tolerance {tol:g} mm (the controller's own corner tolerance), so no point "
                "could move; raise --tolerance or set --cl-tolerance")
    try:
        pred = getattr(result, "predicted", None)
        profile, read_in, read_out = _setup(settings)
        before = _share(in_path, read_in, profile, getattr(pred, "before", None))
        after = _share(out_path, read_out, profile, getattr(pred, "after", None)) \
            if gain else before
    except (ReposError, ImportError, ValueError, ArithmeticError, AttributeError, OSError):
        return "the motion model could not say why (run 'repost compare IN OUT')"
    shares = (f"at >= 95 % of F on {100 * before:.0f} % of the path before, "
              f"{100 * after:.0f} % after, on {profile.name}")
    if gain and saving_pct > 0:
        return f"corners limited the speed: {shares}"
    if gain:
        return (f"the output is predicted slower: {shares} (the model's judge of the points "
                "disagrees with the full prediction; --points original keeps the input's)")
    if before >= 0.9:
        return (f"already at >= 95 % of F on {100 * before:.0f} % of the path on {profile.name}: "
                "nothing to gain at this feed")
    return (f"at >= 95 % of F on {100 * before:.0f} % of the path on {profile.name}; the rest is "
            "limited by acceleration and jerk along the segments, not by the corners")
