"""The item-to-lines writer shared by every dialect.

One output block per source block (plus the header, footer and the blocks
repost adds: preamble, smoothing, capture, a missing end code).  State kept
between blocks is the *emitted* state -- quantized position, motion code,
feed, cycle -- so modal suppression compares what the controller will see,
not the unrounded model.  Incremental (``G91``) blocks are written as
differences of emitted (rounded) positions, so round-off never accumulates.

Runs take a vectorised path: whole ``(n, 3)`` arrays are quantized, the
changed-axis mask computed with numpy and the text built from lookup tables
(``postproc.emit.numbers``).

Capture and smoothing blocks are placed with a *hold* on the output: while a
capture is open, entries after the latest feed move are held back, so the
capture end block can be inserted right after that move when the scope ends
(``capture_off`` after the last feed, never inside a run).
"""

from __future__ import annotations

import math
import re
from operator import add, itemgetter
from typing import Iterable, Iterator

import numpy as np

from ..errors import Code, ReposError
from ..model import MM_PER_INCH, Block, Item, Kind, ProgramInfo, Run
from .numbers import MAX_ABS, TextCache, format_scaled, quantize, quantize_one
from .emission import Emission
from .cycle_moves import expand_cycles
from .motion import _COMMENTS, MotionWords
from .settings import CAPTURE_SCOPES, UNITS, EmitSettings
from ..parse.formats import gcode_text
from ..parse.gcode_codes import code_of
from .words import COMMENT, canon, code, comment_word, event_words

RAW, BLOCK, COMMENT_BLOCK = 0, 1, 2      # entry kinds
DELETE, BATCH = 4, 8                     # flag bits
_FEEDS = (Kind.FEED, Kind.ARC, Kind.CURVE)
_NONE = np.iinfo(np.int64).min           # quantized "unknown"
_NO_KINDS: frozenset = frozenset()


_F_WORD = re.compile(r"F\s*[-+.\d#\[]", re.IGNORECASE)


