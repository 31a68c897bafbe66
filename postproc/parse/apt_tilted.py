"""The reader's handling of a ``CIRCLE/`` about an axis not along X, Y or Z.

A mixin of :class:`postproc.parse.apt._Reader` (it uses the reader's modal state,
position, error locator and block queue); the geometry is
:func:`postproc.parse.apt_geom.tilted_arc_points`, documented in docs/input-apt.md
("Tilted CIRCLE/ arcs").
"""

from __future__ import annotations

from ..model import Block, Event, Kind
from .apt_geom import ArcError, tilted_arc_points
from .apt_lex import Statement
from .apt_syntax import Parsed

#: points one tilted CIRCLE/ may become (bounds what crafted input can cost)
MAX_ARC_POINTS = 100_000


class TiltedCircles:
    """A tilted CIRCLE/ + its end GOTO/ -> straight feed blocks within the chord tolerance."""

    def _tilted_circle(self, st: Statement, nxt: Statement, q: Parsed, center, axis, end,
                       radius) -> Block:
        """A CIRCLE/ about an axis not along X, Y or Z: straight feed moves within
        ``ReadSettings.arc_chord_tol_mm`` (docs/input-apt.md), the stretch's tool vector
        on every point; the first moves wait in ``_before``, the last is returned."""
        try:
            pts = tilted_arc_points(self.pos, center, axis, end, radius,
                                    left_handed=self.left_handed, tol_mm=self.s.arc_chord_tol_mm,
                                    max_points=MAX_ARC_POINTS)
        except ArcError as e:
            raise self.error(st, e.code, e.message, 1, e.hint) from None
        before = self.modal.tool_vector
        self._tool_vector(nxt, q)
        if self.modal.tool_vector != before:
            raise self.error(nxt, 501, "the tool vector changes along a CIRCLE/ in a tilted plane",
                             1,
                             "3+2 arcs keep one tool vector; write the vector before the CIRCLE/")
        if self.modal.motion != "G1":
            self._set(motion="G1")
        self.pos = end
        text = st.text + "\n" + nxt.text
        events = tuple(Event("comment", text=c) for c in st.comments + nxt.comments)
        self._comments_done = True
        mo, tv = self.modal, self.modal.tool_vector
        blocks = [Block(Kind.FEED, st.line, text, mo, pt, events if i == 0 else (),
                        tool_vector=tv) for i, pt in enumerate(pts)]
        self._before.extend(blocks[:-1])
        return blocks[-1]
