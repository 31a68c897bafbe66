"""Predicted machining time of a post's input and output, from the items it already has.

A post holds its input as grouped items (``postproc.runs.group_runs``: blocks and
``Run`` s) for the verifier, and the verification reads its output back into grouped
items too.  :class:`Keep` keeps those items as they stream past (while the program is
small enough to time, :data:`PREDICT_MAX_BYTES`), and :func:`predict_items` runs the
motion model on them (``postproc.sim.simulate``; docs/motion-model.md).  A grouped run
flattens to exactly the segments its blocks give one by one (``from_items``: the same
arrays, tests/test_predict_reuse.py), so the figures are those of re-reading the files,
at a fraction of the cost: the motion model builds a run's segments as one array,
not block by block.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Iterator

#: programs larger than this (about 40k lines) are not timed by default: the motion
#: model holds a program's segments in arrays, while posting streams in bounded memory
PREDICT_MAX_BYTES = 1024 * 1024
#: trajectory samples per program for the share at >= 95 % of F (coarser for long ones)
EXPLAIN_SAMPLES = 200_000


@dataclass(frozen=True)
class Predicted:
    """The motion model's figures of one program: ``time_s`` (``SimResult.total_time_s``)
    and, when asked for, ``share_at_95pct_feed`` (the share of the feed path run at
    >= 95 % of F, ``postproc.sim.report.shares_at_95pct_feed``; None when not asked)."""

    time_s: float
    share_at_95pct_feed: float | None = None


@dataclass(frozen=True)
class Prediction:
    """What a post predicted: ``before`` (its input) and ``after`` (its output); either is
    None where the motion model could not time it or it is over the size limit."""

    before: Predicted | None = None
    after: Predicted | None = None

    @property
    def times_s(self) -> tuple[float, float] | None:
        """``(before, after)`` in s, or None when either is missing."""
        if self.before is None or self.after is None:
            return None
        return self.before.time_s, self.after.time_s


def share_at_95pct_feed(sim) -> float:
    """Share of the feed path of ``sim`` run at >= 95 % of F, from its trajectory sampled
    at the interpolation period (at most :data:`EXPLAIN_SAMPLES` samples, no servo)."""
    from .report import shares_at_95pct_feed

    return shares_at_95pct_feed(sim, sim.trajectory(max_samples=EXPLAIN_SAMPLES,
                                                    with_servo=False))[1]


def predict_items(items: Iterable, profile, *, share: bool = False) -> Predicted | None:
    """The :class:`Predicted` figures of a block / run stream on ``profile``; None where
    the motion model cannot time it (a prediction never fails a post)."""
    from ..errors import ReposError
    from . import simulate

    try:
        sim = simulate(items, profile)
        return Predicted(float(sim.total_time_s),
                         share_at_95pct_feed(sim) if share else None)
    except (ReposError, ImportError, ValueError, ArithmeticError, AttributeError):
        return None


@dataclass(frozen=True)
class PredictSettings:
    """How a post predicts: on ``profile`` (``postproc.sim.profiles.settings_machine`` of
    the post's settings), with the share at >= 95 % of F when ``share``; a program over
    ``max_bytes`` is not timed."""

    profile: object
    share: bool = False
    max_bytes: int = PREDICT_MAX_BYTES

    def of(self, items: Iterable | None) -> Predicted | None:
        """:func:`predict_items` of ``items`` (None: not kept, so not timed)."""
        return None if items is None else predict_items(items, self.profile, share=self.share)


class Keep:
    """An item stream passed through unchanged, its items kept in :attr:`items` for the
    motion model, until :meth:`drop` (the program is too large to time): then nothing
    more is kept and :attr:`items` is None."""

    def __init__(self, items: Iterable) -> None:
        self._src = iter(items)
        self.items: list | None = []

    def drop(self) -> None:
        self.items = None

    def __iter__(self) -> Iterator:
        for it in self._src:
            if self.items is not None:
                self.items.append(it)
            yield it
