"""The words of motion blocks: rapid, feed, arc (helix turns), dwell, canned cycle, machine moves.

A mixin of :class:`~postproc.emit.writer.Writer`: it reads and updates the
writer's emitted state (quantized position ``pos_q``, motion code, feed,
cycle, retract mode) so modal suppression compares what the controller sees.
"""

from __future__ import annotations

import math
import re

from ..errors import Code, ReposError
from ..model import MM_PER_INCH, PLANE_AXES, Block, Kind
from .cycles import gcode_cycle
from .numbers import MAX_ABS, format_scaled, quantize_one
from ..parse.gcode_codes import code_of
from .words import code

_AXIS_WORD = re.compile(r"([XYZ])\s*([-+]?(?:\d+\.?\d*|\.\d+))?", re.IGNORECASE)
_COMMENTS = re.compile(r"\([^)]*\)|;.*$")


def _source_axes(text: str) -> dict[str, float | None]:
    """Axis letters a G-code source block programs (value when a plain number)."""
    out: dict[str, float | None] = {}
    for m in _AXIS_WORD.finditer(_COMMENTS.sub(" ", text or "")):
        out[m.group(1).upper()] = float(m.group(2)) if m.group(2) else None
    return out


class MotionWords:
    """Motion-word methods of the writer (state lives on the writer)."""
    def _motion_code(self, c: str) -> list[tuple[str, str]]:
        if self.d.suppress_motion and self.motion == c:
            return []
        self.motion = c
        return [("G", code(self.d, c))]

    def _axes(self, target, absolute: bool, where, *, force: bool,
              keep_one: bool = True) -> list[tuple[str, str]]:
        words = []
        pos_q = self.pos_q
        newq = list(pos_q)
        suppress = self.d.suppress_axes and not force
        for j in self.axis_order:
            v = target[j]
            if v != v:                      # nan: axis not known
                continue
            a = "XYZ"[j]
            vv = v / self.scale
            if not -MAX_ABS <= vv <= MAX_ABS:
                raise ReposError(Code.NOT_WRITABLE_IN_DIALECT,
                                 f"{a} value {vv!r} cannot be written", **where)
            q = quantize_one(vv, self.axis_dec[j])
            newq[j] = q
            if suppress and pos_q[j] == q:
                continue
            if absolute:
                val = q
            else:
                if self.pos_q[j] is None:
                    raise ReposError(Code.NOT_WRITABLE_IN_DIALECT,
                                     f"incremental {a} move from an unknown position",
                                     **where)
                val = q - self.pos_q[j]
            words.append((a, a + format_scaled(val, self.fmt[a])))
        if not words and not force and keep_one:
            # a zero-length move still needs an axis word: the one the source named
            src = _source_axes(where.get("source_line") or "")
            known = [j for j in self.axis_order if not math.isnan(target[j])]
            pick = [j for j in known if "XYZ"[j] in src] or known
            if pick:
                j = pick[0]
                a = "XYZ"[j]
                val = newq[j] if absolute else newq[j] - (self.pos_q[j] or 0)
                words.append((a, a + format_scaled(val, self.fmt[a])))
        self.pos_q = newq
        self.pos_mm = [float(v) if not math.isnan(v) else old
                       for v, old in zip(target, self.pos_mm)]
        return words

    def _feed(self, b: Block) -> list[tuple[str, str]]:
        f = b.modal.feed_mm_min
        if f is None:
            return []
        return self._feed_value(f, b.modal.feed_mode)

    def _feed_value(self, f: float, mode: str) -> list[tuple[str, str]]:
        if self._f_units is not None and mode != "inverse_time":
            # the block switches units: F in the units in force before it (see _block);
            # the next feed is written again in the new units
            fmt = self.d.number_format("F", self._f_units)
            v = f / (MM_PER_INCH if self._f_units == "inch" else 1.0)
            self.feed_q = None
            return [("F", "F" + format_scaled(quantize_one(v, fmt.decimals), fmt))]
        v = f / self.scale if mode != "inverse_time" else f
        q = quantize_one(v, self.fmt["F"].decimals)
        if self.d.suppress_feed and q == self.feed_q and mode != "inverse_time":
            return []
        self.feed_q = q
        return [("F", "F" + format_scaled(q, self.fmt["F"]))]

    def _rotary(self, b: Block) -> list[tuple[str, str]]:
        return [(a, self._num(a, v, length=False)) for a, v in b.rotary]

    def _motion_words(self, b: Block, where) -> list[tuple[str, str]]:
        k = b.kind
        absolute = b.modal.absolute
        if b.machine_move:
            words = [("G", code(self.d, b.machine_move))]
            if b.machine_move == "G53":
                words += self._motion_code("G0" if k is Kind.RAPID else "G1")
            words += self._machine_axes(b, absolute, where)
            tgt = b.target or (math.nan,) * 3
            self.pos_mm = [float(v) for v in tgt]
            self.pos_q = [None if math.isnan(v) else quantize_one(v / self.scale, dd)
                          for v, dd in zip(self.pos_mm, self.axis_dec)]
            self.motion = None
            return words + self._rotary(b)
        if k is Kind.RAPID:
            return self._motion_code("G0") + self._axes(b.target, absolute, where, force=False) \
                + self._rotary(b)
        if k is Kind.FEED:
            return (self._motion_code("G1") + self._axes(b.target, absolute, where, force=False)
                    + self._rotary(b) + self._feed(b))
        if k is Kind.ARC:
            return self._arc_words(b, absolute, where)
        if k is Kind.DWELL:
            return self._dwell_words(b.dwell_s or 0.0)
        if k is Kind.CYCLE:
            return self._cycle_words(b, absolute, where)
        return []

    def _machine_axes(self, b: Block, absolute: bool, where) -> list[tuple[str, str]]:
        """Axis words of G28/G30 (intermediate point) or G53 (machine position).

        Only the axes the source programmed are written (``G28 Z0`` homes Z
        only; ``G28`` alone homes every axis).  G-code input names them in its
        text; otherwise an axis is programmed when ``via`` knows it.  An
        incremental axis from an unknown position keeps its source increment.
        """
        via = b.via if b.via is not None else (math.nan,) * 3
        src = _source_axes(b.text) if self.gcode_text else {}
        words = []
        for j in self.axis_order:
            a = "XYZ"[j]
            if self.gcode_text:
                if a not in src:
                    continue
            elif math.isnan(via[j]):
                continue
            if not math.isnan(via[j]) and (absolute or self.pos_q[j] is not None):
                q = quantize_one(via[j] / self.scale, self.axis_dec[j])
                val = q if absolute else q - self.pos_q[j]
                words.append((a, a + format_scaled(val, self.fmt[a])))
            elif not absolute and src.get(a) is not None:
                words.append((a, a + format_scaled(quantize_one(src[a], self.axis_dec[j]),
                                                   self.fmt[a])))
            else:
                raise ReposError(Code.NOT_WRITABLE_IN_DIALECT,
                                 f"{b.machine_move} {a} word cannot be written: the "
                                 "position is unknown", **where)
        return words

    def _p_word(self, seconds: float) -> str:
        """A dwell ``P`` word (G4 or canned cycle) in the dialect's ``dwell_p_unit``;
        milliseconds are written without a point (Fanuc reads ``P`` as an integer)."""
        if self.d.dwell_p_unit == "ms":
            return f"P{int(round(seconds * 1000))}"
        return self._num("P", seconds, length=False)

    def _dwell_words(self, seconds: float) -> list[tuple[str, str]]:
        val = self._num("X", seconds, length=False) if self.d.dwell == "X" else \
            self._p_word(seconds)
        return [("G", code(self.d, "G4")), (val[0], val)]

    def _arc_words(self, b: Block, absolute: bool, where) -> list[tuple[str, str]]:
        arc = b.arc
        if arc is None:
            raise ReposError(Code.ARC_WITHOUT_CENTRE, "arc block without arc data", **where)
        if arc.turns > 1 and not self.d.arc_turns:
            return self._helix_turns(b, absolute, where)
        return self._one_arc(b, b.target, arc.turns, absolute, where)

    def _helix_turns(self, b: Block, absolute: bool, where) -> list[tuple[str, str]]:
        """A ``turns``-turn arc for a dialect without a turns word (Fanuc): one full
        circle per extra turn, then the arc to the target, the plane-normal axis
        advancing in proportion to the angle swept (a helix of constant pitch).
        The first piece's words are returned (with the block's events); the others
        become blocks of their own right after it (``self._more``)."""
        arc = b.arc
        if b.rotary:
            raise ReposError(Code.NOT_WRITABLE_IN_DIALECT,
                             f"a {arc.turns}-turn helix with rotary axes cannot be "
                             f"written in dialect {self.d.name} (no helix turns word)",
                             **where, hint="use --dialect linuxcnc (P turns) or expand the helix "
                                           "in the CAM system")
        i0, i1, n = PLANE_AXES[arc.plane]
        start = list(self.pos_mm)
        c = arc.center
        a_s = math.atan2(start[i1] - c[i1], start[i0] - c[i0])
        a_e = math.atan2(b.target[i1] - c[i1], b.target[i0] - c[i0])
        sweep = ((a_s - a_e) if arc.clockwise else (a_e - a_s)) % (2 * math.pi)
        if sweep < 1e-12:
            sweep = 2 * math.pi                   # end on the start point: a full turn
        total = sweep + 2 * math.pi * (arc.turns - 1)
        targets = []
        for k in range(1, arc.turns):
            t = list(start)
            if not (math.isnan(start[n]) or math.isnan(b.target[n])):
                t[n] = start[n] + (b.target[n] - start[n]) * (2 * math.pi * k / total)
            targets.append(tuple(t))
        targets.append(b.target)
        first = self._one_arc(b, targets[0], 1, absolute, where)
        more = []
        for t in targets[1:]:
            words = self._one_arc(b, t, 1, absolute, where)
            more.append(self.d.space.join(w[1] for w in sorted(
                words, key=lambda w: self.order.get(w[0], 98))))
        self._more = more
        return first

    def _one_arc(self, b: Block, target, turns: int, absolute: bool,
                 where) -> list[tuple[str, str]]:
        arc = b.arc
        start_q = list(self.pos_q)
        start_mm = list(self.pos_mm)
        i0, i1, n = PLANE_AXES[arc.plane]
        if any(start_q[j] is None for j in (i0, i1)):
            raise ReposError(Code.NOT_WRITABLE_IN_DIALECT, "arc from an unknown start position",
                             **where)
        words = []
        plane_code = code_of("plane", arc.plane.value)
        if b.modal.plane is not arc.plane:  # defensive: the plane event normally says it
            words.append(("G", code(self.d, plane_code)))
        words += self._motion_code("G2" if arc.clockwise else "G3")
        full = all(quantize_one(target[j] / self.scale, self.axis_dec[j]) == start_q[j]
                   for j in (i0, i1))
        words += self._axes(target, absolute, where, force=False)   # >= 1 axis word (NGC)
        if self.d.arc_format == "r" and not full:
            r = math.hypot(start_mm[i0] - arc.center[i0], start_mm[i1] - arc.center[i1])
            ang_s = math.atan2(start_mm[i1] - arc.center[i1], start_mm[i0] - arc.center[i0])
            ang_e = math.atan2(target[i1] - arc.center[i1], target[i0] - arc.center[i0])
            sweep = (ang_s - ang_e) if arc.clockwise else (ang_e - ang_s)
            sweep %= 2 * math.pi
            words.append(("R", self._num("R", -r if sweep > math.pi else r)))
        else:
            for j in (i0, i1):
                a = "IJK"[j]
                qc = quantize_one(arc.center[j] / self.scale, self.axis_dec[j])
                val = qc if self.arc_absolute else qc - start_q[j]    # G90.1: absolute centre
                words.append((a, a + format_scaled(val, self.fmt[a])))
        if turns > 1:
            words.append(("P", f"P{turns}"))
        return words + self._rotary(b) + self._feed(b)

    def _repeat_axes(self, target, reps: int, where) -> list[tuple[str, str]]:
        """X Y of an incremental cycle repeated ``reps`` times (G91 ... L / K): the step
        between holes, ``(target - position) / reps`` on the output grid; the tool ends at
        the last hole, ``position + reps * step`` (as RS274NGC and Fanuc run it)."""
        words = []
        for j in (0, 1):
            if math.isnan(target[j]):
                continue
            a = "XYZ"[j]
            if self.pos_q[j] is None:
                raise ReposError(Code.NOT_WRITABLE_IN_DIALECT,
                                 f"incremental {a} move from an unknown position", **where)
            dec = self.axis_dec[j]                  # positions in output steps (integers)
            step = round((quantize_one(target[j] / self.scale, dec) - self.pos_q[j]) / reps)
            if step != 0 or not words and j == 1:
                words.append((a, a + format_scaled(step, self.fmt[a])))
            self.pos_q[j] += reps * step
            self.pos_mm[j] = self.pos_q[j] / 10.0 ** dec * self.scale
        return words

    def _cycle_words(self, b: Block, absolute: bool, where) -> list[tuple[str, str]]:
        cyc = b.cycle
        if cyc is None:
            raise ReposError(Code.NOT_WRITABLE_IN_DIALECT, "canned cycle block without cycle data",
                             **where)
        c, params, feed = gcode_cycle(cyc, b.target, apt_map=self.d.apt_cycles, where=where,
                                      warn=self.warnings.append)
        if c not in self.d.cycles:
            raise ReposError(Code.NOT_WRITABLE_IN_DIALECT,
                             f"canned cycle {c} is not a cycle of dialect {self.d.name}",
                             **where, hint=f"if the controller runs {c}, add it to cycles in a "
                                           "--dialect-config file; else expand the cycle in the "
                                           "CAM system")
        words = []
        ret = cyc.retract_mode or b.modal.cycle_return
        # G-code input writes its own G98/G99 (events); where it wrote none, the
        # output relies on the controller's mode as the input did
        if ret != self.retract and not self.gcode_text:
            words.append(("G", code(self.d, ret)))
            self.retract = ret
        key = (c, tuple(params), self.units)
        if key != self.cycle_key or not self.d.suppress_motion or self.motion != c:
            words.append(("G", code(self.d, c)))
            z0 = self.pos_mm[2]
            r_abs = next((v for a, v in params if a == "R"), math.nan)
            for addr, val in params:
                if addr == "P":
                    words.append(("P", self._p_word(val)))
                elif addr == "L":                   # the model's repeat count
                    rep = self.d.cycle_repeat_word
                    words.append((rep, f"{rep}{int(round(val))}"))
                elif addr in ("R", "Z") and not absolute:
                    if math.isnan(z0):
                        raise ReposError(Code.NOT_WRITABLE_IN_DIALECT,
                                         "incremental cycle from an unknown Z", **where)
                    rel = val - z0 if addr == "R" else val - r_abs
                    words.append((addr, self._num(addr, rel)))
                elif addr in "ZRQIJK":
                    words.append((addr, self._num(addr, val)))
                else:
                    words.append((addr, self._num(addr, val, length=False)))
            self.cycle_key = key
            self.motion = c
        reps = next((int(round(v)) for a, v in params if a == "L"), 1)
        tgt = b.target
        if not absolute and reps > 1:
            words += self._repeat_axes(tgt, reps, where)
        else:
            words += self._axes((tgt[0], tgt[1], math.nan), absolute, where, force=False)
        # after the cycle the tool is at the return plane: Z known to the model
        if not math.isnan(tgt[2]):
            self.pos_mm[2] = float(tgt[2])
            self.pos_q[2] = quantize_one(tgt[2] / self.scale, self.axis_dec[2])
        if feed is not None:
            return words + self._feed_value(feed, b.modal.feed_mode)
        return words + self._feed(b)
