"""Canned cycles expanded into the moves they stand for, for a dialect that lacks the cycle.

A model cycle block (:class:`~postproc.model.Cycle`, G17 only) becomes plain
blocks -- rapids, feeds, dwells and spindle / stop events -- with the motion of
RS274NGC's canonical cycle (LinuxCNC ``interp_cycles.cc``; the same for every
hole of an ``L`` repeat):

* positioning (``CYCLE_MACRO``): above R, rapid to the hole XY at the current Z,
  then down to R; below R (only before the first hole), rapid up to R first;
* ``G81`` feed to Z; ``G82`` and dwell ``P``; ``G73`` pecks of ``Q`` with a
  rapid back by the peck clearance, ``G83`` with a rapid back to R and down to
  the last depth + clearance (clearance 1 mm, 0.05 inch in inch programs: the
  LinuxCNC defaults of ``G73_PECK_CLEARANCE`` / ``G83_PECK_CLEARANCE``);
* ``G74`` / ``G84`` feed to Z, ``M5``, reverse spindle, dwell ``P``, feed out to the
  clear plane, ``M5``, spindle back (a floating-holder tap: the feed is the
  cycle's F, not spindle-synchronised);
* ``G85`` feed to Z and back to R; ``G86`` feed, dwell, ``M5``, rapid out,
  spindle restarted; ``G89`` feed, dwell, feed out;
* ``G88`` feed, dwell, ``M5``, ``M0`` (the operator retracts by hand), then --
  unlike LinuxCNC, whose interpreter assumes the tool at the clear plane -- a
  rapid to the clear plane and the spindle restarted;
* ``G87`` back boring: at R shift by ``I J``, ``M5`` ``M19``, rapid to Z, back to the
  hole, spindle on, feed to ``K`` and back to Z, ``M5`` ``M19``, shift, rapid to the
  clear plane, back to the hole, spindle on;
* ``G76`` (Fanuc fine boring): feed to Z, dwell ``P``, ``M19``, shift ``+X`` by ``Q``
  (Fanuc parameter RD1 = RD2 = 0), rapid to the clear plane, shift back, spindle on.

Then the tool is at the clear plane: the initial Z (``G98``) or R (``G99``), the
block's ``target``.  The verifier expands the input's cycles with this same
module (:func:`expand_cycles`) when the output dialect lacks them, so both
sides are compared as the same moves.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Iterable, Iterator

from ..errors import Code, ReposError
from ..model import MM_PER_INCH, Block, Event, Item, Kind, Plane
from .cycles import gcode_cycle

#: RS274NGC / Fanuc cycles this module can expand
EXPANDABLE = frozenset({"G73", "G74", "G76", "G81", "G82", "G83", "G84", "G85", "G86", "G87",
                        "G88", "G89"})
_MAX_BLOCKS = 100_000                 # per cycle block: bounds a tiny Q on a deep hole, a huge L


def peck_clearance_mm(units: str) -> float:
    """LinuxCNC 2.9's G73/G83 peck clearance (``G83_RAPID_DELTA``): 0.010 inch, in any units."""
    return 0.010 * MM_PER_INCH


