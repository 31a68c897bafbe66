"""G-code reader: a text stream -> :class:`~postproc.model.Program` (streamed).

``read_gcode(stream, file=, settings=)`` reads the first 64 KiB to resolve the
input dialect and the program number, then yields one :class:`Block` per
source line lazily (memory does not grow with the file).  Lines are split
into segments by :mod:`.gcode_lexer` (fast path, checked against the grammar
``grammars/gcode.lark``) and interpreted by :mod:`.gcode_modal`.

The input dialect is a :class:`~postproc.dialects.base.Dialect` object: the
G-code is read by its read rules (``P`` units, ``G4 X``, modal cycle words,
dialect-dependent codes, capture codes; docs/dialects.md).
``ReadSettings.input_dialect`` may hold that object, a registered name, or
``auto``: the first dialect whose own detection hints match the head
(``postproc.dialects.detect_dialect``: ``.ngc`` / ``#<name>`` / ``o``-word
subs -> ``linuxcnc``; ``G237`` / ``G238`` -> ``gnc62``; ``%``, ``O1234``,
``G05.1 Q`` -> ``fanuc``; else ``rs274``, where codes whose meaning differs,
such as ``G5.1``, are refused with a hint to choose ``--input-dialect``).
Resolving a name needs the dialect registry, the one place the reader
reaches up the stage order (:func:`resolve_dialect`).

``ProgramInfo.end_code`` is filled (``M2``/``M30``) once the item stream has
been read to its end; ``Program.info`` is then replaced, never mutated.
"""

from __future__ import annotations

import io
import re
from dataclasses import replace
from itertools import accumulate
from typing import Iterator, TextIO

from ..errors import Code, ReposError
from ..model import Block, ItemStream, Kind, PlainBlocks, Program, ProgramInfo
from .gcode_lexer import _NUMP, _W, FAST, LineReader, fast_shapes_checked
from .gcode_modal import GcodeInterpreter
from .gcode_subs import TRIGGER, expand_lines
from .settings import ReadSettings

HEAD_CHARS = 65536
#: ``[ \t]*`` after ``^``, never ``\s*``: \s runs over blank lines from every line start
_PROGRAM = re.compile(r"^[ \t]*(?:N\d+[ \t]*)?(?:O|:)[ \t]*0*(\d+)[ \t]*(?:\(([^()]*)\))?",
                      re.IGNORECASE | re.MULTILINE)


def resolve_dialect(spec, head: str, file: str = "<input>"):
    """The dialect object of ``spec`` (an object, a name or ``auto``): see the module
    docstring; ``postproc.dialects.input_dialect`` does the work."""
    if not isinstance(spec, str):
        return spec
    from ..dialects import input_dialect

    return input_dialect(spec, head, file)


def detect_dialect(head: str, file: str = "<input>") -> str:
    """The name of the input dialect ``auto`` resolves to."""
    return resolve_dialect("auto", head, file).name


def _program_number(head: str, file: str = "<input>") -> tuple[int | None, str | None]:
    m = _PROGRAM.search(head)
    if not m:
        return None, None
    name = m.group(2).strip() if m.group(2) else None
    if len(m.group(1)) > 9:        # beyond any controller (and int()'s 4300-digit limit)
        line = head.count("\n", 0, m.start(1)) + 1
        raise ReposError(Code.NUMBER_OUT_OF_RANGE,
                         f"program number of {len(m.group(1))} digits is out of range",
                         file=file, line=line, col=m.start(1) - head.rfind("\n", 0, m.start(1)),
                         source_line=head.splitlines()[line - 1] if head else None)
    return int(m.group(1)), name or None


def read_gcode(stream: TextIO, *, file: str = "<input>",
               settings: ReadSettings = ReadSettings()) -> Program:
    """Read a G-code program; ``items`` is a lazy generator of :class:`Block`."""
    head = stream.read(HEAD_CHARS)
    if not head.endswith(("\n", "\r")):
        head += stream.readline()
    dialect = resolve_dialect(settings.input_dialect, head, file)
    number, name = _program_number(head, file)
    info = ProgramInfo(file=file, format="gcode", dialect=dialect.name,
                       program_number=number, program_name=name)
    program = Program(info=info)
    if TRIGGER.search(head):                 # subprograms: read whole, expanded inline
        rest = stream.read(max(settings.max_subprogram_chars - len(head), 0) + 1)
        if len(head) + len(rest) <= settings.max_subprogram_chars:
            lines = expand_lines(head + rest, file=file, max_depth=settings.max_subprogram_depth,
                                 max_lines=settings.max_expanded_lines)
            program.items = _line_blocks(program, lines, file, settings, dialect)
            return program
        stream = io.StringIO(rest + stream.read(), newline="")  # too large: calls refused
    program.items = ItemStream(_blocks(program, head, stream, file, settings, dialect))
    return program


