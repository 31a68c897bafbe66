"""The G-code modal state machine: segments of one line -> one :class:`Block`.

A block is executed in RS274NGC order (NIST RS274NGC v3 section 3.8, as
LinuxCNC does): feed mode, F, S, T, M6, M3/M4/M5, M7/M8/M9, dwell, plane,
units, cutter compensation, length offset, work offset, path control, distance
mode, retract mode, G28/G30/G53, motion, M0/M1/M2/M30; parameter assignments
take effect after the line.  Its :class:`Event` s are listed in *source* order.

Positions are absolute mm in the program frame (``G20`` converted, ``G91``
accumulated); an axis not yet programmed is ``nan``.  Anything repost cannot
follow faithfully is a located :class:`ReposError`.
"""

from __future__ import annotations

import math
from dataclasses import replace

from ..errors import ReposError
from ..model import (BLOCK_SETTERS, MM_PER_INCH, PLANE_AXES, Arc, Block, Cycle, Event, Kind, Modal,
                     Plane, PlainBlock)
from . import gcode_arcs as arcs
from .expr import ExprError, Params
from .gcode_codes import CYCLES, gcode_name
from .gcode_convert import _MAX_OTHER, AXES, NAN, Converters, LineError
from .gcode_lark import segment_columns
from .settings import ReadSettings

WORD_LETTERS = frozenset("ABCDFGHIJKLMNOPQRSTXYZ")
ROTARY = ("A", "B", "C")


def _make_block(kind, line, text, modal, target, _new=object.__new__, _s=BLOCK_SETTERS) -> Block:
    """``Block(kind, line, text, modal, target)`` without the dataclass ``__init__``
    (which sets every field through ``object.__setattr__``): a
    :class:`~postproc.model.PlainBlock` with its five slots set by the slot setters,
    about seven times faster.  Equal to the constructor's result (tests check)."""
    b = _new(PlainBlock)
    _s[0](b, kind)
    _s[1](b, line)
    _s[2](b, text)
    _s[3](b, modal)
    _s[4](b, target)
    return b