class _Moves:
    """Collects the expansion of one cycle block (positions absolute mm)."""

    def __init__(self, b: Block, feed: float | None, pos, orient: str, where: dict) -> None:
        self.b = b
        self.where = where
        self.pos = tuple(pos)
        self.line = b.line
        self.text = b.text
        self.out: list[Block] = []
        self.rapid_modal = replace(b.modal, motion="G0")
        self.feed_modal = replace(b.modal, motion="G1", feed_mm_min=feed)
        self.spindle = b.modal.spindle if b.modal.spindle in ("cw", "ccw") else "cw"
        self.rpm = b.modal.spindle_rpm
        self.pending = b.events
        self.orient = Event("mcode", orient.split()[0], text=orient)

    def _move(self, kind: Kind, modal, x, y, z) -> None:
        if (x, y, z) != self.pos:           # a canonical move of length 0 is not written
            self.pos = (x, y, z)
            events, self.pending = self.pending, ()     # the cycle block's own events
            self._add(Block(kind, self.line, self.text, modal, (x, y, z), events=events))

    def _add(self, b: Block) -> None:
        if len(self.out) >= _MAX_BLOCKS:
            raise ReposError(Code.NOT_WRITABLE_IN_DIALECT,
                             f"canned cycle {self.b.cycle.code} expands to more than "
                             f"{_MAX_BLOCKS} moves", **self.where,
                             hint="give a larger Q or a smaller repeat count")
        self.out.append(b)

    def rapid(self, x, y, z) -> None:
        self._move(Kind.RAPID, self.rapid_modal, x, y, z)

    def feed(self, x, y, z) -> None:
        self._move(Kind.FEED, self.feed_modal, x, y, z)

    def dwell(self, seconds: float | None) -> None:
        if seconds:
            self._add(Block(Kind.DWELL, self.line, self.text, self.feed_modal,
                            dwell_s=float(seconds)))

    def event(self, *events: Event, text: str = "") -> None:
        """An event block; its text is the codes it stands for (the writer writes a
        spindle event's words as its G-code source block wrote them)."""
        self._add(Block(Kind.OTHER, self.line, text, self.b.modal, events=tuple(events)))

    def codes(self, *events: Event) -> None:
        words = {"off": "M5", "cw": "M3", "ccw": "M4"}
        self.event(*events, text=" ".join(words.get(e.code, e.code) for e in events))

    def spindle_off(self) -> Event:
        return Event("spindle", "off", self.rpm)

    def spindle_on(self, direction: str | None = None) -> Event:
        return Event("spindle", direction or self.spindle, self.rpm)


def _hole(m: _Moves, code: str, x: float, y: float, r: float, z: float, clear: float,
          p: dict) -> None:
    """The moves of one hole from (x, y, R) (module docstring)."""
    q, dwell = p.get("Q"), p.get("P")
    if code in ("G73", "G83"):
        clr = peck_clearance_mm(m.b.modal.units)
        depth = r - q
        while depth > z:
            m.feed(x, y, depth)
            if code == "G83":
                m.rapid(x, y, r)
            m.rapid(x, y, depth + clr)
            depth -= q
        m.feed(x, y, z)
        m.rapid(x, y, clear)
    elif code in ("G74", "G84"):
        fwd = "ccw" if code == "G74" else "cw"
        rev = "cw" if code == "G74" else "ccw"
        m.feed(x, y, z)
        m.codes(m.spindle_off())
        m.codes(m.spindle_on(rev))
        m.dwell(dwell)
        m.feed(x, y, clear)
        m.codes(m.spindle_off())
        m.codes(m.spindle_on(fwd))
    elif code in ("G81", "G82", "G86", "G88", "G89"):
        m.feed(x, y, z)
        if code != "G81":
            m.dwell(dwell)
        if code == "G86":
            m.codes(m.spindle_off())
            m.rapid(x, y, clear)
            m.codes(m.spindle_on())
        elif code == "G88":
            m.codes(m.spindle_off())
            m.codes(Event("stop", "M0"))
            m.rapid(x, y, clear)
            m.codes(m.spindle_on())
        elif code == "G89":
            m.feed(x, y, clear)
        else:
            m.rapid(x, y, clear)
    elif code == "G85":
        m.feed(x, y, z)
        m.feed(x, y, r)
        m.rapid(x, y, clear)
    elif code == "G87":
        ox, oy, k = x + p.get("I", 0.0), y + p.get("J", 0.0), p.get("K", z)
        orient = m.orient
        m.rapid(ox, oy, r)
        m.codes(m.spindle_off())
        m.codes(orient)
        m.rapid(ox, oy, z)
        m.rapid(x, y, z)
        m.codes(m.spindle_on())
        m.feed(x, y, k)
        m.feed(x, y, z)
        m.codes(m.spindle_off())
        m.codes(orient)
        m.rapid(ox, oy, z)
        m.rapid(ox, oy, clear)
        m.rapid(x, y, clear)
        m.codes(m.spindle_on())
    elif code == "G76":
        m.feed(x, y, z)
        m.dwell(dwell)
        m.codes(m.orient)
        m.rapid(x + (q or 0.0), y, z)
        m.rapid(x + (q or 0.0), y, clear)
        m.rapid(x, y, clear)
        m.codes(m.spindle_on())