def _line_blocks(program: Program, lines, file: str, settings: ReadSettings,
                 dialect) -> Iterator[Block]:
    """One Block per ``(line number, text)`` of a program with subprograms expanded
    (:mod:`.gcode_subs`), each by the general path."""
    interp = GcodeInterpreter(file, settings, dialect)
    reader = LineReader(settings, interp.params, file)
    max_len = settings.max_line_length
    for n, text in lines:
        if len(text) > max_len:
            raise ReposError(Code.LINE_TOO_LONG, f"line is longer than {max_len} characters",
                             file=file,
                             line=n, col=max_len + 1, source_line=text[:200],
                             hint="raise ReadSettings.max_line_length if this is intended")
        if "\x00" in text:
            raise ReposError(Code.NOT_A_PROGRAM, "NUL byte in the program: this is not a text file",
                             file=file, line=n, col=text.index("\x00") + 1, source_line=text)
        yield interp.block(reader.segments(text, n), n, text)
    if interp.end_code is not None:
        program.info = replace(program.info, end_code=interp.end_code)


def _hot(md) -> tuple:
    """(kind, G digit) of the inlined hot path for modal state ``md``, or (None, None).

    It applies while the motion is G1 with a feed or G0, absolute, mm."""
    if md.absolute and md.units == "mm":
        if md.motion == "G1" and md.feed_mm_min:
            return Kind.FEED, "1"
        if md.motion == "G0":
            return Kind.RAPID, "0"
    return None, None


CHUNK_CHARS = 1 << 14   # text read and split per regex call (bounded: streaming is kept)
#: one source line of a chunk: a ``FAST`` line (groups 1-8: text, end of line, then
#: FAST's seven groups) or any other line (group 10).  ``findall`` over a chunk gives
#: every line in order, in one C call.
LINE = re.compile(rf"({FAST.pattern})(\r?\n)|([^\n]*)\n")


def _hot_lines(g: str) -> re.Pattern:
    """A line the hot path takes in ``G{g}`` mode, from its start to its line end: a
    ``FAST`` line without F whose G (if any) is ``G{g}``, with at least one axis word;
    groups X, Y, Z.  ``findall`` over a chunk gives one row per such line and none for
    any other (``^``: a match starts a line and ends at its line end)."""
    return re.compile(
        rf"(?m)^{_W}(?:[Nn]{_W}[0-9]++{_W})?+(?:[Gg]{_W}0?{g}(?![0-9.]){_W})?+(?=[XxYyZz])"
        rf"(?:[Xx]{_W}({_NUMP}){_W})?+(?:[Yy]{_W}({_NUMP}){_W})?+(?:[Zz]{_W}({_NUMP}){_W})?+\r?\n")


HOT_LINES = {"0": _hot_lines("0"), "1": _hot_lines("1")}
_LONE_CR = re.compile(r"\r(?!\n)")


def _chunks(head: str, stream, max_line: int) -> Iterator[str]:
    """The text in pieces of about ``CHUNK_CHARS`` that end at a ``\n`` (the last one
    gets one if missing); a longer line is a piece of its own.

    A file without ``\n`` (old Mac ``\r`` endings) is cut at a ``\r`` that is not the
    piece's last character, so ``\r\n`` is never split.  Memory is bounded: text
    with no line end for more than ``max_line`` characters is cut there (the reader
    then refuses that line as too long, RP106)."""
    buf = head
    size = CHUNK_CHARS
    eof = False
    while not eof:
        more = stream.read(size)
        eof = not more
        buf += more
        while len(buf) > size or (eof and buf):
            cut = buf.rfind("\n", 0, size) + 1 or buf.find("\n", size) + 1
            if not cut:
                if eof:
                    cut = len(buf)
                elif len(buf) > 4 * size:
                    cut = buf.rfind("\r", 0, len(buf) - 1) + 1
                if not cut and len(buf) > max_line:
                    cut = len(buf)
                if not cut:
                    break               # read more
            piece, buf = buf[:cut], buf[cut:]
            yield piece if piece.endswith("\n") else piece + "\n"


