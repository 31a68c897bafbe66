"""One converter per modal group, called in RS274NGC order (as LinuxCNC's
``interp_convert.cc`` ``execute_block`` / ``convert_g`` do).

:meth:`Converters._execute` turns the classified words of one line into a
:class:`~postproc.model.Block`: :meth:`_classify` sorts the G codes into
modal groups, then the converters of :data:`ORDER` run one after the other on
a :class:`Line` (the block being converted): feed mode, F, S, T, M codes (tool
change, spindle, coolant), the modal groups in RS274NGC order (:data:`GROUPS`:
plane, units, cutter compensation, length offset, work offset, path control,
distance mode, retract mode, ...), the motion mode (``G80``, ``G0``-``G3``, a
cycle), dwell, the move itself (``G28``/``G30``, ``G53``, axis words), words
left over, stop and end codes.  A mixin of
:class:`~postproc.parse.gcode_modal.GcodeInterpreter`, whose state (position,
modal state, cycle words) the converters read and update.
"""

from __future__ import annotations

import math
from dataclasses import replace

from ..model import MM_PER_INCH, Block, Event, Kind, Plane
from .gcode_codes import (CYCLES, M_CONTROL, M_COOLANT, M_END, M_SPINDLE, M_STOP, MODAL,
                          MOTION, NON_MODAL_MOVES, REFUSED, WORK_OFFSETS)

NAN = math.nan
AXES = (("X", 0), ("Y", 1), ("Z", 2))
_KIND = {"G0": Kind.RAPID, "G1": Kind.FEED, "G2": Kind.ARC, "G3": Kind.ARC}
_MAX_OTHER = 1.0e9
_CYCLE_HINTS = {"G74": "G74 is left-hand tapping on Fanuc and LinuxCNC: --input-dialect fanuc "
                       "or linuxcnc",
                "G76": "G76 is fine boring on Fanuc (--input-dialect fanuc) and lathe threading "
                       "on LinuxCNC (not supported)"}


class LineError(Exception):
    """An error about segment ``idx`` of the current line (located by the reader)."""

    def __init__(self, code: int, message: str, idx: int | None = None, hint: str | None = None):
        super().__init__(message)
        self.code, self.message, self.idx, self.hint = code, message, idx, hint


class Line:
    """One block while it is converted: its words, the modal changes ``ch`` and the
    events ``ev`` (by source index) made so far, and what the motion will be."""

    __slots__ = ("words", "gcodes", "mcodes", "ev", "line", "text", "block_delete", "m0", "ch",
                 "used", "groups", "motion", "nonmodal", "dwell_idx", "g80", "units_before",
                 "units_after", "scale", "t_word", "rpm", "spindle_idx", "stop", "dwell_s",
                 "kind", "target", "arc", "cycle", "via", "machine", "rotary")

    def __init__(self, words, gcodes, mcodes, ev, line, text, block_delete, m0) -> None:
        self.words, self.gcodes, self.mcodes, self.ev = words, gcodes, mcodes, ev
        self.line, self.text, self.block_delete, self.m0 = line, text, block_delete, m0
        self.ch: dict = {}
        self.used: set[str] = {"N"}
        self.groups: dict[str, tuple[str, int]] = {}
        self.motion = self.nonmodal = self.g80 = self.stop = None
        self.dwell_idx = self.spindle_idx = -1
        self.t_word = self.rpm = self.dwell_s = None
        self.kind = Kind.OTHER
        self.target = self.arc = self.cycle = self.via = self.machine = None
        self.rotary = ()


