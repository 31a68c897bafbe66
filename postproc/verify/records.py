"""What a verification compares, extracted from one program as a *stream of records*.

:func:`records` reads the item stream once and yields, in program order:

* ``(EVENT, keys, line, pos)`` -- the canonical keys of one block's non-motion
  events (sorted: a controller executes the words of one block in its own
  fixed order) and the tool position at that moment;
* ``(RAPID, point, line)`` -- the end point of a rapid or machine move;
* ``(CYCLE, (code, params, x, y, z, retract, feed, feed_mode), line)`` -- a canned
  cycle: its code, every parameter word (R Z Q P L ...), its hole, the height it
  returns to, its retract mode (G98 / G99) and the feed it drills at;
* ``(ROTARY, ((letter, value), ...), line, pos)`` -- the rotary / auxiliary axis words
  of one move (absolute) and where the move ends;
* ``(FEED, chunk)`` -- consecutive feed moves (straight, arc, sampled NURBS) as a
  :class:`FeedChunk` of numpy arrays, at most ``chunk_moves`` long.

Feed moves are collected in flat lists and turned into arrays in one go; the
start point of every move (the previous end, unknown axes carried forward) is
a vectorised forward fill, so a plain ``G1`` block costs a few list appends.
A block with the block-delete ``/`` gets a ``("block_delete",)`` key in its event
group, so a ``/`` added, dropped or moved is a difference.  A ``%`` line after the
first block ends the program (RS274NGC and Fanuc tape format: what follows it is
never executed), so records stop there: the second ``%``, or the first one after a
block that does something (comments before the opening ``%`` are a tape leader).

A discrete record (event, rapid, cycle, rotary) flushes the pending feed moves first,
so records keep program order.  Memory is one chunk, whatever the file length.

Canonical keys make equal what a re-post legitimately changes: code spelling
(``M03`` = ``M3``), comment text normalisation
(as ``postproc.emit.words.clean_comment`` writes them: parentheses become brackets,
whitespace collapsed, non-ASCII replaced), APT post words without G-code
meaning (``opaque``) = the comment they are written as.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Iterable, Iterator

import numpy as np

from ..model import Block, Item, Kind, Run
from ..parse.gcode_codes import canon
from ..errors import Code

NAN3 = (math.nan, math.nan, math.nan)
EVENT, RAPID, CYCLE, FEED, ROTARY, TURN = 0, 1, 2, 3, 4, 5
CHUNK_MOVES = 16384


def _norm_text(text: str) -> str:
    t = " ".join(str(text).replace("(", "[").replace(")", "]").split())
    return "".join(ch if 32 <= ord(ch) < 127 else "?" for ch in t)


_canon = canon


#: the comment the output reader puts where a capture block was (postproc.pipeline)
CAPTURE_MARK = "REPOST CAPTURE "


def event_key(e, ignore_kinds: frozenset, ignore_codes: frozenset):
    """Hashable canonical form of one event, or ``None`` when it is ignored."""
    k = e.kind
    if k == "comment" and str(e.text).startswith(CAPTURE_MARK):
        return ("capture", str(e.text)[len(CAPTURE_MARK):].strip().lower())
    if k in ignore_kinds or k == "block_delete":
        return None
    if k == "opaque" and e.code == "%":
        return None
    if k == "opaque" and e.code.upper() != "INSERT":
        k = "comment"
    named = k == "param" and str(e.text or "").lstrip().startswith("#<")
    if k in ("comment", "opaque") or named:
        if "comment" in ignore_kinds:
            return None
        # a named-parameter assignment (evaluated into the words) is compared as the
        # comment a dialect without named parameters writes for it (emit.words)
        t = _norm_text(str(e.text).replace("#<", "").replace(">", "") if named else e.text)
        return ("comment", t) if t else None
    if k in ("gcode", "mcode", "param"):
        t = " ".join(str(e.text or e.code).upper().split())
        first = _canon(t.split()[0]) if t else ""
        if first in ignore_codes or _canon(e.code) in ignore_codes:
            return None
        return (k, t)
    if k == "spindle":
        v = None if e.value is None or e.code == "off" else int(round(float(e.value)))
        return (k, e.code, v)
    if k in ("tool_change", "tool_select", "length_offset", "cutter_comp"):
        v = None if e.value is None else int(e.value)
        return (k, e.code, v)
    if k in ("stop", "program_end", "work_offset"):
        return (k, " ".join(_canon(w) for w in str(e.code).split()))
    return (k, e.code)


_AXIS_WORD = re.compile(r"([XYZ])\s*([-+]?(?:\d+\.?\d*|\.\d+))", re.IGNORECASE)
_COMMENTS = re.compile(r"\([^()]*\)|;.*$")


def _increments(b: Block) -> tuple[float, float, float]:
    """The X Y Z words of an incremental G28 / G30 block, in mm (``nan`` where absent):
    its intermediate point is where the tool is plus these, and where the tool is may
    be unknown (``nan``), which would hide a changed increment."""
    inc = [math.nan] * 3
    for letter, value in _AXIS_WORD.findall(_COMMENTS.sub(" ", b.text or "")):
        v = float(value) * (25.4 if b.modal.units == "inch" else 1.0)
        inc["XYZ".index(letter.upper())] = v
    return tuple(inc)


@dataclass
class FeedChunk:
    """Consecutive feed moves: ``start``/``end`` ``(n, 3)``, ``feed`` and ``line`` ``(n,)``,
    ``arcs`` ``{move index: Arc}`` and ``length`` the chord length of each move (0 where
    unknown)."""

    start: np.ndarray
    end: np.ndarray
    feed: np.ndarray
    line: np.ndarray
    arcs: dict = field(default_factory=dict)
    length: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.length is None:
            w = self.end - self.start
            d = np.sqrt(np.einsum("ij,ij->i", w, w))
            d[d != d] = 0.0                     # nan: an axis not known yet
            self.length = d

    def __len__(self) -> int:
        return int(self.start.shape[0])

    def split(self, k: int) -> tuple["FeedChunk", "FeedChunk"]:
        """The first ``k`` moves and the rest."""
        lo = {i: a for i, a in self.arcs.items() if i < k}
        hi = {i - k: a for i, a in self.arcs.items() if i >= k}
        return (FeedChunk(self.start[:k], self.end[:k], self.feed[:k], self.line[:k], lo,
                          self.length[:k]),
                FeedChunk(self.start[k:], self.end[k:], self.feed[k:], self.line[k:], hi,
                          self.length[k:]))

    @staticmethod
    def join(chunks: list["FeedChunk"]) -> "FeedChunk":
        if len(chunks) == 1:
            return chunks[0]
        if not chunks:
            e = np.zeros((0, 3))
            return FeedChunk(e, e, np.zeros(0), np.zeros(0, dtype=np.int64), {}, np.zeros(0))
        arcs, off = {}, 0
        for c in chunks:
            arcs.update({i + off: a for i, a in c.arcs.items()})
            off += len(c)
        return FeedChunk(np.concatenate([c.start for c in chunks]),
                         np.concatenate([c.end for c in chunks]),
                         np.concatenate([c.feed for c in chunks]),
                         np.concatenate([c.line for c in chunks]), arcs,
                         np.concatenate([c.length for c in chunks]))

    def arc_list(self) -> list:
        out = [None] * len(self)
        for i, a in self.arcs.items():
            out[i] = a
        return out


def _ffill(ends: np.ndarray, pos) -> tuple[np.ndarray, np.ndarray]:
    """Starts and filled ends of moves whose raw targets are ``ends`` (``nan`` = axis not
    programmed: it keeps its previous value), starting at ``pos``."""
    filled = ends
    if np.isnan(ends).any():
        filled = np.array(ends, dtype=float)
        n = len(filled)
        for j in range(3):
            col = filled[:, j]
            bad = np.isnan(col)
            if bad.any():
                idx = np.where(bad, -1, np.arange(n))
                np.maximum.accumulate(idx, out=idx)
                col[:] = np.where(idx < 0, pos[j], col[np.maximum(idx, 0)])
    starts = np.empty_like(filled)
    starts[0] = pos
    starts[1:] = filled[:-1]
    return starts, filled


def expand_cycles_for_output(items: Iterable[Item], dialect) -> Iterator[Item]:
    """The verification hook of cycle expansion: ``items`` with every canned cycle that
    ``dialect`` (the output's) lacks replaced by the moves the writer writes for it
    (:func:`postproc.emit.cycle_moves.expand_cycles`), so the input's cycle and the
    output's moves are compared as the same motion."""
    from ..emit.cycle_moves import expand_cycles

    if getattr(dialect, "cycles", None) is None:
        return iter(items)
    return expand_cycles(items, dialect)


def records(items: Iterable[Item], *, file: str = "<output>", **kw) -> Iterator[tuple]:
    """:func:`_records` with the capture blocks of a posted program checked (they are
    read back as ``("capture", "on" | "off")`` marks, :data:`CAPTURE_MARK`): they
    alternate, on first, off last; every feed move lies between an on and an off; an
    on is followed by a feed move or cycle before any rapid; an off comes right after a
    feed move or cycle.  A violation is RP701 at the capture block's line of ``file``."""
    from ..errors import ReposError

    open_, need_feed, last = False, False, None
    used, first_feed = False, 0           # a capture mark seen; line of a feed before one
    for r in _records(items, **kw):
        kind = r[0]
        if kind == EVENT and len(r[1]) == 1 and r[1][0][0] == "capture":
            what, line = r[1][0][1], r[2]
            bad = None
            if what == "on" and open_:
                bad = "a second capture start without an end"
            elif what == "off" and not open_:
                bad = "a capture end without a start"
            elif what == "off" and (last not in (FEED, CYCLE) or need_feed):
                bad = "the capture end is not right after the last feed move or cycle"
            if not used and first_feed:
                line, bad = first_feed, "a feed move before the capture start"
            if bad:
                raise ReposError(Code.VERIFY_FAILED, f"capture blocks: {bad}", file=file,
                                 line=line, col=1)
            open_, need_feed, used = what == "on", what == "on", True
            continue
        if kind == FEED and len(r[1]):
            if not open_ and used:
                raise ReposError(Code.VERIFY_FAILED,
                                 "capture blocks: a feed move outside the capture",
                                 file=file, line=int(r[1].line[0]), col=1)
            first_feed = first_feed or int(r[1].line[0])
            need_feed = False
        elif kind == CYCLE:
            need_feed = False               # cutting too (outside a run-scope capture)
        elif kind == RAPID and need_feed:
            raise ReposError(Code.VERIFY_FAILED,
                             "capture blocks: the capture starts before a rapid, not at "
                             "a feed move or cycle", file=file, line=r[2], col=1)
        last = kind
        yield r
    if open_:
        raise ReposError(Code.VERIFY_FAILED, "capture blocks: the capture is never ended",
                         file=file)


def _records(items: Iterable[Item], *, ignore_kinds=("program_number",), ignore_codes=(),
             input_dialect: str = "rs274", curve_tol_mm: float = 1e-4,
             chunk_moves: int = CHUNK_MOVES, expand_cycles_for=None) -> Iterator[tuple]:
    """Stream ``items`` once, yielding the records of the module docstring.

    ``input_dialect`` is accepted for existing callers and not needed (readers give
    cycle ``P`` in seconds whatever the dialect); NURBS moves are sampled into chords
    within ``curve_tol_mm``.
    ``expand_cycles_for``: the output dialect; a cycle it lacks is recorded as
    the moves its writer expands it into (:func:`expand_cycles_for_output`).
    """
    if expand_cycles_for is not None:
        items = expand_cycles_for_output(items, expand_cycles_for)
    ik = frozenset(ignore_kinds)
    ic = frozenset(_canon(c) for c in ignore_codes)
    no_dwell = "dwell" in ik
    FEEDK, ARCK, DWELL, RAPIDK, CYCLEK, CURVEK = (Kind.FEED, Kind.ARC, Kind.DWELL, Kind.RAPID,
                                                  Kind.CYCLE, Kind.CURVE)
    pos = NAN3
    started = False                       # a block before: a later % closes the program
    opened = False                        # the opening % seen: the next one closes
    p_end: list = []
    p_feed: list = []
    p_line: list = []
    p_arc: dict = {}

    add_end, add_feed, add_line = p_end.append, p_feed.append, p_line.append

    def flush():
        nonlocal pos, p_arc
        if not p_end:
            return None
        ends = np.array(p_end, dtype=float).reshape(-1, 3)
        starts, filled = _ffill(ends, pos)
        pos = tuple(float(v) for v in filled[-1])
        ch = FeedChunk(starts, ends, np.array(p_feed, dtype=float),
                       np.array(p_line, dtype=np.int64), p_arc)
        p_end.clear(); p_feed.clear(); p_line.clear()
        p_arc = {}
        return (FEED, ch)

    for it in items:
        if isinstance(it, Run):
            if len(it) == 0:
                continue
            r = flush()
            if r is not None:
                yield r
            poly = it.polyline
            n = len(it)
            for k in range(0, n, chunk_moves):
                e = min(k + chunk_moves, n)
                yield (FEED, FeedChunk(poly[k:e], poly[k + 1:e + 1],
                                       np.full(e - k, it.modal.feed_mm_min or 0.0),
                                       np.asarray(it.lines[k:e], dtype=np.int64)))
            pos = tuple(float(v) for v in it.points[-1])
            started = True
            continue
        b: Block = it
        kind = b.kind
        if (kind is FEEDK or kind is ARCK) and not b.events and b.machine_move is None \
                and not b.rotary:
            if kind is ARCK:                  # fast path: plain feed / arc move
                p_arc[len(p_end)] = b.arc
            add_end(b.target or NAN3)
            add_feed(b.modal.feed_mm_min or 0.0)
            add_line(b.line)
            if len(p_end) >= chunk_moves:
                started = True
                yield flush()
            continue
        if b.events or kind is DWELL or kind is not Kind.OTHER:
            r = flush()
            if r is not None:
                started = True
                yield r
        if b.events:
            if any(e.kind == "opaque" and e.code == "%" for e in b.events):
                if started or opened:
                    break                     # the closing %: nothing after it runs
                opened = True                 # the opening % (a leader may precede it)
            keys = [k for k in (event_key(e, ik, ic) for e in b.events) if k is not None]
        else:
            keys = []
        if kind is not Kind.OTHER or any(k[0] != "comment" for k in keys):
            started = True                    # comments before the opening % may lead
        if b.block_delete:
            keys.append(("block_delete",))
        if kind is DWELL and not no_dwell:
            keys.append(("dwell", round(float(b.dwell_s or 0.0), 3)))
        if keys:
            yield (EVENT, tuple(sorted(keys, key=repr)), b.line, pos)
        if kind is Kind.OTHER or kind is DWELL:
            continue
        tgt = b.target if b.target is not None else NAN3
        if b.rotary:
            yield (ROTARY, tuple((a, float(v)) for a, v in b.rotary), b.line,
                   tuple(p if math.isnan(v) else v for v, p in zip(tgt, pos)))
        if b.machine_move or kind is RAPIDK:
            pt = tuple(b.via) + tuple(tgt) if b.via is not None else tuple(tgt)
            if b.machine_move in ("G28", "G30") and not b.modal.absolute:
                pt += _increments(b)
            yield (RAPID, pt, b.line)
        elif kind is CYCLEK and b.cycle is not None:
            # readers give G-code cycles (APT ones translated, P in seconds); a cycle
            # type no table maps stays in its APT form and is compared as written
            code, params = b.cycle.code, b.cycle.params
            params = tuple((a.upper(), round(float(v), 6)) for a, v in params)
            feed = b.modal.feed_mm_min
            yield (CYCLE, (_canon(code), params, tgt[0], tgt[1], tgt[2], b.cycle.retract_mode,
                           float("nan") if feed is None else float(feed), b.modal.feed_mode),
                   b.line)
        elif kind is CURVEK and b.curve is not None:
            from ..emit.curves import sample_curve

            pts = sample_curve(b.curve, curve_tol_mm)
            if b.target is not None:
                pts[-1] = b.target
            pts[0] = [p if not math.isnan(p) else q for p, q in zip(pos, pts[0])]
            m = len(pts) - 1
            yield (FEED, FeedChunk(pts[:-1], pts[1:], np.full(m, b.modal.feed_mm_min or 0.0),
                                   np.full(m, b.line, dtype=np.int64)))
        elif kind is FEEDK or kind is ARCK:   # feed / arc with events: one move
            if kind is ARCK:
                p_arc[0] = b.arc
            p_end.append(tgt)
            p_feed.append(b.modal.feed_mm_min or 0.0)
            p_line.append(b.line)
            yield flush()
            continue
        pos = tuple(float(v) if not math.isnan(v) else p for v, p in zip(tgt, pos)) \
            if not b.machine_move else tuple(float(v) for v in tgt)
    r = flush()
    if r is not None:
        yield r


@dataclass
class Extract:
    """Every record of one program held in memory (tests, ``postproc.emit.bench``);
    :func:`postproc.verify.verify_programs` streams instead."""

    records: list = field(default_factory=list)

    def __iter__(self):
        return iter(self.records)


def extract(items: Iterable[Item], **kw) -> Extract:
    """All :func:`records` of ``items`` in a list."""
    return Extract(list(records(items, **kw)))