class _Cursor:
    """The reader's state between chunks (:func:`_blocks`): the interpreter, the line
    count ``n`` and the hot path's copy of the position and modal state."""

    __slots__ = ("interp", "file", "max_len", "lim", "segments", "fast_match", "n", "pos", "md",
                 "hot_kind", "hot_g", "all_hot")

    def __init__(self, interp: GcodeInterpreter, reader: LineReader, settings: ReadSettings,
                 file: str, fast_ok: bool) -> None:
        self.interp, self.file = interp, file
        self.max_len, self.lim = settings.max_line_length, settings.max_abs_mm
        self.segments = reader.segments
        self.fast_match = FAST.fullmatch if fast_ok else None
        self.n = 0
        self.all_hot = False      # the last chunk was all hot lines: try _hot_chunk first
        self.pos = interp.pos
        self.sync()

    def sync(self) -> None:
        """Take the position and modal state from the interpreter (after a line it read)."""
        self.pos = self.interp.pos
        self.md = self.interp.modal
        self.hot_kind, self.hot_g = _hot(self.md)


def _blocks(program: Program, head: str, stream, file: str, settings: ReadSettings,
            dialect) -> Iterator[Block | PlainBlocks]:
    """One Block per line, hot-path blocks in :class:`~postproc.model.PlainBlocks`
    batches.  Three paths, all giving the same blocks (tests prove it): the inlined
    hot path (a ``FAST`` line continuing the current G0/G1 in absolute mm: a whole
    chunk of them at once, :func:`_hot_chunk`, else line by line, :func:`_fast_rows`),
    ``GcodeInterpreter.fast`` (other ``FAST`` lines) and the general path (segments
    from the lexer / grammar, then ``GcodeInterpreter.block``).  Every shape of
    ``FAST`` is checked by the grammar once per process (``fast_shapes_checked``);
    other lines' shapes are checked by ``LineReader``.

    The text is read in chunks of ``CHUNK_CHARS``; a chunk without NUL bytes, lone
    ``\\r`` line ends or over-long lines is split into lines and ``FAST`` groups by one
    ``LINE.findall``; any other chunk is read line by line (:func:`_plain_lines`:
    ``io.StringIO(chunk, newline="")`` splits lines as the file would)."""
    interp = GcodeInterpreter(file, settings, dialect)
    fast_ok = not settings.strict_lark and fast_shapes_checked()
    cur = _Cursor(interp, LineReader(settings, interp.params, file), settings, file, fast_ok)
    max_len = settings.max_line_length
    too_long = re.compile(r"(?m)^[^\n]{%d}" % (max_len + 1)).search
    lone_cr = _LONE_CR.search
    findall = LINE.findall
    try:
        for chunk in _chunks(head, stream, max_len + 2):
            if (fast_ok and "\x00" not in chunk
                    and (len(chunk) <= max_len or too_long(chunk) is None)
                    and ("\r" not in chunk or lone_cr(chunk) is None)):
                if cur.all_hot and cur.hot_kind is not None:
                    batch = _hot_chunk(cur, chunk)
                    if batch is not None:
                        yield batch
                        continue
                yield from _fast_rows(cur, findall(chunk))
            else:
                yield from _plain_lines(cur, chunk)
    except UnicodeDecodeError as exc:
        raise ReposError(Code.NOT_TEXT, f"input is not valid text ({exc.reason})", file=file,
                         line=cur.n + 1,
                         hint="use --encoding auto to read other bytes as Latin-1") from None
    if interp.end_code is not None:
        program.info = replace(program.info, end_code=interp.end_code)


def _filled(col: tuple, vals: list, start: float) -> list[float]:
    """The values of a column of number texts (``vals``: the floats of its non-empty
    texts), ``""`` carrying the previous value (``start`` before the first): the entry
    of ``[start, *vals]`` at the count of texts so far (C-level maps, no loop)."""
    if not vals:
        return [start] * len(col)
    return list(map([start, *vals].__getitem__, accumulate(map(bool, col))))


def _hot_chunk(cur: _Cursor, chunk: str) -> PlainBlocks | None:
    """The blocks of a chunk whose every line takes the hot path, as one batch built
    column by column from one ``findall`` of :data:`HOT_LINES` (C-speed maps instead
    of a loop per line); None, changing nothing, if any line does not (then
    :func:`_fast_rows` reads it).  Tried when the chunk before was all hot lines."""
    rows = HOT_LINES[cur.hot_g].findall(chunk)
    k = len(rows)
    if not k or k != chunk.count("\n"):
        cur.all_hot = False
        return None
    lim = cur.lim
    pos = cur.pos
    axes = []
    for j, col in enumerate(zip(*rows)):
        vals = list(map(float, filter(None, col)))
        if vals and not (-lim <= min(vals) and max(vals) <= lim):
            cur.all_hot = False
            return None                   # out of range: the general path refuses it
        axes.append(vals if len(vals) == k else _filled(col, vals, pos[j]))
    targets = list(zip(*axes))
    n = cur.n
    cur.n = n + k
    cur.pos = cur.interp.pos = targets[-1]
    return PlainBlocks(cur.hot_kind, cur.md, list(range(n + 1, n + k + 1)), chunk.splitlines(),
                       targets)