class GcodeInterpreter(Converters):
    """Holds the modal state between lines; :meth:`block` interprets one line."""

    def __init__(self, file: str, settings: ReadSettings, dialect) -> None:
        """``dialect``: the input :class:`~postproc.dialects.base.Dialect` (its read rules:
        ``p_seconds``, ``dwell_x``, ``cycle_words_scope``, ``gcode_meaning``)."""
        self.file = file
        self.settings = settings
        self.dialect = dialect
        self.cycles = frozenset(dialect.cycles) & CYCLES    # the canned cycles it reads
        self.modal_offsets = bool(dialect.modal_offsets)   # H / D keep the last word
        self.h_word: int = 0                    # last H / D word (modal_offsets dialects)
        self.d_word: int | None = None
        self.pos = (NAN, NAN, NAN)
        self.rot: dict[str, float] = {}
        self.params = Params()
        self.modal = Modal()
        self._interned: dict[Modal, Modal] = {self.modal: self.modal}
        self._trans: dict[tuple, Modal] = {}
        self.arc_absolute = False
        self.sticky: dict[str, float] = {}      # canned-cycle R Z Q P kept between blocks
        self.end_code: str | None = None
        self.max_abs = settings.max_abs_mm
        self.max_feed = settings.max_feed_mm_min

    # ------------------------------------------------------------------ errors
    def error(self, exc: LineError, line: int, text: str) -> ReposError:
        col = 0
        if exc.idx is not None:
            cols = segment_columns(text)
            if exc.idx < len(cols):
                col = cols[exc.idx]
        return ReposError(exc.code, exc.message, file=self.file, line=line, col=col,
                          source_line=text, hint=exc.hint)

    def _intern(self, m: Modal) -> Modal:
        got = self._interned.get(m)
        if got is None:
            if len(self._interned) > 4096:
                self._interned.clear()
                self._trans.clear()
            self._interned[m] = got = m
        return got

    # ------------------------------------------------------------------ main
    def block(self, segs: list, line: int, text: str) -> Block:
        try:
            return self._block(segs, line, text)
        except LineError as exc:
            self.params.pending.clear()
            raise self.error(exc, line, text) from None

    def _num(self, value: float, idx: int, letter: str, limit: float) -> float:
        if not (-limit <= value <= limit):
            raise LineError(105, f"{letter} value {value:g} is out of range (|value| > {limit:g})",
                            idx, hint="raise ReadSettings.max_abs_mm if this is intended")
        return value

    def _int(self, value: float, idx: int, letter: str) -> int:
        iv = int(round(value))
        if abs(value - iv) > 1e-9 or iv < 0 or iv > 99999999:
            raise LineError(207, f"{letter} needs a non-negative integer, got {value:g}", idx)
        return iv

    def _block(self, segs: list, line: int, text: str) -> Block:
        words: dict[str, tuple[float, str, int]] = {}
        gcodes: list[tuple[str, int, str]] = []
        mcodes: list[tuple[int, int, str]] = []
        ev: dict[int, Event] = {}
        block_delete = False
        prog_idx = -1
        for i, seg in enumerate(segs):
            t = seg[0]
            if t in WORD_LETTERS:
                if t == "G":
                    name = gcode_name(seg[1])
                    if name is None:
                        raise LineError(110, f"G{seg[2]} is not a G code", i)
                    gcodes.append((name, i, seg[2]))
                elif t == "M":
                    mv = seg[1]
                    if mv != int(mv) or mv < 0:
                        raise LineError(110, f"M{seg[2]} is not an M code", i)
                    mcodes.append((int(mv), i, seg[2]))
                elif t == "O":
                    ev[i] = Event("program_number", value=self._int(seg[1], i, "O"))
                    prog_idx = i
                else:
                    if t in words:
                        raise LineError(203, f"two {t} words in one block", i)
                    words[t] = (seg[1], seg[2], i)
            elif t == "(" or t == ";":
                if prog_idx == i - 1 and prog_idx >= 0 and t == "(":
                    e = ev[prog_idx]
                    ev[prog_idx] = Event("program_number", value=e.value, text=seg[1].strip())
                else:
                    ev[i] = Event("comment", code="paren" if t == "(" else "semicolon", text=seg[1])
            elif t == "/":
                block_delete = True
                ev[i] = Event("block_delete")
            elif t == "=":
                self.params.assign(seg[1], seg[2])
                name = f"#{seg[1]}" if isinstance(seg[1], int) else f"#<{seg[1]}>"
                ev[i] = Event("param", code=name, value=seg[2], text=seg[3])
            elif t == ":":
                ev[i] = Event("program_number", value=seg[1], text="")
                prog_idx = i
            elif t == "%":
                ev[i] = Event("opaque", code="%", text=seg[1])
            elif t == "!":
                raise LineError(109, f"control flow is not supported: {seg[1][:40]!r}", i,
                                hint="expand subroutines and loops in the CAM system or "
                                     "controller before posting")
            else:
                raise LineError(110, f"unsupported word letter {t!r}", i,
                                hint="repost reads X Y Z A B C I J K R F S T D H P Q L N O G M")
        if len(words) + len(gcodes) + len(mcodes) > self.settings.max_words_per_line:
            raise LineError(114, f"more than {self.settings.max_words_per_line} words on one line")
        blk = self._execute(words, gcodes, mcodes, ev, line, text, block_delete)
        try:
            self.params.commit()
        except ExprError as exc:
            raise LineError(exc.code, exc.message) from None
        return blk

    # ------------------------------------------------------------------ fast path
    def _transition(self, m: Modal, field: str, value) -> Modal:
        key = (id(m), field, value)
        got = self._trans.get(key)
        if got is None:
            got = self._intern(replace(m, **{field: value}))
            self._trans[key] = got
        return got

    def fast(self, groups: tuple, line: int, text: str) -> Block | None:
        """A plain ``[N] [G0|G1] [X] [Y] [Z] [F]`` line (``gcode_lexer.FAST``), or None.

        Gives exactly the block :meth:`block` gives (tests prove it); returns
        None, changing nothing, whenever the line needs the general path.
        """
        _n, g, f1, x, y, z, f2 = groups
        if x is None and y is None and z is None:
            return None
        m0 = self.modal
        if g is None:
            motion = m0.motion
            if motion != "G1" and motion != "G0":
                return None
        else:
            motion = "G0" if g == "0" else "G1"
        f = f1 if f2 is None else (f2 if f1 is None else None)
        if f1 is not None and f2 is not None:
            return None
        scale = MM_PER_INCH if m0.units == "inch" else 1.0
        lim = self.max_abs
        pos = self.pos
        absolute = m0.absolute
        if x is None:
            tx = pos[0]
        else:
            v = float(x) * scale
            if not -lim <= v <= lim:
                return None
            tx = v if absolute else pos[0] + v
        if y is None:
            ty = pos[1]
        else:
            v = float(y) * scale
            if not -lim <= v <= lim:
                return None
            ty = v if absolute else pos[1] + v
        if z is None:
            tz = pos[2]
        else:
            v = float(z) * scale
            if not -lim <= v <= lim:
                return None
            tz = v if absolute else pos[2] + v
        modal = m0
        if f is not None:
            if m0.feed_mode != "per_min":
                return None
            fv = float(f) * scale
            if not 0 <= fv <= self.max_feed:
                return None
            if fv != m0.feed_mm_min:
                modal = self._transition(modal, "feed_mm_min", fv)
        if motion != m0.motion:
            modal = self._transition(modal, "motion", motion)
            self.sticky = {}
        if motion == "G1":
            if not modal.feed_mm_min:          # none yet, or F0: the general path refuses
                return None
            kind = Kind.FEED
        else:
            kind = Kind.RAPID
        self.modal = modal
        t = (tx, ty, tz)
        self.pos = t
        return _make_block(kind, line, text, modal, t)

    # ------------------------------------------------------------------ helpers
    def _target(self, words, used, scale, absolute, pos, idx):
        t = list(pos)
        lim = self.max_abs
        for L, k in AXES:
            w = words.get(L)
            if w is not None:
                used.add(L)
                v = w[0] * scale
                if not -lim <= v <= lim:
                    self._num(v, w[2], L, lim)
                t[k] = v if absolute else pos[k] + v
        return (t[0], t[1], t[2])

    def _rotary(self, words, used, absolute):
        out = []
        for L in ROTARY:
            w = words.get(L)
            if w is not None:
                used.add(L)
                v = self._num(w[0], w[2], L, self.max_abs)
                v = v if absolute else self.rot.get(L, NAN) + v
                self.rot[L] = v
                out.append((L, v))
        return tuple(out)

    def _need_feed(self, ch, m0, words):
        f = ch.get("feed_mm_min", m0.feed_mm_min)
        if ch.get("feed_mode", m0.feed_mode) != "per_min" or f:
            return
        first = min(w[2] for w in words.values())
        if f is None:
            raise LineError(206, "feed move before any feed rate (F) was programmed", first,
                            hint="add an F word to this block or an earlier one")
        raise LineError(206, "feed move at feed rate F0 (RS274NGC: cannot move at zero feed)",
                        words["F"][2] if "F" in words else first,
                        hint="program a positive F before the move")

    def _dwell(self, words, used, idx) -> float:
        """G4 dwell in seconds: ``X`` seconds where the dialect reads it (``dwell_x``),
        else ``P`` in the dialect's ``dwell_p_unit``."""
        d = self.dialect
        if d.dwell_x and "X" in words:
            used.add("X")
            letter = "X"
        elif "P" in words:
            used.add("P")
            letter = "P"
        else:
            unit = "milliseconds" if d.dwell_p_unit == "ms" else "seconds"
            raise LineError(207, "G4 dwell needs " + ("X (seconds) or " if d.dwell_x else "")
                            + f"P ({unit})", idx)
        v = self._num(words[letter][0], words[letter][2], letter, _MAX_OTHER)
        if v < 0:
            raise LineError(207, f"negative dwell time {letter}{v:g}", words[letter][2])
        return v if letter == "X" else d.p_seconds(v)

    def _smoothing(self, name, i, words, used, ch) -> Event:
        letter = "Q" if name == "G5.1" else "P"
        if letter not in words:
            raise LineError(207, f"{name} needs {letter}1 (on) or {letter}0 (off)", i)
        used.add(letter)
        v = words[letter][0]
        if name == "G5" and v not in (0, 10000) or name != "G5" and v not in (0, 1):
            raise LineError(207, f"{name} {letter}{words[letter][1]} is not an on/off value", i)
        on = v != 0
        ch["smoothing"] = on
        extra = [f"{L}{words[L][1]}" for L in ("R",) if name == "G5.1" and L in words]
        used.update(L for L in ("R",) if name == "G5.1" and L in words)
        return Event("smoothing", code="on" if on else "off",
                     text=" ".join([name, f"{letter}{words[letter][1]}"] + extra))

    def _arc(self, mname, words, used, scale, pos, target, plane) -> Arc:
        axes = PLANE_AXES[plane]
        a0, a1, an = axes
        if math.isnan(pos[a0]) or math.isnan(pos[a1]):
            raise LineError(204, "arc from a position that is not known yet",
                            min(w[2] for w in words.values()),
                            hint="program both plane axes with G0/G1 before the first arc")
        clockwise = mname == "G2"
        offsets = {}
        for L in ("I", "J", "K"):
            if L in words:
                used.add(L)
                offsets[L] = self._num(words[L][0] * scale, words[L][2], L, self.max_abs)
        normal_letter = arcs.OFFSET_LETTER[an]
        if offsets.get(normal_letter, 0.0) != 0.0:
            raise LineError(207,
                            f"{normal_letter} is not a centre offset in the {plane.value} plane",
                            words[normal_letter][2], hint="select the arc plane with G17/G18/G19")
        offsets.pop(normal_letter, None)
        turns = 1
        if "P" in words:
            used.add("P")
            turns = self._int(words["P"][0], words["P"][2], "P")
            if turns < 1:
                raise LineError(207, "arc P (turns) must be at least 1", words["P"][2])
        tol = self.settings.arc_radius_tol_mm
        try:
            if "R" in words:
                used.add("R")
                if offsets:
                    raise LineError(203, "arc with both R and centre offsets", words["R"][2])
                r = self._num(words["R"][0] * scale, words["R"][2], "R", self.max_abs)
                center = arcs.center_from_radius(pos, target, r, axes, clockwise, tol)
            else:
                center = arcs.center_from_offsets(pos, offsets, axes, self.arc_absolute)
            radius = arcs.check_radii(pos, target, center, axes, tol,
                                      self.settings.arc_radius_tol_rel)
        except arcs.ArcError as exc:
            idx = min(words[L][2] for L in words) if words else None
            raise LineError(exc.code, exc.message, idx, exc.hint) from None
        return Arc(center, clockwise, plane, turns, radius)

    def _cycle(self, mname, words, used, scale, absolute, pos, m0, ch, line):
        plane = ch.get("plane", m0.plane)
        if plane is not Plane.XY:
            raise LineError(110,
                            f"canned cycle {mname} outside the G17 (XY) plane is not supported",
                            words[next(iter(words))][2])
        retract = ch.get("cycle_return", m0.cycle_return)
        for L in ("R", "Z", "Q", "P"):
            if L in words:
                used.add(L)
                self.sticky[L] = words[L][0]
        if "Z" not in self.sticky:
            raise LineError(207, f"first {mname} block needs a Z word", words[next(iter(words))][2])
        if "R" not in self.sticky:
            raise LineError(207, f"{mname} needs an R (retract plane) word",
                            words[next(iter(words))][2])
        if mname in ("G73", "G83") and "Q" not in self.sticky:
            raise LineError(207, f"{mname} needs a Q (peck) word", words[next(iter(words))][2])
        if "Q" in self.sticky and self.sticky["Q"] <= 0:
            raise LineError(207, f"{mname} Q{self.sticky['Q']:g}: Q (peck depth / shift) must be "
                                 "positive", words["Q"][2] if "Q" in words else None,
                            hint="RS274NGC refuses Q <= 0; write the peck as a positive depth")
        self._need_feed(ch, m0, words)
        reps = 1
        rep = self.dialect.cycle_repeat_word            # L (RS274NGC) or K (Fanuc)
        if rep not in words and "L" in words:
            rep = "L"                                   # older Fanuc controls: L
        if rep in words:
            used.add(rep)
            reps = self._int(words[rep][0], words[rep][2], rep)
            if reps < 1:
                raise LineError(207, f"cycle repeat {rep} must be at least 1", words[rep][2])
        for L in ("X", "Y"):
            if L in words:
                used.add(L)
                self._num(words[L][0] * scale, words[L][2], L, self.max_abs)
        z0 = pos[2]
        r = self.sticky["R"] * scale
        z = self.sticky["Z"] * scale
        if absolute:
            r_abs, z_abs = r, z
            x = words["X"][0] * scale if "X" in words else pos[0]
            y = words["Y"][0] * scale if "Y" in words else pos[1]
        else:
            r_abs = z0 + r
            z_abs = r_abs + z
            x = pos[0] + reps * (words["X"][0] * scale if "X" in words else 0.0)
            y = pos[1] + reps * (words["Y"][0] * scale if "Y" in words else 0.0)
        for v, L in ((r_abs, "R"), (z_abs, "Z")):
            if not math.isnan(v):
                self._num(v, words[L][2] if L in words else None, L, self.max_abs)
        if r_abs < z_abs:
            raise LineError(207, f"{mname} retract plane R is below the hole bottom Z",
                            words["R"][2] if "R" in words else words.get("Z", (0, 0, None))[2],
                            hint="RS274NGC refuses R < Z in a canned cycle")
        if retract == "G99":
            clear = r_abs
        else:
            clear = NAN if math.isnan(z0) else max(z0, r_abs)
        params = [("R", r_abs), ("Z", z_abs)]
        if "Q" in self.sticky:
            params.append(("Q", self.sticky["Q"] * scale))
        if "P" in self.sticky:              # seconds in the model, whatever the dialect wrote
            params.append(("P", self.dialect.p_seconds(self.sticky["P"])))
        if reps != 1:
            params.append(("L", float(reps)))
        for L in ("I", "J", "K"):
            if mname == "G87" and L in words:
                used.add(L)
                params.append((L, words[L][0] * scale))
        return (x, y, clear), Cycle(mname, tuple(params), retract)