class Converters:
    """The per-group converters of :class:`~postproc.parse.gcode_modal.GcodeInterpreter`."""

    def _execute(self, words, gcodes, mcodes, ev, line, text, block_delete) -> Block:
        c = Line(words, gcodes, mcodes, ev, line, text, block_delete, self.modal)
        self._classify(c)
        for convert in ORDER:
            convert(self, c)
        return self._block_of(c)

    # -- classification ------------------------------------------------------------------
    def _classify(self, c: Line) -> None:
        """Sort the G codes into motion, non-modal and modal groups (RP203 on conflicts)."""
        groups, ev = c.groups, c.ev
        for name, i, _raw in c.gcodes:
            if name == "G80":
                if c.g80 is not None:
                    raise LineError(203, "two G80 in one block", i)
                c.g80 = i
            elif name in MOTION or name in self.cycles:
                if c.motion is not None:
                    raise LineError(203, f"two motion codes {c.motion[0]} and {name} in one block",
                                    i)
                c.motion = (name, i)
            elif name in NON_MODAL_MOVES or name == "G4":
                if name == "G53":
                    groups["G53"] = (name, i)
                else:
                    if c.nonmodal is not None:
                        raise LineError(203, f"{c.nonmodal[0]} and {name} in one block", i)
                    c.nonmodal = (name, i)
                    if name == "G4":
                        c.dwell_idx = i
            elif name in MODAL or name in WORK_OFFSETS:
                grp = "work" if name in WORK_OFFSETS else MODAL[name][0]
                if grp in ("cancel", "store"):    # several may share a line
                    ev[i] = Event("gcode", code=name, text=name)
                    continue
                if grp in groups:
                    prev = groups[grp][0]
                    what = "mixed-up units" if grp == "units" else f"conflicting {grp} codes"
                    raise LineError(203, f"{what}: {prev} and {name} in one block", i)
                groups[grp] = (name, i)
            elif name in CYCLES:
                raise LineError(110, f"{name} is not a canned cycle of input dialect "
                                     f"{self.dialect.name!r}", i,
                                hint=_CYCLE_HINTS.get(name, "choose the dialect with "
                                                            "--input-dialect"))
            else:
                self._classify_dialect(c, name, i)
        if "G53" in groups and c.nonmodal is not None:
            raise LineError(203, f"G53 and {c.nonmodal[0]} in one block", groups["G53"][1])
        units = groups["units"][0] if "units" in groups else None
        c.units_before = c.m0.units
        c.units_after = MODAL[units][1] if units else c.units_before
        c.scale = MM_PER_INCH if c.units_after == "inch" else 1.0

    def _classify_dialect(self, c: Line, name: str, i: int) -> None:
        """A code whose meaning the input dialect gives (``Dialect.gcode_meaning``)."""
        meaning = self.dialect.gcode_meaning(name)
        if meaning is None:
            why = REFUSED.get(name)
            if why:
                raise LineError(110, f"{name} is not supported: {why}", i,
                                hint="repost refuses codes it cannot model faithfully")
            raise LineError(110, f"unknown G code {name}", i)
        if meaning[0] == "refuse":
            raise LineError(110, f"{name}: {meaning[1]}", i,
                            hint=f"input dialect is {self.dialect.name!r}; choose it with "
                                 "--input-dialect fanuc|linuxcnc")
        if "smoothing" in c.groups or "dialect" in c.groups:
            raise LineError(203, "two smoothing / mode codes in one block", i)
        c.groups["smoothing" if meaning[0] == "smoothing" else "dialect"] = (name, i)

    # -- feed mode, F, S, T ----------------------------------------------------------------
    def _convert_feed_mode(self, c: Line) -> None:
        if "feed_mode" in c.groups:
            name, i = c.groups["feed_mode"]
            c.ch["feed_mode"] = MODAL[name][1]
            c.ev[i] = Event("feed_mode", code=c.ch["feed_mode"])

    def _convert_feed(self, c: Line) -> None:
        if "F" not in c.words:
            return
        fv, _, fi = c.words["F"]
        c.used.add("F")
        if fv < 0:
            raise LineError(207, f"negative feed rate F{fv:g}", fi)
        feed_mode = c.ch.get("feed_mode", c.m0.feed_mode)
        # F is read in the units before this block's G20/G21 (RS274NGC order)
        f = fv * MM_PER_INCH if (c.units_before == "inch" and feed_mode != "inverse_time") else fv
        self._num(f, fi, "F", self.max_feed)
        c.ch["feed_mm_min"] = f

    def _convert_speed(self, c: Line) -> None:
        if "S" in c.words:
            sv, _, si = c.words["S"]
            c.used.add("S")
            if sv < 0:
                raise LineError(207, f"negative spindle speed S{sv:g}", si)
            c.rpm = self._num(sv, si, "S", _MAX_OTHER)
            c.ch["spindle_rpm"] = c.rpm

    def _convert_tool_select(self, c: Line) -> None:
        if "T" in c.words:
            tv, _, ti = c.words["T"]
            c.used.add("T")
            c.t_word = self._int(tv, ti, "T")
            c.ch["next_tool"] = c.t_word

    # -- M codes: tool change, spindle, coolant (stops at the end) ---------------------------
    def _convert_m_codes(self, c: Line) -> None:
        ch, ev, words, m0 = c.ch, c.ev, c.words, c.m0
        coolant_on: list[str] = []
        for mv, i, raw in c.mcodes:
            if mv in M_CONTROL:
                raise LineError(109, f"{M_CONTROL[mv]} is not supported here", i,
                                hint="repost expands subprograms (O<n> ... M99 in the same "
                                     "file) when the first 64 KiB of the program show an M98, "
                                     "in files up to ReadSettings.max_subprogram_chars")
            if mv in M_SPINDLE:
                if c.spindle_idx >= 0:
                    raise LineError(203, "two spindle codes (M3/M4/M5) in one block", i)
                c.spindle_idx = i
                ch["spindle"] = M_SPINDLE[mv]
            elif mv == 6:
                tool = c.t_word if c.t_word is not None else ch.get("next_tool", m0.next_tool)
                ch["tool"] = tool
                ev[i] = Event("tool_change", value=tool)
                if c.t_word is not None:
                    ev.pop(words["T"][2], None)
            elif mv in M_COOLANT:
                state = M_COOLANT[mv]
                if state == "off" and coolant_on or state != "off" and "off" in coolant_on:
                    raise LineError(203, "coolant on and off (M7/M8 with M9) in one block", i)
                coolant_on.append(state)
                ch["coolant"] = state if len(coolant_on) == 1 else "+".join(coolant_on)
                ev[i] = Event("coolant", code=ch["coolant"])
            elif mv in M_STOP or mv in M_END:
                if c.stop is not None:
                    raise LineError(203, f"M{c.stop[0]} and M{mv} in one block", i)
                c.stop = (mv, i)
            elif mv == 19:
                ev[i] = Event("mcode", code="M19", text=self._orient_text(raw, c))
            else:
                ev[i] = Event("mcode", code=f"M{mv}", text=f"M{raw}")
        if c.t_word is not None and words["T"][2] not in ev and \
                not any(m[0] == 6 for m in c.mcodes):
            ev[words["T"][2]] = Event("tool_select", value=c.t_word)
        if c.spindle_idx >= 0 or c.rpm is not None:
            at = c.spindle_idx if c.spindle_idx >= 0 else words["S"][2]
            ev[at] = Event("spindle", code=ch.get("spindle", m0.spindle),
                           value=ch.get("spindle_rpm", m0.spindle_rpm))

    # -- modal groups, in RS274NGC order (GROUPS) --------------------------------------------
    def _convert_groups(self, c: Line) -> None:
        for grp, (name, i) in sorted(c.groups.items(), key=lambda kv: _RANK.get(kv[0], 99)):
            GROUPS.get(grp, Converters._g_event)(self, c, name, i)

    def _g_plane(self, c: Line, name: str, i: int) -> None:
        c.ch["plane"] = Plane(MODAL[name][1])   # the vocabulary table's value
        c.ev[i] = Event("plane", code=MODAL[name][1])

    def _g_units(self, c: Line, name: str, i: int) -> None:
        c.ch["units"] = c.units_after
        c.ev[i] = Event("units", code=c.units_after)

    def _g_cutter_comp(self, c: Line, name: str, i: int) -> None:
        comp = MODAL[name][1]
        d = None
        if comp != "off" and "D" in c.words:
            c.used.add("D")
            d = self.d_word = self._int(c.words["D"][0], c.words["D"][2], "D")
        elif comp != "off" and self.modal_offsets:
            d = self.d_word                         # H / D keep the last word (Fanuc)
        c.ch["cutter_comp"], c.ch["cutter_comp_d"] = comp, d
        c.ev[i] = Event("cutter_comp", code=comp, value=d)

    def _g_length(self, c: Line, name: str, i: int) -> None:
        if MODAL[name][1] == "on":
            if "H" in c.words:
                c.used.add("H")
                h = self.h_word = self._int(c.words["H"][0], c.words["H"][2], "H")
            elif self.modal_offsets:
                h = self.h_word
            else:
                h = c.ch.get("tool", c.m0.tool)
            c.ch["length_offset"] = h
            c.ev[i] = Event("length_offset", code="on", value=h)
        else:
            c.ch["length_offset"] = None
            c.ev[i] = Event("length_offset", code="off")

    def _g_work(self, c: Line, name: str, i: int) -> None:
        code = name
        if name == "G54.1":
            if "P" not in c.words:
                raise LineError(207, "G54.1 needs a P number", i)
            c.used.add("P")
            code = f"G54.1 P{self._int(c.words['P'][0], c.words['P'][2], 'P')}"
        c.ch["work_offset"] = code
        c.ev[i] = Event("work_offset", code=code)

    def _g_path(self, c: Line, name: str, i: int) -> None:
        extra = ""
        for L in ("P", "Q"):
            if name == "G64" and L in c.words:
                c.used.add(L)
                extra += f" {L}{c.words[L][1]}"
        c.ev[i] = Event("gcode", code=name, text=name + extra)

    def _g_distance(self, c: Line, name: str, i: int) -> None:
        c.ch["absolute"] = MODAL[name][1] == "absolute"
        c.ev[i] = Event("distance", code=MODAL[name][1])

    def _g_arc_distance(self, c: Line, name: str, i: int) -> None:
        self.arc_absolute = MODAL[name][1] == "absolute"
        c.ev[i] = Event("gcode", code=name, text=name)

    def _g_retract(self, c: Line, name: str, i: int) -> None:
        c.ch["cycle_return"] = name
        c.ev[i] = Event("gcode", code=name, text=name)

    def _g_smoothing(self, c: Line, name: str, i: int) -> None:
        c.ev[i] = self._smoothing(name, i, c.words, c.used, c.ch)

    def _g_none(self, c: Line, name: str, i: int) -> None:
        """G53 (used by the move) and the feed mode (converted first)."""

    def _g_dialect(self, c: Line, name: str, i: int) -> None:
        if name == "G237":                          # GNC62 data capture on
            extra = ""
            for L in ("A", "D", "C"):               # axes, data set, period: not motion
                if L in c.words:
                    extra += f" {L}{c.words.pop(L)[1]}"
            c.ev[i] = Event("gcode", code=name, text=name + extra)
        else:
            self._g_event(c, name, i)

    def _g_event(self, c: Line, name: str, i: int) -> None:
        """Spindle mode, length_other, a dialect event: kept as a ``gcode`` event."""
        c.ev[i] = Event("gcode", code=name, text=name)

    # -- motion mode, dwell, the move -----------------------------------------------------------
    def _convert_motion_mode(self, c: Line) -> None:
        if c.g80 is not None:
            # G80 cancels the cycle; a motion code in the same block (the usual
            # "G00 G17 G21 G40 G49 G80 G90" safe line) then sets the new mode
            c.ch["motion"] = ""
            c.ev[c.g80] = Event("cycle_off")
            self.sticky = {}
            if c.motion is None and ("X" in c.words or "Y" in c.words or "Z" in c.words):
                raise LineError(203, "axis words with G80 and no motion code", c.g80)
        if c.motion is not None:
            mname = c.motion[0]
            c.ch["motion"] = mname
            m0 = c.m0
            if m0.motion != mname and not (self.dialect.cycle_words_scope == "group"
                                           and mname in self.cycles and m0.motion in self.cycles):
                self.sticky = {}

    def _convert_dwell(self, c: Line) -> None:
        if c.nonmodal is None or c.nonmodal[0] != "G4":
            return
        if self.dialect.dwell_x:            # X is the dwell, not an axis (Fanuc)
            dwell_words = {L: c.words.pop(L) for L in ("X", "P") if L in c.words}
            c.dwell_s = self._dwell(dwell_words, c.used, c.dwell_idx)
        else:
            c.dwell_s = self._dwell(c.words, c.used, c.dwell_idx)
        c.kind, c.target = Kind.DWELL, self.pos

    def _convert_move(self, c: Line) -> None:
        words = c.words
        has_xyz = "X" in words or "Y" in words or "Z" in words
        has_rot = "A" in words or "B" in words or "C" in words
        absolute = c.ch.get("absolute", c.m0.absolute)
        if c.nonmodal is not None and c.nonmodal[0] in ("G28", "G30"):
            self._home(c, has_xyz or has_rot, has_xyz, absolute)
        elif has_xyz or has_rot or (c.motion is not None and c.motion[0] in ("G2", "G3")
                                    and any(L in words for L in ("I", "J", "K"))):
            mname = c.ch.get("motion", c.m0.motion)
            if c.kind is Kind.DWELL:
                if has_xyz or has_rot:
                    raise LineError(203, "axis words on a G4 dwell block", c.dwell_idx)
            elif not mname:
                first = min(words[L][2] for L in ("X", "Y", "Z", "A", "B", "C") if L in words)
                raise LineError(204, "axis words but no motion mode is active (G0/G1/G2/G3)",
                                first, hint="start the move with G0 or G1")
            else:
                c.rotary = self._rotary(words, c.used, absolute)
                if "G53" in c.groups:
                    self._machine_coords(c, mname, absolute)
                elif mname in self.cycles:
                    c.kind = Kind.CYCLE
                    c.target, c.cycle = self._cycle(mname, words, c.used, c.scale, absolute,
                                                    self.pos, c.m0, c.ch, c.line)
                else:
                    self._move(c, mname, absolute)

    def _home(self, c: Line, axes: bool, has_xyz: bool, absolute: bool) -> None:
        """G28 / G30: a rapid through ``via`` to the (unknown) home position."""
        if c.motion is not None and axes:
            raise LineError(203, f"{c.nonmodal[0]} and {c.motion[0]} both use the axis words",
                            c.nonmodal[1])
        pos = self.pos
        c.machine = c.nonmodal[0]
        c.kind = Kind.RAPID
        if has_xyz:
            c.via = self._target(c.words, c.used, c.scale, absolute, pos, c.nonmodal[1])
            c.target = tuple(NAN if L in c.words else pos[k] for L, k in AXES)
        else:
            c.target = (NAN, NAN, NAN)
        c.rotary = self._rotary(c.words, c.used, absolute)

    def _machine_coords(self, c: Line, mname: str, absolute: bool) -> None:
        """G53 G0/G1: a move in machine coordinates (``via``)."""
        g53 = c.groups["G53"][1]
        if mname not in ("G0", "G1"):
            raise LineError(203, f"G53 needs G0 or G1, not {mname}", g53)
        if not absolute:
            raise LineError(203, "G53 cannot be used in G91 incremental mode", g53)
        words, scale = c.words, c.scale
        c.machine = "G53"
        c.via = tuple(words[L][0] * scale if L in words else NAN for L, _ in AXES)
        for L, _ in AXES:
            if L in words:
                c.used.add(L)
                self._num(words[L][0] * scale, words[L][2], L, self.max_abs)
        c.target = tuple(NAN if L in words else self.pos[k] for L, k in AXES)
        c.kind = _KIND[mname]

    def _move(self, c: Line, mname: str, absolute: bool) -> None:
        """G0 / G1 / G2 / G3 to the axis words."""
        c.kind = _KIND[mname]
        pos = self.pos
        c.target = self._target(c.words, c.used, c.scale, absolute, pos, None)
        if c.kind is Kind.ARC:
            plane = c.ch.get("plane", c.m0.plane)
            c.arc = self._arc(mname, c.words, c.used, c.scale, pos, c.target, plane)
        if c.kind is not Kind.RAPID:
            self._need_feed(c.ch, c.m0, c.words)

    # -- what is left, stop / end ------------------------------------------------------------------
    @staticmethod
    def _orient_text(raw: str, c: Line) -> str:
        """``M19`` with the words LinuxCNC gives it (``R`` angle, ``Q`` timeout, ``P``
        direction), kept as written: ``M19 R90``; in a block without G codes only (else
        those words belong to the G code)."""
        text = f"M{raw}"
        for L in ("R", "Q", "P"):
            if L in c.words and L not in c.used and not c.gcodes:
                c.used.add(L)
                text += f" {L}{c.words[L][0]:g}"
        return text

    def _convert_leftovers(self, c: Line) -> None:
        for L in ("I", "J", "K", "R"):
            if L in c.words and L not in c.used:
                raise LineError(207, f"{L} word has no meaning in this block", c.words[L][2],
                                hint="I J K R belong to arcs (G2/G3) and canned cycles")
        for L, (_v, raw, i) in c.words.items():
            if L not in c.used:
                c.ev[i] = Event("opaque", code=L, text=f"{L}{raw}")

    def _convert_stop(self, c: Line) -> None:
        if c.stop is not None:
            mv, i = c.stop
            if mv in M_STOP:
                c.ev[i] = Event("stop", code=M_STOP[mv])
            else:
                c.ev[i] = Event("program_end", code=M_END[mv])
                self.end_code = M_END[mv]

    def _block_of(self, c: Line) -> Block:
        """The block, and the interpreter's position and modal state after it."""
        if c.target is not None:
            self.pos = c.target
        if c.ch:
            m = self.modal
            for k, v in c.ch.items():
                if getattr(m, k) != v:
                    self.modal = self._intern(replace(m, **c.ch))
                    break
        ev = c.ev
        events = tuple(ev[i] for i in sorted(ev)) if ev else ()
        target = None if c.kind is Kind.OTHER else c.target
        return Block(c.kind, c.line, c.text, self.modal, target, events, c.arc, c.cycle,
                     c.dwell_s, None, c.rotary, c.machine, c.via, None, c.block_delete)


#: modal group -> converter; groups not listed are kept as ``gcode`` events
GROUPS = {"plane": Converters._g_plane, "units": Converters._g_units,
          "cutter_comp": Converters._g_cutter_comp, "length": Converters._g_length,
          "work": Converters._g_work, "path": Converters._g_path,
          "smoothing": Converters._g_smoothing, "distance": Converters._g_distance,
          "arc_distance": Converters._g_arc_distance, "retract": Converters._g_retract,
          "G53": Converters._g_none, "feed_mode": Converters._g_none,
          "dialect": Converters._g_dialect}
#: RS274NGC order of the modal groups (NIST RS274NGC v3 section 3.8, steps 11-18)
_RANK = {g: k for k, g in enumerate(("plane", "units", "cutter_comp", "length", "work", "path",
                                     "smoothing", "distance", "arc_distance", "retract"))}
#: the converters of one block, in RS274NGC order
ORDER = (Converters._convert_feed_mode, Converters._convert_feed, Converters._convert_speed,
         Converters._convert_tool_select, Converters._convert_m_codes,
         Converters._convert_groups, Converters._convert_motion_mode, Converters._convert_dwell,
         Converters._convert_move, Converters._convert_leftovers, Converters._convert_stop)
