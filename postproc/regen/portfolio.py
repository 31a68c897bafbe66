"""Group-level choice of objective auto: never slower than a baseline over a stretch.

Objective auto picks each piece's chain by predicting that piece (alone or between
its neighbouring input moves).  A program joins many pieces, and planners with a
look-ahead window or a block-rate limit gain from fewer blocks over a whole
stretch in ways no single piece shows (on the bear relief raster the per-piece
choice alone came out 0.2-0.7 % slower than plain iso-chord or a 2-degree angle cap).
Every refit piece offers, the halves of a piece that had to be split included.

So each *group* of consecutive pieces of one run (the unit of ``--jobs``:
:func:`batches`) is also assembled with every piece's alternative chains --
iso-chord, angle cap 2 deg, the paper objective, and the input points -- and the
whole group's polyline is predicted once per alternative (one model run,
:func:`postproc.regen.timing.batch_times_s`, rest to rest).  The fastest wins
(ties: the per-piece choice).  An alternative's pieces are checked against the
guarantees when chosen; a piece failing them keeps the per-piece choice.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Iterable, Iterator

import numpy as np

from .objectives.angle_cap import AngleCap
from .objectives.iso_chord import IsoChord
from .objectives.paper import Paper

#: alternative chains (objectives) every refit piece offers the group choice
GROUP_ALTERNATIVES = (IsoChord(), AngleCap(cap_deg=2.0), Paper())
#: an alternative must be faster than the per-piece choice by this share
GROUP_MARGIN = 1e-4


@dataclass
class Offer:
    """What one refit piece offers: its chain per alternative objective (polyline, start
    included) and ``accept(mode)``, the checked Run for that objective (or ``"input"``:
    the piece as programmed) or None."""

    alts: dict[object, np.ndarray]
    accept: Callable[[str], object]


def batches(pieces: Iterable, batch_moves: int, keep_inline_moves: int) -> Iterator[list]:
    """Consecutive pieces of one run in groups of about ``batch_moves`` refit moves; a
    kept piece longer than ``keep_inline_moves`` is a group of its own.  The same
    groups whether or not ``--jobs`` spreads them (so the output is the same)."""
    batch, n = [], 0
    for pc in pieces:
        if pc.action != "fit" and len(pc.run) > keep_inline_moves:
            if batch:
                yield batch
                batch, n = [], 0
            yield [pc]
            continue
        batch.append(pc)
        if pc.action == "fit":
            n += len(pc.run)
        if n >= batch_moves:
            yield batch
            batch, n = [], 0
    if batch:
        yield batch


def _polyline(parts: list[np.ndarray]) -> np.ndarray:
    return np.vstack([parts[0]] + [p[1:] for p in parts[1:]])


def choose(items: list[list], offers: list[Offer | None], inputs: list[np.ndarray],
           feed_mm_min: float, profile) -> list:
    """The group's items: per piece ``items[k]`` (the per-piece choice: Runs) unless an
    alternative (``offers[k]``, ``inputs[k]`` the piece's input polyline) is faster for
    the whole group by more than ``GROUP_MARGIN``."""
    from .timing import batch_times_s

    flat = [r for its in items for r in its]
    if not any(o is not None for o in offers):
        return flat
    own = [_polyline([r.polyline for r in its]) if its else inp for its, inp in zip(items, inputs)]
    modes = ["auto", "input"] + list(GROUP_ALTERNATIVES)
    polys = []
    for mode in modes:
        if mode == "auto":
            parts = own
        elif mode == "input":
            parts = [inp if o is not None else p for o, inp, p in zip(offers, inputs, own)]
        else:
            parts = [o.alts[mode] if o is not None and mode in o.alts else p
                     for o, p in zip(offers, own)]
        polys.append(_polyline(parts))
    times = batch_times_s(polys, feed_mm_min, profile)
    best = int(np.argmin(times))
    if best == 0 or times[best] >= times[0] * (1 - GROUP_MARGIN):
        return flat
    mode = modes[best]
    out: list = []
    for its, o in zip(items, offers):
        if o is None:
            out.extend(its)
            continue
        run = o.accept(mode)
        out.extend(its if run is None else [run])
    return out
