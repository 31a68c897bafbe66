"""The reader's handling of ``CYCLE/`` statements and the holes inside a cycle.

A mixin of :class:`postproc.parse.apt._Reader` (it uses the reader's modal state,
position, error locator and block queue); the meaning of the cycle words is in
:mod:`postproc.parse.apt_cycles`, documented in docs/input-apt.md.
"""

from __future__ import annotations

from ..model import Block, Event, Kind
from . import apt_words as W
from .apt_cycles import CycleError, hole_cycle, parse_cycle
from .apt_lex import Statement
from .apt_syntax import Parsed


class CycleStatements:
    """CYCLE/type,..., CYCLE/OFF, units changes inside a cycle, and cycle holes."""

    @property
    def in_cycle(self) -> bool:
        return self.spec is not None or self.cycle is not None

    def _cycle(self, st: Statement, p: Parsed) -> Block:
        """CYCLE/type,... (apt_cycles.py), CYCLE/OFF; types not in the table stay in
        APT form (``apt_words.cycle``) for a dialect's ``apt_cycles`` mapping."""
        a = p.args
        if a and a[0] == "OFF" and len(a) == 1:
            return self._cycle_off(st)
        spec = None
        if a and isinstance(a[0], str):
            try:
                spec = parse_cycle(a, self.scale, self.s.max_abs_mm)
            except CycleError as e:
                col = p.cols[e.index] if 0 <= e.index < len(p.cols) else 1
                raise self.error(st, e.code, e.message, col, e.hint) from None
        opaque = Event("opaque", "CYCLE", text=st.stmt.strip())
        if spec is None:
            try:
                c = W.cycle(p, self.scale)
            except W.WordError as e:
                col = p.cols[e.index] if 0 <= e.index < len(p.cols) else 1
                raise self.error(st, e.code, e.message, col, e.hint) from None
            if c is not None:
                self.cycle, self.spec = c, None
                self._set(cycle_return=c.retract_mode)
            return self._other(st, [opaque])
        events = [opaque]
        self.spec, self.cycle = spec, None
        if spec.feed is not None:
            f, mode = spec.feed
            if f > (self.s.max_feed_mm_min if mode == "per_min" else self.s.max_abs_mm):
                raise self.error(st, 105, f"cycle feed {f:g} is beyond the limit", 1,
                                 "ReadSettings.max_feed_mm_min bounds feeds")
            if self.saved_feed is None and self.modal.feed_mm_min is not None:
                self.saved_feed = (self.modal.feed_mm_min, self.modal.feed_mode)
            if mode != self.modal.feed_mode:
                events.append(Event("feed_mode", mode))
            self._set(feed_mm_min=f, feed_mode=mode)
        self._set(cycle_return=spec.retract_mode)
        return self._other(st, events)

    def _cycle_off(self, st: Statement) -> Block:
        """CYCLE/OFF: G80; the feed before a cycle that set its own comes back."""
        self.cycle = self.spec = None
        events = [Event("cycle_off")]
        if self.saved_feed is not None:
            f, mode = self.saved_feed
            self.saved_feed = None
            if mode != self.modal.feed_mode:
                events.append(Event("feed_mode", mode))
            self._set(feed_mm_min=f, feed_mode=mode)
        if self.modal.motion != "":
            self._set(motion="")
        return self._other(st, events)

    def _cycle_break(self, st: Statement) -> None:
        """A units change inside a cycle: the cycle is ended before it (G80) and
        restarted, fully written, at the next hole (controllers keep a running
        cycle's R and initial level in the old units)."""
        if self.modal.motion != "":
            self._set(motion="")
        self._before.append(Block(Kind.OTHER, st.line, st.text, self.modal,
                                  events=(Event("cycle_off"),)))

    def _warn(self, text: str) -> None:
        if text not in self.warnings:
            self.warnings.append(text)

    def _hole(self, st: Statement, top: tuple[float, float, float]) -> Block:
        """One GOTO/ inside a translated cycle: the G-code reader's cycle block."""
        m = self.modal
        v = m.tool_vector
        if v is not None and (abs(v[0]) > 1e-9 or abs(v[1]) > 1e-9 or v[2] < 0):
            raise self.error(st, 207, f"canned cycle along the tool axis ({v[0]:.6g}, {v[1]:.6g}, "
                                      f"{v[2]:.6g}): cycles drill along +Z", 1,
                             "expand the cycle into GOTO/ moves in the CAM system")
        if m.feed_mm_min is None:
            raise self.error(st, 206, "cycle hole before any FEDRAT/ (and no feed in its CYCLE/)",
                             1,
                             "give the feed with FEDRAT/ or MMPM,f in the CYCLE/ statement")
        z0 = self.pos[2]
        try:
            cyc, after, plane = hole_cycle(self.spec, top[2], z0, self._warn)
        except CycleError as e:
            raise self.error(st, 207, e.message, 1, e.hint) from None
        if plane is not None and not abs(z0 - plane) <= 1e-9:
            self._to_retract_plane(st, top, plane)
        if self.modal.motion != cyc.code:
            self._set(motion=cyc.code)
        self.pos = (top[0], top[1], after)
        return Block(Kind.CYCLE, st.line, st.text, self.modal, self.pos, (), None, cyc, None,
                     self.modal.tool_vector)

    def _to_retract_plane(self, st: Statement, hole, plane: float) -> None:
        """Rapids that put the tool at the RTRCTO plane before a G98 hole, so the
        controller's initial level is that plane: straight up (or from an unknown
        Z) where the tool is; down only over the hole."""
        x, y, z0 = self.pos
        self._set(motion="G0")
        tv = self.modal.tool_vector
        if z0 == z0 and plane < z0 and (x, y) != (hole[0], hole[1]):
            x, y = hole[0], hole[1]
            self._before.append(Block(Kind.RAPID, st.line, st.text, self.modal, (x, y, z0),
                                      tool_vector=tv))
        self._before.append(Block(Kind.RAPID, st.line, st.text, self.modal, (x, y, plane),
                                  tool_vector=tv))
        self.pos = (x, y, plane)
