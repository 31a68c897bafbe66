"""APT / CLDATA reader: CL text in, :class:`~postproc.model.Program` out (streamed).

Pipeline per statement: :mod:`apt_lex` joins ``$`` continuations and splits
comments; :mod:`apt_syntax` parses (regular-expression fast paths for ``GOTO/``,
plain post words, ``FEDRAT/`` and all-number keyword statements, each returning
exactly the grammar's parse; the Lark grammar ``grammars/apt.lark`` for everything
else, and for everything with ``ReadSettings.strict_lark``); this module interprets the
statement against the modal state and yields one :class:`Block` per statement
(``CIRCLE/`` + its end ``GOTO/`` and ``NURBS/`` + ``KNOT/`` + ``CNTRL/`` form one
block each).  What is read, kept and refused is documented in docs/input-apt.md.
"""

from __future__ import annotations

import math
import re
from dataclasses import replace
from typing import Iterator

from ..errors import Code, ReposError
from ..model import NAN, Block, Cycle, Event, Kind, Modal, Program, ProgramInfo
from . import apt_words as W
from .apt_cycle_reader import CycleStatements
from .apt_cycles import CycleSpec
from .apt_geom import AXIS_UNIT_TOL, ArcError, Frame, circle_arc, nx_knot_vector, unit
from .apt_lex import Statement, locate, statements
from .apt_msys import MSYS_MODES, flipped, flips_only
from .apt_syntax import (GOTO_RE, AptSyntaxError, Parsed, fast_goto, fast_keyword, fast_post,
                         major_word, parse)
from .apt_tilted import TiltedCircles
from .settings import ReadSettings

__all__ = ["read_apt", "detect_dialect"]

MM_PER_INCH = 25.4
#: control points one NURBS/ block may hold (bounds what crafted input can cost)
MAX_NURBS_POINTS = 100_000
#: distinct modal states kept for interning (5-axis files change the vector often)
_INTERN_LIMIT = 4096

#: major words this reader interprets; a statement starting with any other word
#: that the grammar cannot parse is kept verbatim as an opaque event
KNOWN_WORDS = frozenset({
    "GOTO", "FROM", "GODLTA", "CIRCLE", "FEDRAT", "RAPID", "MULTAX", "NURBS", "KNOT",
    "CNTRL", "MSYS", "UNITS", "UNIT", "END", "FINI", "PARTNO", "PPRINT", "INSERT",
    "TPRINT", "SPINDL", "COOLNT", "LOADTL", "LOAD", "SELECT", "CUTCOM", "CYCLE", "DELAY",
    "STOP", "OPSTOP"})

_NX_RE = re.compile(r"^[ \t]*(TOOL[ \t]+PATH[ \t]*/|\$\$ centerline data)", re.M | re.I)
_PARTNO_RE = re.compile(r"^[ \t]*PARTNO\b[ \t]*/?(.*)$", re.M | re.I)


def detect_dialect(head: str) -> str:
    """``nx`` when the text looks like Siemens NX CLSF (``TOOL PATH/`` or NX's
    ``$$ centerline data`` line), else ``apt`` (CATIA, SolidWorks, generic)."""
    return "nx" if _NX_RE.search(head) else "apt"


def read_apt(stream, *, file: str = "<input>", settings: ReadSettings = ReadSettings()) -> Program:
    """Read an APT/CL program from a seekable text stream; blocks stream lazily."""
    head = stream.read(8192)
    stream.seek(0)
    dialect = settings.input_dialect if settings.input_dialect in ("nx",
                                                                   "apt") else detect_dialect(head)
    m = _PARTNO_RE.search(head)
    name = m.group(1).strip() or None if m else None
    info = ProgramInfo(file=file, format="apt", dialect=dialect, program_name=name)
    # MSYS handling: "auto" (default: "apply" except a frame flip a 3-axis program
    # does not need, see apt_msys.py), "apply" (the model's contract) or "keep"
    # (coordinates stay in the MSYS frame as written).
    msys = settings.apt_msys
    if msys not in MSYS_MODES:
        raise ReposError(Code.INVALID_SETTINGS_VALUE, f"invalid apt_msys setting {msys!r}",
                         file=file,
                         hint='use "auto", "apply" or "keep"')
    keep_flips = msys == "auto" and flips_only(stream, max_line_length=settings.max_line_length)
    program = Program(info=info)
    reader = _Reader(stream, file, settings, dialect, msys != "keep", keep_flips=keep_flips,
                     warnings=program.warnings)
    program.items = reader.blocks()
    return program