class Writer(MotionWords):
    """Writes one program; not reusable (the words of motion blocks: :mod:`.motion`)."""

    def __init__(self, dialect, info: ProgramInfo, settings: EmitSettings) -> None:
        self.d = dialect
        self.info = info
        self.gcode_text = gcode_text(info.format)   # the source blocks are G-code text
        self.s = settings
        self.warnings: list[str] = []
        if settings.units not in UNITS:
            raise ReposError(Code.INVALID_SETTINGS_VALUE,
                             f"units must be one of {', '.join(UNITS)}")
        if settings.capture is not None and settings.capture_scope not in CAPTURE_SCOPES:
            raise ReposError(Code.INVALID_SETTINGS_VALUE,
                             f"capture scope must be one of {', '.join(CAPTURE_SCOPES)}")
        # capture / smoothing a dialect cannot write: refused at the first feed move,
        # where the block would go (a located error)
        self.order = {ch: i for i, ch in enumerate(dialect.word_order)}
        self.axis_order = sorted(range(3), key=lambda j: self.order.get("XYZ"[j], 99))
        self.numbering = dialect.block_numbers if settings.block_numbers is None \
            else settings.block_numbers
        self.n_count = 0
        self.out: list[tuple[int, object]] = []
        self.hold: int | None = None
        self.cap_open = False
        self.smooth_on = False
        self.end_seen = False
        self.units: str | None = None
        self.units_seen: set[str] = set()   # every output unit system used (verification)
        self.blend_units: str | None = None  # units of the blend block written (verification)
        self.pos_mm = [math.nan] * 3
        self.pos_q = [None, None, None]
        self.motion: str | None = None
        self.model_motion: str = ""      # the source's modal motion after the last block
        self.feed_q: int | None = None
        self.cycle_key = None
        self.retract: str | None = None
        self.lines_out = 0
        self.points_out = 0             # motion blocks written (CL points of the output)
        self._more: list[str] = []      # blocks to write right after the current one
        self._f_units: str | None = None  # units of an F on a block that switches units
        self.arc_absolute = False       # G90.1 in force: I J K are absolute centres
        self.tape_marks = 0             # % lines of the input seen (the second ends the tape)
        self.footer_done = False
        self.text_caches: dict = {}     # (axis, NumberFormat) -> TextCache (_run_lines)

    # -- public -----------------------------------------------------------------------
    def emission(self, items: Iterable[Item]) -> Emission:
        """The output of ``items`` as an :class:`Emission` (what ``Dialect.emit`` returns)."""
        return Emission(self.chunks(items), self)

    def lines(self, items: Iterable[Item]) -> Iterator[str]:
        """Output lines, one at a time (see :meth:`chunks`)."""
        for chunk in self.chunks(items):
            yield from chunk

    def chunks(self, items: Iterable[Item]) -> Iterator[list[str]]:
        """Output lines in lists (a run's lines come as one list: no per-line yield)."""
        # a cycle the dialect lacks is written as its moves (with a warning)
        it = iter(expand_cycles(items, self.d, file=self.info.file, warn=self.warnings.append))
        first = next(it, None)
        self._set_units(self._units_of(first.modal if first is not None else None))
        for line in self._header():
            self.out.append((RAW, line))
        if self.s.header_comment:
            self._put(comment_word(self.s.header_comment, self.d), COMMENT_BLOCK)
        if not self.gcode_text:
            for line in self.d.preamble:
                self._put(line, BLOCK)
            self._put(code(self.d, code_of("units", self.units)), BLOCK)
        self._blend()
        if first is not None:
            self._item(first)
            out = self._drain()
            if out:
                yield out
            for item in it:
                self._item(item)
                if self.out and (self.hold is None or self.hold):
                    out = self._drain()
                    if out:
                        yield out
        self._finish()
        out = self._drain(final=True)
        if out:
            yield out

    # -- header / footer ---------------------------------------------------------------
    def _program_number(self) -> int:
        d = self.d
        n = self.s.program_number
        if n is None:
            n = self.info.program_number
        if n is None:
            n = d.default_program_number
        if not d.program_number_min <= n <= d.program_number_max:
            raise ReposError(Code.NOT_WRITABLE_IN_DIALECT,
                             f"program number {n} is outside {d.program_number_min}.."
                             f"{d.program_number_max} for dialect {d.name}",
                             file=self.info.file, hint="choose one with --program-number")
        return n

    def _expand(self, template: str) -> str:
        return template.format(program_number=self._program_number() if "{program_number" in
                               template else 0, program_name=self.info.program_name or "")

    def _header(self) -> list[str]:
        out = [self._expand(t) for t in self.d.header]
        if self.d.program_number_line:
            line = self._expand(self.d.program_number_line)
            name = self.info.program_name
            if name and "{program_name" not in self.d.program_number_line and \
                    self.d.comment_style == "paren" and self.gcode_text:
                line += self.d.space + comment_word(name, self.d)   # O1000 (MY PART)
            out.append(line)
        return out

    def _blend(self) -> None:
        tol = self.s.blend_tolerance_mm
        if tol is None or not self.d.blend:
            return
        val = tol / MM_PER_INCH if self.units == "inch" else tol
        self.blend_units = self.units          # the units the blend word is written in
        self._put(self.d.blend.format(tolerance=format_scaled(
            quantize_one(val, self.fmt["P"].decimals), self.fmt["P"])), BLOCK)

    def _finish(self) -> None:
        if self.footer_done:
            return
        self._close_capture()
        self._smoothing_off()
        if not self.end_seen and self.d.default_end_code:
            self._put(code(self.d, self.d.default_end_code), BLOCK)
        for t in self.d.footer:
            self.out.append((RAW, self._expand(t)))
        self.footer_done = bool(self.d.footer)

    def _tape_end(self) -> None:
        """The input's closing ``%``: the footer goes here, so blocks after the tape end
        stay after it (a Fanuc control reads nothing past it)."""
        if self.d.footer and not self.footer_done:
            self._finish()

    # -- output buffer -------------------------------------------------------------------
    def _put(self, text: str, kind: int = BLOCK) -> None:
        self.out.append((kind, text))

    def _drain(self, final: bool = False) -> list[str]:
        """The output lines of the entries that may be written now (not held back)."""
        limit = len(self.out) if (final or self.hold is None) else self.hold
        if limit == 0:
            return []
        if limit == len(self.out):
            entries, self.out = self.out, []
        else:
            entries, self.out = self.out[:limit], self.out[limit:]
        if self.hold is not None:
            self.hold -= limit
        d = self.d
        eob, sp, maxlen = d.end_of_block, d.space, d.max_line_length
        res: list[str] = []
        for kind, payload in entries:
            if kind & BATCH:
                texts = payload
                if self.numbering:
                    nums = self._numbers(len(texts))
                    texts = [f"N{n}{sp}{t}" for n, t in zip(nums, texts)]
                if eob:
                    texts = [t + eob for t in texts]
                if maxlen and max(map(len, texts)) > maxlen:
                    self._too_long(max(texts, key=len))
                self.lines_out += len(texts)
                if res:
                    res.extend(texts)
                else:
                    res = texts if isinstance(texts, list) else list(texts)
                continue
            text = payload
            base = kind & 3
            if base != RAW:
                if self.numbering and (base == BLOCK or d.number_comment_blocks):
                    text = f"N{self._numbers(1)[0]}{sp}{text}"
                if kind & DELETE:
                    text = "/" + text
                text += eob
            if maxlen and len(text) > maxlen:
                self._too_long(text)
            self.lines_out += 1
            res.append(text)
        return res

    def _numbers(self, count: int) -> list[int]:
        d = self.d
        cycle = (d.block_number_max - d.block_number_start) // d.block_number_step + 1
        k = np.arange(self.n_count, self.n_count + count) % cycle
        self.n_count += count
        return (d.block_number_start + k * d.block_number_step).tolist()

    def _too_long(self, text: str) -> None:
        raise ReposError(Code.NOT_WRITABLE_IN_DIALECT,
                         f"block of {len(text)} characters exceeds the dialect's "
                         f"max_line_length {self.d.max_line_length}",
                         file="<output>", source_line=text)

    # -- units / formats -----------------------------------------------------------------
    def _units_of(self, modal) -> str:
        if self.s.units != "input":
            return self.s.units
        return modal.units if modal is not None else "mm"

    def _set_units(self, units: str) -> None:
        if units == self.units:
            return
        self.units = units
        self.units_seen.add(units)
        self.scale = MM_PER_INCH if units == "inch" else 1.0
        self.fmt = {a: self.d.number_format(a, units) for a in "XYZABCIJKRQFSP"}
        self.axis_dec = [self.fmt[a].decimals for a in "XYZ"]
        self.pos_q = [None if math.isnan(v) else quantize_one(v / self.scale, dd)
                      for v, dd in zip(self.pos_mm, self.axis_dec)]
        self.feed_q = None

    def _num(self, addr: str, value_mm: float, *, length: bool = True, where=None) -> str:
        v = value_mm / self.scale if length else value_mm
        if not math.isfinite(v) or abs(v) > MAX_ABS:
            raise ReposError(Code.NOT_WRITABLE_IN_DIALECT, f"{addr} value {v!r} cannot be written",
                             **(where or {}))
        f = self.fmt.get(addr) or self.d.number_format(addr, self.units)
        return addr + format_scaled(quantize_one(v, f.decimals), f)

    # -- items ---------------------------------------------------------------------------------
    def _item(self, item: Item) -> None:
        if isinstance(item, Run):
            self._run(item)
        else:
            self._block(item)

    def _where(self, b: Block) -> dict:
        return {"file": self.info.file, "line": b.line, "source_line": b.text}

    def _block(self, b: Block) -> None:
        """One source block: its events' words, then its motion's (:mod:`.motion`)."""
        where = self._where(b)
        units = self.s.units if self.s.units != "input" else b.modal.units
        self._f_units = None
        if units != self.units:
            # an F on this block is read before its G20/G21 takes effect (RS274NGC order:
            # feed rate before length units), so it is written in the units before it
            self._f_units = self.units
            self._set_units(units)
        kinds = {e.kind for e in b.events} if b.events else _NO_KINDS
        if self.cap_open or self.smooth_on:
            self._scope_hooks(b, kinds)
        _check_tool_vector(b.tool_vector, where)
        words = self._event_words(b, where) if b.events else []
        if b.kind is Kind.CURVE:
            if b.events:
                raise ReposError(Code.NOT_WRITABLE_IN_DIALECT,
                                 "a NURBS move carrying events cannot be written", **where)
            self._curve_words(b, where)
            return
        if b.kind is Kind.OTHER and b.modal.motion != self.model_motion and \
                b.modal.motion in ("G0", "G1", "G2", "G3"):
            words.extend(self._motion_code(b.modal.motion))   # "G00" alone sets the mode
        if b.kind is Kind.OTHER and b.modal.feed_mm_min is not None and \
                self.gcode_text and _F_WORD.search(_COMMENTS.sub(" ", b.text or "")):
            # "G1 F200" alone: the feed is set where the source set it (LinuxCNC refuses
            # a G1 mode line at feed 0, and the feed belongs to this block)
            words.extend(self._feed_value(b.modal.feed_mm_min, b.modal.feed_mode))
        self.model_motion = b.modal.motion
        if b.is_motion:
            mw = self._motion_words(b, where)
            if b.machine_move:          # "G28 G91 Z0.": the machine-move code leads
                words.insert(0, mw[0])
                mw = mw[1:]
            words.extend(mw)
        if words:
            self._put_words(b, words, kinds, where)

    def _event_words(self, b: Block, where: dict) -> list[tuple[str, str]]:
        """The words of a block's events (:func:`.words.event_words`), and the writer
        state they change (program end seen, cycle, feed mode, retract, arc centres)."""
        words: list[tuple[str, str]] = []
        if any(e.kind == "opaque" and e.code == "%" for e in b.events):
            # the closing tape mark: a second %, or one after motion
            if self.tape_marks or self.points_out:
                self._tape_end()
            self.tape_marks += 1
        for e in b.events:
            words.extend(event_words(e, self.d, units=self.units,
                                     smoothing_injected=self.s.smoothing,
                                     warn=self.warnings.append, where=where,
                                     gcode_input=self.gcode_text, source=b.text))
            if e.kind == "program_end":
                self.end_seen = True
            elif e.kind == "cycle_off":
                self.cycle_key = None
                self.motion = None
            elif e.kind == "feed_mode":
                self.feed_q = None                    # F is restated after G93 / G94
            elif e.kind == "gcode" and canon(e.code) in ("G98", "G99"):
                self.retract = canon(e.code)          # the source wrote its retract mode
            elif e.kind == "gcode" and canon(e.code) in ("G90.1", "G91.1"):
                self.arc_absolute = canon(e.code) == "G90.1"   # the I J K the source set
        return words

    def _put_words(self, b: Block, words: list[tuple[str, str]], kinds, where: dict) -> None:
        """The block of ``words`` in the dialect's word order and comment style, with
        the capture / smoothing blocks a feed move or cycle opens."""
        if len(words) > 1:
            order = self.order
            words.sort(key=lambda w: order.get(w[0], 98))
        texts = [w[1] for w in words]
        if self.d.comment_style == "semicolon":
            coms = [w[1][2:] for w in words if w[0] == COMMENT]
            texts = [w[1] for w in words if w[0] != COMMENT]
            if coms:
                texts.append("; " + " ".join(coms))
        kind = COMMENT_BLOCK if all(w[0] == COMMENT for w in words) else BLOCK
        if b.block_delete or "block_delete" in kinds:
            kind |= DELETE
        is_feed = b.kind in _FEEDS
        # a canned cycle cuts: capture (not smoothing) covers it, except per-run capture
        is_cut = is_feed or (b.kind is Kind.CYCLE and self.s.capture_scope != "run")
        if is_feed:
            self._before_feed(where)
        elif is_cut:
            self._open_capture()
        if b.is_motion:
            self.points_out += 1
        self._put(self.d.space.join(texts), kind)
        if self._more:                      # the further turns of a split helix
            for text in self._more:
                self.points_out += 1
                self._put(text, kind)
            self._more = []
        if is_cut:
            self._after_feed()

    # -- hooks: capture and smoothing ---------------------------------------------------------
    def _scope_hooks(self, b: Block, kinds: set[str]) -> None:
        ends_tool = "tool_change" in kinds
        if self.cap_open:
            scope = self.s.capture_scope
            if "program_end" in kinds or (scope == "tool" and ends_tool) or (
                    scope == "run" and (ends_tool or b.kind in (Kind.RAPID, Kind.CYCLE, Kind.DWELL)
                                        or b.machine_move or "stop" in kinds)):
                self._close_capture()
        if self.smooth_on and (ends_tool or "program_end" in kinds
                               or "stop" in kinds or b.kind is Kind.CYCLE or b.machine_move
                               or any(e.kind == "length_offset" and e.value is None
                                      for e in b.events)):
            self._smoothing_off()

    def _before_feed(self, where: dict) -> None:
        if self.s.smoothing and not self.d.supports_smoothing:
            raise ReposError(Code.NOT_WRITABLE_IN_DIALECT,
                             f"dialect {self.d.name} has no smoothing codes", **where,
                             hint="set smoothing_on/smoothing_off in a --dialect-config file")
        if self.s.capture is not None and not self.d.supports_capture:
            raise ReposError(Code.CAPTURE_UNSUPPORTED,
                             f"dialect {self.d.name} has no capture blocks", **where,
                             hint="use --dialect gnc62, or set capture_on/capture_off "
                                  "in a --dialect-config file")
        if self.s.smoothing and not self.smooth_on:
            self._put(self.d.smoothing_on, BLOCK)
            self.smooth_on = True
        self._open_capture()

    def _open_capture(self) -> None:
        if self.s.capture is not None:
            if not self.cap_open:
                self._put(self.d.capture_on.format(args=self.s.capture).strip(), BLOCK)
                self.cap_open = True
            self.hold = None

    def _after_feed(self) -> None:
        if self.cap_open:
            self.hold = len(self.out)

    def _close_capture(self) -> None:
        if not self.cap_open:
            return
        at = len(self.out) if self.hold is None else self.hold
        self.out.insert(at, (BLOCK, self.d.capture_off))
        self.cap_open = False
        self.hold = None

    def _smoothing_off(self) -> None:
        if self.smooth_on:
            self._put(self.d.smoothing_off, BLOCK)
            self.smooth_on = False

    def _curve_words(self, b: Block, where) -> None:
        """A NURBS move as G1 chords within four output half-steps (emit.curves)."""
        from .curves import sample_curve

        if b.curve is None:
            raise ReposError(Code.NOT_WRITABLE_IN_DIALECT, "NURBS move without curve data", **where)
        tol = self.d.resolution_mm(self.units) * 4
        pts = sample_curve(b.curve, tol)
        if b.target is not None and not any(math.isnan(v) for v in b.target):
            pts[-1] = b.target
        self._before_feed(where)
        first = Block(kind=Kind.FEED, line=b.line, text=b.text, modal=b.modal,
                      target=tuple(float(v) for v in pts[1]))
        words = self._motion_code("G1") + self._axes(first.target, b.modal.absolute, where,
                                                      force=False) + self._feed(first)
        words.sort(key=lambda w: self.order.get(w[0], 98))
        self.points_out += 1
        self._put(self.d.space.join(w[1] for w in words), BLOCK)
        if len(pts) > 2:
            self._put_batch(self._run_lines(pts[2:], b.modal.absolute, where))
        self._after_feed()

    # -- runs (vectorised) ------------------------------------------------------------------------
    def _run(self, run: Run) -> None:
        n = len(run)
        if n == 0:
            return
        self.model_motion = run.modal.motion
        self._f_units = None
        self._set_units(self._units_of(run.modal))
        first = Block(kind=Kind.FEED, line=int(run.lines[0]), text="", modal=run.modal,
                      target=tuple(float(v) for v in run.points[0]))
        if run.blocks is not None:
            first = run.blocks[0]
        where = {"file": self.info.file, "line": first.line, "source_line": first.text}
        _check_tool_vector(run.modal.tool_vector, where)
        self._before_feed(where)
        words = self._motion_code("G1") + self._axes(first.target, run.modal.absolute, where,
                                                      force=False) + self._feed(first)
        words.sort(key=lambda w: self.order.get(w[0], 98))
        self.points_out += 1
        self._put(self.d.space.join(w[1] for w in words), BLOCK)
        if n > 1:
            self._put_batch(self._run_lines(run.points[1:], run.modal.absolute, where))
        self._after_feed()

    def _put_batch(self, texts: list[str]) -> None:
        self.points_out += len(texts)
        self.out.append((BLOCK | BATCH, texts))

    def _run_lines(self, pts_mm: np.ndarray, absolute: bool, where) -> list[str]:
        """The lines of a run's moves after its first: quantized columns, the changed-axis
        mask, each axis column's texts from its :class:`~.numbers.TextCache` (``""``
        where the axis is suppressed), joined by C-level maps."""
        pts = pts_mm / self.scale if self.scale != 1.0 else pts_mm
        if not np.all(np.abs(pts) <= MAX_ABS):
            raise ReposError(Code.NOT_WRITABLE_IN_DIALECT, "run coordinate cannot be written",
                             **where)
        dec = self.axis_dec
        if dec[0] == dec[1] == dec[2]:
            q = quantize(pts, dec[0])
        else:
            q = np.empty(pts.shape, dtype=np.int64)
            for j in range(3):
                q[:, j] = quantize(pts[:, j], dec[j])
        prev = np.empty_like(q)
        prev[0] = [_NONE if v is None else v for v in self.pos_q]
        prev[1:] = q[:-1]
        changed = q != prev if self.d.suppress_axes else np.ones_like(q, dtype=bool)
        empty = ~changed.any(axis=1)
        if empty.any():
            changed[empty, self.axis_order[0]] = True
        vals = q if absolute else q - prev
        sp = self.d.space
        lines = None
        for j in self.axis_order:            # only the words written are formatted
            ch = changed[:, j]
            col = self._texts(j).format(vals[:, j], None if ch.all() else ch)
            lines = col if lines is None else map(add, lines, col)
        cut = len(sp)                        # each word has the separator before it
        lines = list(map(itemgetter(slice(cut, None)), lines)) if cut else list(lines)
        if not self.d.suppress_motion:          # every block repeats G1 (and F)
            g1 = code(self.d, "G1") + sp
            lines = [g1 + t for t in lines]
        if not self.d.suppress_feed and self.feed_q is not None:
            f = sp + "F" + format_scaled(self.feed_q, self.fmt["F"])
            lines = [t + f for t in lines]
        self.pos_q = q[-1].tolist()
        self.pos_mm = [float(v) for v in pts_mm[-1]]
        return lines

    def _texts(self, j: int) -> TextCache:
        """The text cache of axis ``j`` in the number format in force."""
        fmt = self.fmt["XYZ"[j]]
        key = (j, fmt)
        cache = self.text_caches.get(key)
        if cache is None:
            cache = self.text_caches[key] = TextCache(fmt, self.d.space + "XYZ"[j], _NONE)
        return cache

def _check_tool_vector(tool_vector, where: dict) -> None:
    """RP501 for a tool vector other than (0, 0, 1): a plain XYZ program would drop the
    tilt (a gouge); only the machine's kinematics (emit/multiaxis) can write it."""
    if tool_vector is None or all(abs(a - c) <= 1e-9
                                  for a, c in zip(tool_vector, (0.0, 0.0, 1.0))):
        return
    raise ReposError(Code.NOT_WRITABLE_IN_DIALECT, "a tool vector other than (0, 0, 1) needs "
                     "machine kinematics, and the machine profile has none", **where,
                     hint="give a 5-axis machine: --machine gnc62-kmc400u, or --machine-set "
                          "kinematics.type=xyzac-trt (docs/kinematics.md); if an APT MSYS/ "
                          "flipped the tool axis, --apt-msys keep posts in the MCS")
