"""The point-choice objective base class.

An objective chooses which candidate samples of a refit curve become the
regenerated CL points (:meth:`Objective.chain`: sample indices, first 0, last
the curve end, every edge within the chord tolerance, i.e. a path through
:class:`~postproc.regen.candidates.Candidates`' feasible offsets).  Objectives
are frozen dataclasses: their fields are their parameters (``AngleCap(cap_deg=1.0)``),
so equal objectives are equal keys, and a parameter left ``None`` is taken from
the :class:`~postproc.regen.settings.RegenSettings` (``--weight``,
``--point-penalty``, ...).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar


@dataclass(frozen=True)
class Objective(ABC):
    """One point-choice objective (subclass and register under ``repost.objectives.v1``;
    ``--objective NAME`` chooses it)."""

    name: ClassVar[str] = ""
    description: ClassVar[str] = ""
    #: the objective judges whole chains by the motion model (objective auto): the piece
    #: flow then predicts the input too (fast path, input kept when fastest) and offers
    #: the group choice (:mod:`postproc.regen.portfolio`) -- see :class:`.auto.Auto`
    judged: ClassVar[bool] = False

    @classmethod
    def from_settings(cls, settings) -> "Objective":
        """The instance ``--objective NAME`` means (default: every parameter from the settings)."""
        return cls()

    @abstractmethod
    def chain(self, cands, settings, feed_mm_min: float, profile) -> list[int]:
        """Sample indices of the regenerated points on ``cands`` (a ``Candidates``)."""
