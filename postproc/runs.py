"""Group a block stream into runs of pure linear feed moves.

A *run* (see :class:`postproc.model.Run`) is a maximal sequence of consecutive
blocks that are each a plain ``G1``-style move: kind FEED, no events, no
machine move, no block delete, no rotary words, feed per minute, cutter
compensation off, the same modal state (feed, plane, tool, tool vector, ...)
and a fully known start point.  Everything else passes through as a
:class:`~postproc.model.Block`.

This is the model-level grouping only; where a run is split further (real
corners, straight features) is the regeneration stage's business
(``postproc.regen.split``).

Memory is bounded by the longest run: blocks are consumed one at a time and a
run is emitted as soon as a block that cannot extend it arrives.
"""

from __future__ import annotations

import math
from itertools import chain
from typing import Iterable, Iterator

import numpy as np

from .model import Block, Item, ItemStream, Kind, Modal, PlainBlock, PlainBlocks, Run

_NO_RUN = object()      # "no run open": never a block's modal


def _known(p: tuple[float, float, float] | None) -> bool:
    return p is not None and not any(math.isnan(v) for v in p)


def _modal_ok(m: Modal) -> bool:
    """The modal half of the run-move test (module docstring)."""
    return (m.cutter_comp == "off" and m.feed_mode == "per_min" and m.feed_mm_min is not None
            and m.feed_mm_min > 0)


def group_runs(items: Iterable[Item], *, min_moves: int = 1,
               counts: list[int] | None = None) -> Iterator[Item]:
    """Yield blocks, packing consecutive run moves into :class:`Run` items.

    ``items`` may already contain runs (they pass through).  A candidate run
    of fewer than ``min_moves`` moves is yielded as its blocks.  ``counts``
    (a list ``[blocks, motion blocks]``), when given, is incremented in place.

    The loop is the hot path of a pass-through post: the modal half of the run-move
    test is checked once per modal object (readers intern them), and "fully known"
    is ``s == s`` for ``s`` the sum of the three coordinates (``nan`` propagates;
    readers bound magnitudes, so no ``inf``).  An :class:`~postproc.model.ItemStream`
    is read by its parts: a :class:`~postproc.model.PlainBlocks` batch of the reader
    is taken whole (:meth:`_Grouper.batch`), and a run keeps its source blocks as columns
    (``Run.blocks`` a PlainBlocks: no block object is built for a pass-through post).
    A PlainBlock feed move continuing the open run with the same modal object takes
    a short branch; a run's arrays are built with ``np.fromiter`` (about four times
    faster than ``np.array`` of tuples).
    """
    g = _Grouper(min_moves)
    parts = items.parts() if isinstance(items, ItemStream) else items
    FEED, OTHER = Kind.FEED, Kind.OTHER
    PLAIN, BATCH = PlainBlock, PlainBlocks
    n_blocks = n_motion = 0
    try:
        for it in parts:
            tp = type(it)
            if tp is PLAIN and it.modal is g.plain_modal and it.kind is FEED:
                t = it.target
                sm = t[0] + t[1] + t[2]
                if sm == sm:
                    n_blocks += 1
                    n_motion += 1
                    g.lines.append(it.line)
                    g.texts.append(it.text)
                    g.targets.append(t)
                    g.pos = t
                    continue
            if tp is BATCH:
                k = len(it)
                n_blocks += k
                n_motion += k if it.kind is not OTHER else 0
                yield from g.batch(it)
                continue
            if isinstance(it, Run):
                yield from g.flush()
                yield it
                g.pos = tuple(float(v) for v in it.points[-1]) if len(it) else g.pos
                continue
            n_blocks += 1
            if it.kind is not OTHER:
                n_motion += 1
            yield from g.block(it)
        yield from g.flush()
    finally:
        if counts is not None:
            counts[0] += n_blocks
            counts[1] += n_motion