class _Reader(CycleStatements, TiltedCircles):
    def __init__(self, stream, file: str, settings: ReadSettings, dialect: str,
                 apply_msys: bool = True, *, keep_flips: bool = False,
                 warnings: list[str] | None = None):
        self.stream, self.file, self.s = stream, file, settings
        self.apply_msys = apply_msys
        self.keep_flips = keep_flips
        self.warnings = warnings if warnings is not None else []
        self.left_handed = dialect == "nx"
        self.lim = settings.max_abs_mm
        self.modal = Modal()
        self._intern: dict[Modal, Modal] = {self.modal: self.modal}
        self._interned_ids: set[int] = {id(self.modal)}
        self._trans: dict[tuple, Modal] = {}
        self.pos: tuple[float, float, float] = (NAN, NAN, NAN)
        self.rapid_next = False
        self.frame: Frame | None = None
        self.scale = 1.0
        self.cycle: Cycle | None = None          # an APT cycle kept as written (not in the table)
        self.spec: CycleSpec | None = None       # a cycle translated to G73/G81-G89
        self.saved_feed: tuple | None = None     # (feed, mode) before a cycle's own feed
        self._before: list[Block] = []           # blocks to yield before the current one
        self.last_coolant = "flood"
        self.tv_cl: tuple[float, float, float] | None = None   # tool vector as written (CL frame)
        self._pending: Statement | None = None
        self._comments_done = False

    # ---- errors ---------------------------------------------------------------
    def error(self, st: Statement, code: int, message: str, col: int = 1,
              hint: str | None = None) -> ReposError:
        line, c, src = locate(st, col)
        return ReposError(code, message, file=self.file, line=line, col=c, source_line=src,
                          hint=hint)

    def _set(self, **changes) -> None:
        """Replace the modal state; unchanged -> same object, known states interned.

        Single-field transitions between interned states are cached by object id
        (interned objects stay alive until both caches are cleared together)."""
        m = self.modal
        key = None
        if len(changes) == 1 and id(m) in self._interned_ids:
            (k, v), = changes.items()
            key = (id(m), k, v)
            got = self._trans.get(key)
            if got is not None:
                self.modal = got
                return
        if all(getattr(m, k) == v for k, v in changes.items()):
            return
        vals = {f: getattr(m, f) for f in _FIELDS}
        vals.update(changes)
        new = Modal(**vals)
        if "tool_vector" in changes:          # 5-axis: nearly every vector is new
            self.modal = new
            return
        got = self._intern.get(new)
        if got is None:
            if len(self._intern) >= _INTERN_LIMIT:
                self._intern.clear()
                self._interned_ids.clear()
                self._trans.clear()
                key = None
            self._intern[new] = got = new
            self._interned_ids.add(id(new))
        if key is not None:
            self._trans[key] = got
        self.modal = got

    # ---- statement stream ----------------------------------------------------
    def _statements(self) -> Iterator[Statement]:
        src = statements(self.stream, file=self.file, max_line_length=self.s.max_line_length)
        for st in src:
            while self._pending is not None:
                p, self._pending = self._pending, None
                yield p
            yield st
        while self._pending is not None:
            p, self._pending = self._pending, None
            yield p

    def _parse(self, st: Statement) -> Parsed | None:
        """The parsed statement, ``None`` for an unknown word kept verbatim."""
        p = None
        if not self.s.strict_lark:
            p = fast_goto(st.stmt) or fast_post(st.stmt) or fast_keyword(st.stmt)
        if p is None:
            try:
                p = parse(st.stmt)
            except AptSyntaxError as e:
                w = major_word(st.stmt)
                if w and w not in KNOWN_WORDS and "/" in st.stmt:
                    return None
                raise self.error(st, 112, e.message, e.col, e.hint) from None
        a = p.args
        if a:
            try:
                finite = math.isfinite(math.fsum(a))
            except (TypeError, OverflowError):   # words among the arguments / huge values
                finite = all(isinstance(v, str) or math.isfinite(v) for v in a)
            if not finite:
                for i, v in enumerate(a):
                    if not isinstance(v, str) and not math.isfinite(v):
                        raise self.error(st, 105, "number out of range (infinite)", p.cols[i])
        return p

    def blocks(self) -> Iterator[Block]:
        it = self._statements()
        self._it = it
        count = 0
        goto_match = None if self.s.strict_lark else GOTO_RE.match
        for st in it:
            count += 1
            stmt = st.stmt
            if goto_match is not None and not st.comments:
                m = goto_match(stmt)
                if m is not None:
                    b = self._goto_fast(st, m)
                    if b is not None:
                        yield b
                        continue
            if not stmt:
                yield Block(Kind.OTHER, st.line, st.text, self.modal,
                            events=tuple(Event("comment", text=c) for c in st.comments))
                continue
            p = self._parse(st)
            if p is None:
                b = self._other(st, [Event("opaque", major_word(stmt), text=stmt.strip())])
            else:
                b = self._statement(st, p)
            if st.comments and not self._comments_done:
                b = replace(b, events=(*b.events, *(Event("comment", text=c) for c in st.comments)))
            self._comments_done = False
            if self._before:
                yield from self._before
                self._before = []
            yield b
        if count == 0:
            raise ReposError(Code.NOT_A_PROGRAM, "empty CL file (no APT statements)",
                             file=self.file, line=1, col=1,
                             hint="an APT/CL file holds statements such as GOTO/x,y,z")

    def _goto_fast(self, st: Statement, m) -> Block | None:
        """The dominant case: a plain feed GOTO (outside cycles, no RAPID pending, mm,
        values in range).  Returns None to let the general path handle the rest, so
        the two always agree (tests/test_apt_fastpath.py)."""
        if self.rapid_next or self.in_cycle or self.scale != 1.0:
            return None
        mo = self.modal
        if mo.feed_mm_min is None:
            return None
        g = m.groups()
        x, y, z = float(g[0]), float(g[1]), float(g[2])
        lim = self.lim
        if not (-lim <= x <= lim and -lim <= y <= lim and -lim <= z <= lim):
            return None
        if g[3] is not None:
            i, j, k = float(g[3]), float(g[4]), float(g[5])
            if not (-lim <= i <= lim and -lim <= j <= lim and -lim <= k <= lim):
                return None
            v = unit((i, j, k))
            if v is None:
                return None
            if v != self.tv_cl:
                self.tv_cl = v
                self._set(tool_vector=self.frame.vector(v) if self.frame is not None else v)
                mo = self.modal
        if mo.motion != "G1":
            self._set(motion="G1")
            mo = self.modal
        target = self.frame.point((x, y, z)) if self.frame is not None else (x, y, z)
        self.pos = target
        return Block(Kind.FEED, st.line, st.text, mo, target, (), None, None, None, mo.tool_vector)

    def _other(self, st: Statement, events) -> Block:
        return Block(Kind.OTHER, st.line, st.text, self.modal, events=tuple(events))

    # ---- dispatch --------------------------------------------------------------
    def _statement(self, st: Statement, p: Parsed) -> Block:
        r = p.rule
        if r == "goto":
            return self._goto(st, p)
        if r == "rapid":
            self.rapid_next = True
            return self._other(st, ())
        if r == "fedrat":
            return self._fedrat(st, p)
        if r == "circle":
            return self._circle(st, p)
        if r == "nurbs":
            return self._nurbs(st, p)
        if r in ("knot", "cntrl"):
            raise self.error(st, 205, f"{p.word}/ outside a NURBS/ block", 1,
                             "NX writes NURBS/, then KNOT/ lines, then CNTRL/ lines")
        if r == "from":
            return self._from(st, p)
        if r == "godlta":
            return self._godlta(st, p)
        if r == "msys":
            return self._msys(st, p)
        if r == "units":
            u = "inch" if p.args[0] in ("INCHES", "INCH") else "mm"
            if self.in_cycle and u != self.modal.units:
                self._cycle_break(st)
            self.scale = MM_PER_INCH if u == "inch" else 1.0
            self._set(units=u)
            return self._other(st, [Event("units", u)])
        if r == "multax":
            if p.args and p.args[0] == "OFF":
                self.tv_cl = None
                self._set(tool_vector=None)
            return self._other(st, [Event("opaque", "MULTAX", text=st.stmt.strip())])
        if r == "free_text":
            if p.word == "INSERT":
                return self._other(st, [Event("opaque", "INSERT", text=p.rest)])
            return self._other(st, [Event("comment", p.word, text=p.rest.strip())])
        if r in ("tool_path", "end_of_path", "bare") and p.word in ("STOP", "OPSTOP"):
            return self._other(st, [Event("stop", "M0" if p.word == "STOP" else "M1")])
        if r == "post":
            return self._post(st, p)
        return self._other(st, [Event("opaque", p.word, text=st.stmt.strip())])

    def _post(self, st: Statement, p: Parsed) -> Block:
        w = p.word
        try:
            if w == "SPINDL":
                ev, ch = W.spindle(p, self.modal)
            elif w == "COOLNT":
                ev, ch = W.coolant(p, self.last_coolant)
                if ch["coolant"] != "off":
                    self.last_coolant = ch["coolant"]
            elif w in ("LOADTL", "LOAD"):
                res = W.load_tool(p, self.modal)
                if res is None:
                    return self._other(st, [Event("opaque", w, text=st.stmt.strip())])
                ev, ch = res
            elif w == "SELECT":
                res = W.select_tool(p)
                if res is None:
                    return self._other(st, [Event("opaque", w, text=st.stmt.strip())])
                ev, ch = res
            elif w == "CUTCOM":
                ev, ch = W.cutcom(p)
            elif w == "CYCLE":
                return self._cycle(st, p)
            elif w == "DELAY":
                return self._delay(st, p)
            else:
                return self._other(st, [Event("opaque", w, text=st.stmt.strip())])
        except W.WordError as e:
            col = p.cols[e.index] if 0 <= e.index < len(p.cols) else len(st.stmt) + 1
            raise self.error(st, e.code, e.message, col, e.hint) from None
        self._set(**ch)
        return self._other(st, ev)

    # ---- motion ------------------------------------------------------------------
    def _point(self, st: Statement, p: Parsed, first: int = 0) -> tuple[float, float, float]:
        a = p.args
        x, y, z = a[first], a[first + 1], a[first + 2]
        if self.scale != 1.0:
            x, y, z = x * self.scale, y * self.scale, z * self.scale
        lim = self.s.max_abs_mm
        if abs(x) > lim or abs(y) > lim or abs(z) > lim:
            i = first + (0 if abs(x) > lim else 1 if abs(y) > lim else 2)
            raise self.error(st, 105, f"coordinate {a[i]:g} is beyond the limit of {lim:g} mm",
                             p.cols[i], "ReadSettings.max_abs_mm bounds coordinates")
        if self.frame is not None:
            return self.frame.point((x, y, z))
        return (x, y, z)

    def _vector(self, st: Statement, p: Parsed, first: int) -> tuple[float, float, float]:
        v = unit(p.args[first:first + 3])
        if v is None:
            raise self.error(st, 207, "tool vector (i,j,k) is zero", p.cols[first])
        return v

    def _tool_vector(self, st: Statement, p: Parsed) -> None:
        """Apply a GOTO's optional i,j,k (modal, as NX writes it)."""
        if len(p.args) == 6:
            v = self._vector(st, p, 3)
            if v != self.tv_cl:
                self.tv_cl = v
                tv = self.frame.vector(v) if self.frame is not None else v
                self._set(tool_vector=tv)

    def _motion_kind(self, st: Statement) -> Kind:
        if self.rapid_next:
            self.rapid_next = False
            return Kind.RAPID
        if self.in_cycle:
            return Kind.CYCLE
        if self.modal.feed_mm_min is None:
            raise self.error(st, 206, "feed move before any FEDRAT/", 1,
                             "precede cutting moves with FEDRAT/f,MMPM or mark rapids with RAPID")
        return Kind.FEED

    def _goto(self, st: Statement, p: Parsed) -> Block:
        a = p.args
        x, y, z = a[0], a[1], a[2]
        if self.scale != 1.0:
            x, y, z = x * self.scale, y * self.scale, z * self.scale
        lim = self.lim
        if not (-lim <= x <= lim and -lim <= y <= lim and -lim <= z <= lim):
            self._point(st, p)           # raises the located RP105
        target = self.frame.point((x, y, z)) if self.frame is not None else (x, y, z)
        if len(a) == 6:
            self._tool_vector(st, p)
        m = self.modal
        cyc = None
        if self.rapid_next:
            self.rapid_next = False
            kind, motion = Kind.RAPID, "G0"
        elif self.spec is not None:
            return self._hole(st, target)
        elif self.cycle is not None:
            kind, motion = Kind.CYCLE, ""
            cyc = self.cycle
            d = W.cycle_return(cyc)
            if d:
                axis = m.tool_vector or (self.frame.vector((0.0, 0.0, 1.0))
                                         if self.frame is not None else (0.0, 0.0, 1.0))
                target = (target[0] + d * axis[0], target[1] + d * axis[1], target[2] + d * axis[2])
        else:
            if m.feed_mm_min is None:
                raise self.error(st, 206, "feed move before any FEDRAT/", 1,
                                 "precede cutting moves with FEDRAT/f,MMPM or mark rapids "
                                 "with RAPID")
            kind, motion = Kind.FEED, "G1"
        if m.motion != motion:
            self._set(motion=motion)
            m = self.modal
        self.pos = target
        return Block(kind, st.line, st.text, m, target, (), None, cyc, None, m.tool_vector)

    def _from(self, st: Statement, p: Parsed) -> Block:
        target = self._point(st, p)
        self._tool_vector(st, p)
        self.pos = target
        return Block(Kind.RAPID, st.line, st.text, self.modal, target,
                     tool_vector=self.modal.tool_vector, machine_move="FROM")

    def _godlta(self, st: Statement, p: Parsed) -> Block:
        if any(math.isnan(v) for v in self.pos):
            raise self.error(st, 204, "GODLTA/ before the tool position is known", 1,
                             "GODLTA/ moves relative to the last GOTO/ or FROM/")
        a = p.args
        lim = self.s.max_abs_mm
        for i, v in enumerate(a):
            if abs(v * self.scale) > lim:
                raise self.error(st, 105, f"GODLTA/ distance {v:g} beyond {lim:g} mm", p.cols[i])
        if len(a) == 1:
            axis = self.tv_cl or (0.0, 0.0, 1.0)
            d = (a[0] * axis[0], a[0] * axis[1], a[0] * axis[2])
        else:
            d = (a[0], a[1], a[2])
        d = (d[0] * self.scale, d[1] * self.scale, d[2] * self.scale)
        if self.frame is not None:
            d = self.frame.vector(d)
        target = (self.pos[0] + d[0], self.pos[1] + d[1], self.pos[2] + d[2])
        kind = self._motion_kind(st)
        if kind is Kind.CYCLE:
            raise self.error(st, 207, "GODLTA/ inside a CYCLE/ is not supported", 1)
        motion = "G0" if kind is Kind.RAPID else "G1"
        if self.modal.motion != motion:
            self._set(motion=motion)
        self.pos = target
        return Block(kind, st.line, st.text, self.modal, target, tool_vector=self.modal.tool_vector)

    def _fedrat(self, st: Statement, p: Parsed) -> Block:
        a = p.args
        if isinstance(a[0], str):
            unit_w, f, fi = a[0], a[1], 1
        else:
            unit_w, f, fi = (a[1] if len(a) > 1 else None), a[0], 0
        if unit_w is None:
            unit_w = "IPM" if self.modal.units == "inch" else "MMPM"
        mode = "per_rev" if unit_w in ("IPR", "MMPR") else "per_min"
        value = f * (MM_PER_INCH if unit_w in ("IPM", "IPR") else 1.0)
        if not value > 0:
            raise self.error(st, 207, f"feed rate must be positive, got {f:g}", p.cols[fi])
        limit = self.s.max_feed_mm_min if mode == "per_min" else self.s.max_abs_mm
        if value > limit:
            raise self.error(st, 105, f"feed rate {f:g} {unit_w} is beyond the limit", p.cols[fi],
                             "ReadSettings.max_feed_mm_min bounds feeds")
        ev = [] if mode == self.modal.feed_mode else [Event("feed_mode", mode)]
        self._set(feed_mm_min=value, feed_mode=mode)
        return self._other(st, ev)

    def _next_statement(self) -> Statement | None:
        return next(self._it, None)

    def _check_curve_start(self, st: Statement, word: str, what: str, hint: str) -> None:
        """CIRCLE/ and NURBS/ are feed moves from a known position outside cycles."""
        if self.rapid_next:
            raise self.error(st, 203, f"RAPID before {word}: {what} cannot be rapid moves", 1)
        if self.in_cycle:
            raise self.error(st, 203, f"{word} inside a CYCLE/ (missing CYCLE/OFF?)", 1)
        if any(math.isnan(v) for v in self.pos):
            raise self.error(st, 204, f"{word} before the tool position is known", 1, hint)

    def _circle(self, st: Statement, p: Parsed) -> Block:
        self._check_curve_start(st, "CIRCLE/", "arcs", "an arc starts at the previous GOTO/")
        center = self._point(st, p)
        axis = self._vector(st, p, 3)
        size = math.sqrt(sum(v * v for v in p.args[3:6]))
        if abs(size - 1.0) > AXIS_UNIT_TOL:
            raise self.error(st, 202, f"CIRCLE/ axis is not a unit vector (|axis| = {size:.6g})",
                             p.cols[3], "write the circle axis i,j,k normalised")
        if self.frame is not None:
            axis = self.frame.vector(axis)
        radius = None
        if len(p.args) >= 7:
            radius = p.args[6] * self.scale
            if not 0 < radius <= self.s.max_abs_mm:
                raise self.error(st, 105 if radius > 0 else 207,
                                 f"CIRCLE/ radius {p.args[6]:g} is out of range", p.cols[6])
        nxt = self._next_statement()
        q = None
        if nxt is not None and nxt.stmt.strip():
            q = self._parse(nxt)
        if q is None or q.rule != "goto":
            if nxt is not None:
                self._pending = nxt
            raise self.error(st, 220, "CIRCLE/ is not followed by its end point GOTO/", 1,
                             "the statement after CIRCLE/ must be the GOTO/ at the arc's end")
        end = self._point(nxt, q)
        if self.modal.feed_mm_min is None:
            raise self.error(st, 206, "arc before any FEDRAT/", 1)
        try:
            arc = circle_arc(self.pos, center, axis, end, radius, left_handed=self.left_handed)
        except ArcError as e:
            raise self.error(st, e.code, e.message, 1, e.hint) from None
        if arc is None:
            return self._tilted_circle(st, nxt, q, center, axis, end, radius)
        self._tool_vector(nxt, q)
        motion = "G2" if arc.clockwise else "G3"
        if self.modal.motion != motion:
            self._set(motion=motion)
        self.pos = end
        text = st.text + "\n" + nxt.text
        events = tuple(Event("comment", text=c) for c in st.comments + nxt.comments)
        self._comments_done = True
        return Block(Kind.ARC, st.line, text, self.modal, end, events, arc,
                     tool_vector=self.modal.tool_vector)

    def _nurbs(self, st: Statement, p: Parsed) -> Block:
        self._check_curve_start(st, "NURBS/", "curves",
                                "an NX NURBS/ curve starts at the current tool position")
        if self.modal.feed_mm_min is None:
            raise self.error(st, 206, "NURBS/ curve before any FEDRAT/", 1)
        knots: list[float] = []
        pts: list[tuple[float, float, float]] = [self.pos]
        texts = [st.text]
        comments = list(st.comments)
        last = st
        while True:
            nxt = self._next_statement()
            if nxt is None:
                break
            q = self._parse(nxt) if nxt.stmt.strip() else None
            if q is None or q.rule not in ("knot", "cntrl"):
                self._pending = nxt
                break
            if q.rule == "knot":
                if len(pts) > 1:
                    raise self.error(nxt, 205, "KNOT/ after CNTRL/ in a NURBS/ block", 1,
                                     "NX writes all KNOT/ lines before the CNTRL/ lines")
                knots.extend(q.args)
            else:
                pts.append(self._point(nxt, q))
            if len(pts) + len(knots) > MAX_NURBS_POINTS:
                raise self.error(nxt, 205, f"NURBS/ block larger than {MAX_NURBS_POINTS} values", 1)
            texts.append(nxt.text)
            comments.extend(nxt.comments)
            last = nxt
        try:
            degree, full = nx_knot_vector(knots, len(pts) - 1)
        except ArcError as e:
            raise self.error(last, e.code, e.message, 1, e.hint) from None
        from ..fit.nurbs import make_curve
        curve = make_curve(degree, full, pts)
        if self.modal.motion != "":
            self._set(motion="")
        self.pos = pts[-1]
        self._comments_done = True
        return Block(Kind.CURVE, st.line, "\n".join(texts), self.modal, pts[-1],
                     events=tuple(Event("comment", text=c) for c in comments),
                     tool_vector=self.modal.tool_vector, curve=curve)

    # ---- frames, cycles, dwell ------------------------------------------------
    def _msys(self, st: Statement, p: Parsed) -> Block:
        a = p.args
        o = (a[0] * self.scale, a[1] * self.scale, a[2] * self.scale)
        for i in range(3):
            if abs(o[i]) > self.s.max_abs_mm:
                raise self.error(st, 105, f"MSYS/ origin {a[i]:g} is beyond the limit", p.cols[i])
        x, y = tuple(a[3:6]), tuple(a[6:9])
        why = Frame.check(x, y)
        if why:
            raise self.error(st, 222, why, p.cols[3])
        f = Frame(o, x, y)
        keep = not self.apply_msys or (self.keep_flips and flipped(f))
        self.frame = None if f.identity or keep else f
        if self.tv_cl is not None:
            self._set(tool_vector=self.frame.vector(self.tv_cl) if self.frame else self.tv_cl)
        return self._other(st, [Event("opaque", "MSYS", text=st.stmt.strip())])

    def _delay(self, st: Statement, p: Parsed) -> Block:
        a = p.args
        if len(a) != 1 or isinstance(a[0], str) or not 0 <= a[0] <= 1e5:
            raise self.error(st, 207, "DELAY/ takes one time in seconds (0..100000)",
                             p.cols[0] if p.cols else 1,
                             "DELAY/t,REV (revolutions) is not supported")
        return Block(Kind.DWELL, st.line, st.text, self.modal, self.pos, dwell_s=float(a[0]))


_FIELDS = tuple(Modal.__dataclass_fields__)