def cycle_moves(b: Block, pos, where: dict, *, orient: str = "M19") -> list[Block]:
    """The blocks one cycle block stands for, starting from ``pos`` (absolute mm, ``nan``
    unknown); a located RP501 where the motion cannot be known."""
    code, params, feed = gcode_cycle(b.cycle, b.target, where=where)
    if code not in EXPANDABLE:
        raise ReposError(Code.NOT_WRITABLE_IN_DIALECT,
                         f"canned cycle {code} cannot be expanded into moves", **where)
    if b.modal.plane is not Plane.XY:
        raise ReposError(Code.NOT_WRITABLE_IN_DIALECT,
                         f"canned cycle {code} outside G17 cannot be expanded", **where)
    p = dict(params)
    if code == "G87" and not b.modal.absolute:
        raise ReposError(Code.NOT_WRITABLE_IN_DIALECT,
                         "incremental G87 cannot be expanded into moves", **where,
                         hint="post it in absolute mode (G90)")
    r, z, clear = p["R"], p["Z"], float(b.target[2])
    if math.isnan(clear) or math.isnan(float(pos[2])):
        raise ReposError(Code.NOT_WRITABLE_IN_DIALECT,
                         f"{code} from an unknown Z cannot be expanded into moves", **where,
                         hint="move to a known Z before the cycle")
    reps = int(round(p.get("L", 1.0)))
    x0, y0, cz = float(pos[0]), float(pos[1]), float(pos[2])
    m = _Moves(b, feed if feed is not None else b.modal.feed_mm_min, (x0, y0, cz), orient,
               where)
    tx, ty = float(b.target[0]), float(b.target[1])
    if b.modal.absolute or reps == 1:
        holes = ((tx, ty) for _ in range(reps))
    else:                                   # incremental repeats: evenly spaced holes
        holes = ((x0 + (tx - x0) * k / reps, y0 + (ty - y0) * k / reps)
                 for k in range(1, reps + 1))
    if cz < r:
        m.rapid(x0, y0, r)                  # below R: straight up first
        cz = r
    for i, (x, y) in enumerate(holes):
        if i == 0 and cz > r:
            m.rapid(x, y, cz)
            m.rapid(x, y, r)
        else:
            m.rapid(x, y, clear)
            m.rapid(x, y, r)
        _hole(m, code, x, y, r, z, clear, p)
    if m.pending:
        m.event(*m.pending, text=b.text)
    return m.out


def expand_cycles(items: Iterable[Item], dialect, *, file: str = "",
                  warn=None) -> Iterator[Item]:
    """``items`` with every cycle block whose G code is not in ``dialect.cycles`` replaced
    by its moves (:func:`cycle_moves`, spindle orient as ``dialect.spindle_orient``);
    ``warn`` gets one warning per expanded cycle code."""
    keep = frozenset(dialect.cycles)
    orient = getattr(dialect, "spindle_orient", "M19")
    pos = [math.nan] * 3
    warned: set[str] = set()
    for it in items:
        if not isinstance(it, Block):
            if len(it):
                pos = [float(v) for v in it.points[-1]]
            yield it
            continue
        if it.kind is Kind.CYCLE and it.cycle is not None:
            where = {"file": file, "line": it.line, "source_line": it.text}
            code = gcode_cycle(it.cycle, it.target, where=where)[0] \
                if it.cycle.code.upper().startswith("G") else it.cycle.code.upper()
            if code not in keep and code in EXPANDABLE:
                if warn is not None and code not in warned:
                    warned.add(code)
                    warn(f"canned cycle {code} written as moves: dialect {dialect.name} lacks it "
                         f"(if the controller runs {code}, add it to cycles in a "
                         "--dialect-config file to keep it a cycle)")
                for nb in cycle_moves(it, pos, where, orient=orient):
                    if nb.target is not None:
                        pos = [p if math.isnan(v) else float(v) for v, p in zip(nb.target, pos)]
                    yield nb
                continue
        if it.target is not None:
            if it.machine_move:
                pos = [float(v) for v in it.target]
            else:
                pos = [p if math.isnan(v) else float(v) for v, p in zip(it.target, pos)]
        yield it
