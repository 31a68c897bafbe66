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
from operator import attrgetter
from typing import Iterable, Iterator

import numpy as np

from .model import Block, Item, Kind, Modal, PlainBlock, Run

_target = attrgetter("target")
_line = attrgetter("line")
_NO_RUN = object()      # "no run open": never a block's modal


def is_run_move(block: Block) -> bool:
    """True when ``block`` may be part of a run (see module docstring)."""
    m = block.modal
    return (
        block.kind is Kind.FEED
        and not block.events
        and block.machine_move is None
        and not block.block_delete
        and not block.rotary
        and m.cutter_comp == "off"
        and m.feed_mode == "per_min"
        and m.feed_mm_min is not None
        and m.feed_mm_min > 0
        and block.target is not None
    )


def _known(p: tuple[float, float, float] | None) -> bool:
    return p is not None and not any(math.isnan(v) for v in p)


def _same_run_modal(a: Modal, b: Modal) -> bool:
    return a is b or a == b


def _modal_ok(m: Modal) -> bool:
    """The modal half of :func:`is_run_move`."""
    return (m.cutter_comp == "off" and m.feed_mode == "per_min" and m.feed_mm_min is not None
            and m.feed_mm_min > 0)


def group_runs(items: Iterable[Item], *, min_moves: int = 1,
               counts: list[int] | None = None) -> Iterator[Item]:
    """Yield blocks, packing consecutive run moves into :class:`Run` items.

    ``items`` may already contain runs (they pass through).  A candidate run
    of fewer than ``min_moves`` moves is yielded as its blocks.  ``counts``
    (a list ``[blocks, motion blocks]``), when given, is incremented in place.

    The loop is the hot path of a pass-through post: the modal half of
    :func:`is_run_move` is checked once per modal object (readers intern
    them), and "fully known" is ``s == s`` for ``s`` the sum of the three
    coordinates (``nan`` propagates; readers bound magnitudes, so no ``inf``).
    A :class:`~postproc.model.PlainBlock` feed move (no events, machine move,
    block delete, rotary words or tool vector, by construction) continuing the
    open run with the same modal object takes a short branch; a run's arrays are
    built with ``np.fromiter`` (about four times faster than ``np.array`` of tuples).
    """
    pos: tuple[float, float, float] | None = None
    pending: list[Block] = []
    run_start: tuple[float, float, float] | None = None
    FEED, OTHER = Kind.FEED, Kind.OTHER
    ok_modal: Modal | None = None        # last modal that passed _modal_ok
    bad_modal: Modal | None = None       # last modal that failed it
    run_modal: Modal | None = None
    run_tv = None
    plain_modal: object = _NO_RUN        # run_modal while a run without tool vector is open
    PLAIN = PlainBlock
    n_blocks = n_motion = 0

    def flush() -> Iterator[Item]:
        nonlocal pending, plain_modal
        plain_modal = _NO_RUN
        if not pending:
            return
        k = len(pending)
        if k < min_moves:
            yield from pending
        else:
            pts = np.fromiter(chain.from_iterable(map(_target, pending)), dtype=float,
                              count=3 * k).reshape(k, 3)
            lines = np.fromiter(map(_line, pending), dtype=np.int64, count=k)
            yield Run(start=np.array(run_start, dtype=float), points=pts, lines=lines,
                      modal=pending[0].modal, blocks=tuple(pending))
        pending = []

    try:
        for it in items:
            if type(it) is PLAIN and it.modal is plain_modal and it.kind is FEED:
                t = it.target
                sm = t[0] + t[1] + t[2]
                if sm == sm:
                    n_blocks += 1
                    n_motion += 1
                    pending.append(it)
                    pos = t
                    continue
            if isinstance(it, Run):
                yield from flush()
                yield it
                pos = tuple(float(v) for v in it.points[-1]) if len(it) else pos
                continue
            b = it
            n_blocks += 1
            kind = b.kind
            if kind is OTHER:
                yield from flush()
                yield b
                continue
            n_motion += 1
            if (kind is FEED and not b.events and b.machine_move is None and not b.block_delete
                    and not b.rotary and b.target is not None):
                m = b.modal
                if m is not ok_modal:
                    if m is not bad_modal and _modal_ok(m):
                        ok_modal = m
                    else:
                        bad_modal = m
                t = b.target
                sm = t[0] + t[1] + t[2]
                if m is ok_modal and sm == sm:
                    if pending and (m is run_modal or m == run_modal) and b.tool_vector == run_tv:
                        pending.append(b)
                    else:
                        yield from flush()
                        if _known(pos):
                            run_start = pos
                            run_modal, run_tv = m, b.tool_vector
                            plain_modal = m if run_tv is None else _NO_RUN
                            pending.append(b)
                        else:
                            yield b
                    pos = t
                    continue
            yield from flush()
            yield b
            if b.target is not None:
                pos = b.target
        yield from flush()
    finally:
        if counts is not None:
            counts[0] += n_blocks
            counts[1] += n_motion