class _Grouper:
    """The open run of :func:`group_runs` (its source blocks as columns) and the rules
    that extend, close or refuse it."""

    def __init__(self, min_moves: int) -> None:
        self.min_moves = min_moves
        self.pos: tuple[float, float, float] | None = None
        self.lines: list = []            # the open run's blocks, as PlainBlocks columns
        self.texts: list = []
        self.targets: list = []
        self.given: dict = {}            # index -> Block not rebuildable from the columns
        self.run_start: tuple[float, float, float] | None = None
        self.run_modal: Modal | None = None
        self.run_tv = None
        self.plain_modal: object = _NO_RUN   # run_modal while a run without tool vector is open
        self.ok_modal: Modal | None = None   # last modal that passed _modal_ok
        self.bad_modal: Modal | None = None  # last modal that failed it

    def _add(self, b: Block) -> None:
        if type(b) is not PlainBlock or b.modal is not self.run_modal:
            self.given[len(self.lines)] = b
        self.lines.append(b.line)
        self.texts.append(b.text)
        self.targets.append(b.target)

    def flush(self) -> Iterator[Item]:
        self.plain_modal = _NO_RUN
        k = len(self.lines)
        if not k:
            return
        blocks = PlainBlocks(Kind.FEED, self.run_modal, self.lines, self.texts, self.targets,
                             self.given)
        self.lines, self.texts, self.targets, self.given = [], [], [], {}
        if k < self.min_moves:
            yield from blocks
            return
        pts = np.fromiter(chain.from_iterable(blocks.targets), dtype=float,
                          count=3 * k).reshape(k, 3)
        yield Run(start=np.array(self.run_start, dtype=float), points=pts,
                  lines=np.fromiter(blocks.lines, dtype=np.int64, count=k),
                  modal=self.run_modal, blocks=blocks)

    def _ok(self, m: Modal) -> bool:
        if m is not self.ok_modal:
            if m is not self.bad_modal and _modal_ok(m):
                self.ok_modal = m
            else:
                self.bad_modal = m
        return m is self.ok_modal

    def block(self, b: Block) -> Iterator[Item]:
        """One block that is not a short-branch continuation of the open run."""
        kind = b.kind
        if kind is Kind.OTHER:
            yield from self.flush()
            yield b
            return
        if (kind is Kind.FEED and not b.events and b.machine_move is None and not b.block_delete
                and not b.rotary and b.target is not None) and self._ok(b.modal):
            t = b.target
            sm = t[0] + t[1] + t[2]
            if sm == sm:
                m = b.modal
                if self.lines and (m is self.run_modal or m == self.run_modal) \
                        and b.tool_vector == self.run_tv:
                    self._add(b)
                else:
                    yield from self.flush()
                    if _known(self.pos):
                        self.run_start = self.pos
                        self.run_modal, self.run_tv = m, b.tool_vector
                        self.plain_modal = m if self.run_tv is None else _NO_RUN
                        self._add(b)
                    else:
                        yield b
                self.pos = t
                return
        yield from self.flush()
        yield b
        if b.target is not None:
            self.pos = b.target

    def batch(self, bs: PlainBlocks) -> Iterator[Item]:
        """A reader's batch: consecutive PlainBlocks of one kind and modal whose targets
        are known from the first known one on (a reader carries known axes forward)."""
        if bs.kind is Kind.FEED and self._ok(bs.modal):
            i = 0
            k = len(bs)
            while i < k and self.plain_modal is not bs.modal:
                yield from self.block(bs[i])     # may open the run (a known start)
                i += 1
            if i < k:
                t = bs.targets[i]
                if t[0] + t[1] + t[2] == t[0] + t[1] + t[2]:
                    self.lines.extend(bs.lines[i:] if i else bs.lines)
                    self.texts.extend(bs.texts[i:] if i else bs.texts)
                    self.targets.extend(bs.targets[i:] if i else bs.targets)
                    self.pos = bs.targets[-1]
                    return
                for b in bs[i:]:
                    yield from self.block(b)
            return
        yield from self.flush()
        yield from bs
        if len(bs):
            self.pos = bs.targets[-1]