def _fast_rows(cur: _Cursor, rows: list) -> Iterator[Block | PlainBlocks]:
    """The blocks of a chunk's ``LINE`` rows, line by line: hot lines are collected
    into batches, other ``FAST`` lines go to ``GcodeInterpreter.fast``, the rest to
    the general path."""
    interp = cur.interp
    segments, block, fast = cur.segments, interp.block, interp.fast
    lim = cur.lim
    n, pos, md, hot_kind, hot_g = cur.n, cur.pos, cur.md, cur.hot_kind, cur.hot_g
    b_lines: list = []        # hot lines not yet yielded
    b_texts: list = []
    b_targets: list = []
    cold = 0                  # lines not on the hot path
    for text, nw, g, f1, x, y, z, f2, eol, other in rows:
        n += 1
        if eol:
            if (hot_kind is not None and not f1 and not f2
                    and (not g or g == hot_g) and (x or y or z)):
                tx = float(x) if x else pos[0]
                ty = float(y) if y else pos[1]
                tz = float(z) if z else pos[2]
                if -lim <= tx <= lim and -lim <= ty <= lim and -lim <= tz <= lim \
                        or ((not x or -lim <= tx <= lim)
                            and (not y or -lim <= ty <= lim)
                            and (not z or -lim <= tz <= lim)):
                    pos = (tx, ty, tz)
                    b_lines.append(n)
                    b_texts.append(text)
                    b_targets.append(pos)
                    continue
            cold += 1
            if b_lines:
                yield PlainBlocks(hot_kind, md, b_lines, b_texts, b_targets)
                b_lines, b_texts, b_targets = [], [], []
            interp.pos = pos
            b = fast((nw or None, g or None, f1 or None, x or None, y or None,
                      z or None, f2 or None), n, text)
            if b is None:
                b = block(segments(text, n), n, text)
        else:
            cold += 1
            if b_lines:
                yield PlainBlocks(hot_kind, md, b_lines, b_texts, b_targets)
                b_lines, b_texts, b_targets = [], [], []
            text = other[:-1] if other.endswith("\r") else other
            interp.pos = pos
            b = block(segments(text, n), n, text)
        pos = interp.pos
        md = interp.modal
        hot_kind, hot_g = _hot(md)
        yield b
    if b_lines:
        yield PlainBlocks(hot_kind, md, b_lines, b_texts, b_targets)
    interp.pos = pos
    cur.n = n
    cur.all_hot = not cold
    cur.sync()


def _plain_lines(cur: _Cursor, chunk: str) -> Iterator[Block]:
    """The blocks of a chunk that ``LINE`` may not split (NUL bytes, lone ``\\r``, an
    over-long line), one line at a time, exactly as the file's lines."""
    interp = cur.interp
    max_len, file = cur.max_len, cur.file
    for raw in io.StringIO(chunk, newline=""):
        cur.n += 1
        n = cur.n
        text = raw.rstrip("\r\n")
        if len(text) > max_len:
            raise ReposError(Code.LINE_TOO_LONG, f"line is longer than {max_len} characters",
                             file=file, line=n, col=max_len + 1, source_line=text[:200],
                             hint="raise ReadSettings.max_line_length if this is intended")
        b = None
        if cur.fast_match is not None:
            m = cur.fast_match(text)
            if m is not None:
                b = interp.fast(m.groups(), n, text)
        if b is None:
            if "\x00" in text:
                raise ReposError(Code.NOT_A_PROGRAM,
                                 "NUL byte in the program: this is not a text file",
                                 file=file, line=n, col=text.index("\x00") + 1,
                                 source_line=text)
            b = interp.block(cur.segments(text, n), n, text)
        yield b
    cur.all_hot = False
    cur.sync()


def read_gcode_text(text: str, *, file: str = "<input>",
                    settings: ReadSettings = ReadSettings()) -> Program:
    """Convenience: read G-code held in a string."""
    return read_gcode(io.StringIO(text, newline=""), file=file, settings=settings)
