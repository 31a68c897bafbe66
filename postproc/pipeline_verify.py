"""Verification while writing: the output of a post is read back and compared with
its input chunk by chunk (:class:`_Lockstep`, :func:`_verify_while_writing`), in a
child process when ``parallel_verify`` (:class:`_RemoteOutput`); the settings a post
is checked with (:func:`verify_settings_for`).  :func:`postproc.pipeline.post_file`
calls it; see that module's docstring for the tolerances.
"""

from __future__ import annotations

import io
from collections import deque
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Iterator


from .emit.output import AtomicOutput
from .emit.settings import EmitSettings
from .emit.words import canon
from .errors import Code, ReposError
from .verify.records import CAPTURE_MARK
from .model import Item, Program
from .parse.settings import ReadSettings
from .regen.settings import RegenSettings

if TYPE_CHECKING:  # pragma: no cover
    from .pipeline import PostSettings
    from .sim.predicted import PredictSettings

def _read(path: Path, settings: ReadSettings) -> Program:
    from .parse import read_program

    return read_program(path, settings)


class _LineStream(io.TextIOBase):
    """A text stream over an iterator of text pieces, each ending in a newline (one
    line or many): what ``read_gcode`` needs (``read(n)`` and ``readline()``)."""

    def __init__(self, pieces: Iterator[str]) -> None:
        self._pieces = pieces
        self._buf = ""

    def read(self, n=-1):
        parts = [self._buf]
        have = len(self._buf)
        while n < 0 or have < n:
            nxt = next(self._pieces, None)
            if nxt is None:
                break
            parts.append(nxt)
            have += len(nxt)
        buf = "".join(parts)
        out, self._buf = (buf, "") if n < 0 else (buf[:n], buf[n:])
        return out

    def readline(self, *a):
        while "\n" not in self._buf:
            nxt = next(self._pieces, None)
            if nxt is None:
                out, self._buf = self._buf, ""
                return out
            self._buf += nxt
        i = self._buf.index("\n")
        out, self._buf = self._buf[:i + 1], self._buf[i + 1:]
        return out

    def __iter__(self):
        while True:
            line = self.readline()
            if not line:
                return
            yield line


def _capture_filter(dialect, capture_codes, file: str = "<output>"):
    """``strip(line)``: blanks blocks of ``capture_codes`` (``G237`` / ``G238``), which the
    G-code reader does not know (the writer placed them; see tests).  An entry with more
    than its code (``"G237 A3 D576 C2"``) is the whole block the writer wrote: a block
    of that code with other words is RP701 at its line (the capture would record
    something else)."""
    want = {canon(c.split()[0]): [canon(w) for w in c.split()] for c in capture_codes if c.split()}
    eob = getattr(dialect, "end_of_block", "")
    count = [0]
    on_code = canon(str(getattr(dialect, "capture_on", "") or "G237").split()[0]) \
        if getattr(dialect, "capture_on", "") else "G237"

    def strip(line: str) -> str:
        count[0] += 1
        words = line.rstrip("\r\n").rstrip(eob).split()
        if words and words[0][:1] in "Nn" and len(words) > 1:
            words = words[1:]
        if not words or canon(words[0]) not in want:
            return line
        expect = want[canon(words[0])]
        if len(expect) > 1 and [canon(w) for w in words] != expect:
            raise ReposError(Code.VERIFY_FAILED, f"capture block {' '.join(words)} differs from the one "
                                  f"written, {' '.join(expect)}", file=file, line=count[0],
                             col=1, source_line=line)
        on = canon(words[0]) == on_code         # checked where it stands (verify.records)
        return f"({CAPTURE_MARK}{'ON' if on else 'OFF'})\n"

    return strip


def read_posted(path: Path, dialect, capture_codes: set[str] = frozenset()) -> Program:
    """Re-read a posted file by the read rules of ``dialect`` (the output Dialect, or an
    input-dialect name / ``auto``); blocks of ``capture_codes`` are blanked
    (:func:`_capture_filter`)."""
    rs = ReadSettings(format="gcode", input_dialect=dialect)
    if not capture_codes:
        return _read(path, rs)
    from .parse.detect import open_text
    from .parse.gcode import read_gcode

    strip = _capture_filter(dialect, capture_codes, str(path))
    fh = open_text(path, rs)                 # located RP100 / RP113 like any input
    return read_gcode(_LineStream(strip(line) for line in fh), file=str(path), settings=rs)


def read_posted_lines(lines: Iterator[str], file: str, dialect,
                      capture_codes: set[str] = frozenset()) -> Program:
    """Read posted output given as text pieces ending in a newline (verification while
    writing) by the read rules of ``dialect``; with ``capture_codes`` each piece must be
    one line."""
    from .parse.gcode import read_gcode

    rs = ReadSettings(format="gcode", input_dialect=dialect)
    if capture_codes:
        strip = _capture_filter(dialect, capture_codes, file)
        lines = (strip(line) for line in lines)
    return read_gcode(_LineStream(lines), file=file, settings=rs)


class _Lockstep:
    """Verification while writing, in one pass over the input (module docstring).

    The input side is a :func:`fork` copy of the grouped item stream (the
    post reads the file once).  ``pump()`` advances the post by one chunk of output
    lines: the chunk is written to the temporary file and queued for the output
    reader (or sent to :class:`_RemoteOutput`), which pumps when its queue is
    empty.  The verifier pulls whichever side is behind, so the tee buffer and the
    line queue hold only what one side has and the other not yet compared.
    """

    def __init__(self, out: AtomicOutput) -> None:
        self.chunks: Iterator[list[str]] = iter(())
        self.out = out
        self.input: Iterator[Item] = iter(())   # the input items (a fork() copy)
        self.lines: deque = deque()
        self.done = False
        self.remote: _RemoteOutput | None = None   # output read in a child process
        self.predicted = None       # a sim.predicted.Prediction with settings.predict (the summary's)

    def pump(self) -> bool:
        if self.done:
            return False
        chunk = next(self.chunks, None)
        if chunk is None:
            self.done = True
            if self.remote is not None:
                self.remote.finish()
            return False
        self.out.write_chunks((chunk,))
        text = "\n".join(chunk) + "\n"
        if self.remote is not None:
            self.remote.send(text)
        else:
            self.lines.append(text)
        return True

    def output_text(self, by_line: bool = True) -> Iterator[str]:
        """The written text as it is pumped: line by line, or in whole chunks."""
        q = self.lines
        while True:
            while q:
                if by_line:
                    yield from io.StringIO(q.popleft(), newline="")
                else:
                    yield q.popleft()
            if not self.pump() and not q:
                return


def verify_error(report, src, hint: str) -> ReposError:
    """RP701 of a failed report, located at the first differing block of the input; the
    message names the output's line."""
    fail = report.failures()[0]
    line = fail.lines[0] if fail.lines else 0
    text = None
    if line:
        import itertools

        try:
            with open(src, encoding="latin-1", newline="") as fh:
                text = next(itertools.islice(fh, line - 1, None), None)
        except OSError:
            text = None
    return ReposError(Code.VERIFY_FAILED, f"the posted program does not match its input: {fail.name}: "
                           f"{fail.detail}", file=str(src), line=line, col=1 if line else 0,
                      source_line=text.rstrip("\r\n") if text else None, hint=hint)


def verify_settings_for(dialect, emit: EmitSettings, regen: RegenSettings, *, units: set[str],
                        input_format: str, writer, config: str | None = None) -> "object":
    """The :class:`~postproc.verify.VerifySettings` a post is checked with (module docstring);
    an output resolution the tolerance cannot hold is refused here (RP602)."""
    from .verify import VerifySettings, check_resolution, path_limit_mm

    check_resolution(dialect, regen, tuple(sorted(units)) or ("mm",), config)

    inch = "inch" in units
    h = dialect.resolution_mm("inch" if inch else "mm")
    fstep = 10.0 ** -dialect.number_format("F", "inch" if inch else "mm").decimals
    ignore = ["program_number"]
    # the writer drops the input's smoothing (it writes its own, or the dialect has no
    # codes): left out of the input side only; its own blocks out of the output side
    input_ignore = ("smoothing",) if emit.smoothing or not dialect.supports_smoothing else ()
    declared = ()
    if emit.smoothing and dialect.supports_smoothing:
        from .verify.declared import smoothing_texts

        declared = smoothing_texts(dialect)
    added_end = ""
    if not writer.end_seen and dialect.default_end_code:
        added_end = dialect.default_end_code     # the output has exactly this one more
    from .parse.formats import gcode_text

    source_gcode = gcode_text(input_format)
    if not source_gcode:
        ignore += ["units", "distance", "plane", "feed_mode"]
    elif emit.units != "input":
        ignore.append("units")            # rewritten on purpose; geometry is still checked
    if not dialect.keep_comments:
        ignore.append("comment")
    codes = [] if source_gcode else ["G98", "G99"]   # written with APT cycles
    if emit.capture is not None:
        codes += sorted(dialect.capture_codes)
    added = []
    if emit.blend_tolerance_mm is not None and dialect.blend:
        blend_inch = (getattr(writer, "blend_units", None) or ("inch" if inch else "mm")) == "inch"
        added.append((("gcode", _blend_text(dialect, emit.blend_tolerance_mm, blend_inch)),))
    dist = path_limit_mm(dialect, regen, "inch" if inch else "mm")
    rot_step = max(10.0 ** -dialect.number_format(a, "inch" if inch else "mm").decimals
                   for a in "ABC")
    return VerifySettings(max_distance_mm=dist, position_tolerance_mm=h * 1.001 + 1e-9,
                          feed_tolerance_mm_min=fstep * (25.4 if inch else 1.0) / 2 * 1.001 + 1e-9,
                          rotary_tolerance_deg=max(1e-3, rot_step / 2 * 1.001 + 1e-9),
                          ignore_kinds=tuple(ignore), ignore_codes=tuple(canon(c) for c in codes),
                          added_end_code=added_end and " ".join(canon(w) for w in added_end.split()),
                          added_groups=tuple(added), input_ignore_kinds=input_ignore,
                          declared_smoothing=declared)


def _blend_text(dialect, tolerance_mm: float, inch: bool) -> str:
    """The blend block as the writer words it (``Writer._blend``), as an event key text."""
    from .emit.numbers import format_scaled, quantize_one

    fmt = dialect.number_format("P", "inch" if inch else "mm")
    val = tolerance_mm / 25.4 if inch else tolerance_mm
    text = dialect.blend.format(tolerance=format_scaled(quantize_one(val, fmt.decimals), fmt))
    return " ".join(text.upper().split())


def _output_reader(conn, file: str, dialect, capture: set, kw: dict, parent_end=None,
                   predict: "PredictSettings | None" = None) -> None:
    """Child process of :class:`_RemoteOutput`: read the posted text it is sent (byte
    chunks, ``b""`` ends it) with the G-code reader and send back its verification
    records in batches, ``("ack", k)`` after taking text chunk ``k``, then ``("end",)``;
    a located error is sent as ``("error", fields)``.  With ``predict``, the output's
    grouped items are kept as they are read and, after ``("end",)``, timed by the
    motion model: ``("predicted", Predicted or None)``."""
    from .runtime import tune_gc
    from .runs import group_runs
    from .sim.predicted import Keep
    from .verify.declared import strip_declared
    from .verify.records import FEED, records

    tune_gc()                   # this process is ours (a child of the post)
    if parent_end is not None:  # forked with the parent's end: close it, or a killed
        parent_end.close()      # parent never gives EOF and this child waits forever
    keep: Keep | None = None

    def lines() -> Iterator[str]:
        k = size = 0
        while True:
            data = conn.recv_bytes()
            if not data:
                return
            k += 1
            conn.send(("ack", k))
            size += len(data)
            if keep is not None and size > predict.max_bytes:
                keep.drop()          # too large to time (as the file's size says)
            text = data.decode("ascii")
            if capture:              # the capture filter works line by line
                yield from io.StringIO(text, newline="")
            else:
                yield text

    try:
        prog = read_posted_lines(lines(), file, dialect, capture)
        batch: list = []
        moves = 0
        limit = kw.get("chunk_moves", 16384)
        kw = dict(kw)
        items = group_runs(prog.items)
        if predict is not None:
            items = keep = Keep(items)
        items = strip_declared(items, kw.pop("declared", ()), file)   # the post's own blocks
        # grouped, the output's runs give their records as arrays (lossless for the
        # verifier: tests/test_pipeline_tee.py); sent in batches of at most 256 records
        # or one chunk's worth of moves (one message per record made a program with an
        # event on every line slow)
        for r in records(items, input_dialect=prog.info.dialect, file=file, **kw):
            batch.append(r)
            if r[0] == FEED:
                moves += len(r[1])
            if moves >= limit or len(batch) >= 256:
                conn.send(("recs", batch))
                batch, moves = [], 0
        conn.send(("recs", batch))
        conn.send(("end",))
        if keep is not None:         # the parent verifies on meanwhile
            conn.send(("predicted", predict.of(keep.items)))
    except ReposError as err:
        loc = err.location
        conn.send(("error", (err.code, err.message, loc.file, loc.line, loc.col,
                             loc.source_line, err.hint)))
    except BaseException as exc:  # pragma: no cover - a bug: reported by the parent
        conn.send(("bug", repr(exc)))
    finally:
        conn.close()


class _RemoteOutput:
    """The output side of the lockstep verification read in a child process, so the
    second read runs on another core.  Text goes to the child as it is written
    (:meth:`send`); records come back through a receiver thread, so neither process
    ever waits on the other's pipe (no deadlock).  At most ``ahead`` text chunks are
    sent beyond what the child has taken: memory stays bounded."""

    def __init__(self, ls: "_Lockstep", file: str, dialect, capture: set, kw: dict,
                 ahead: int = 2, predict: "PredictSettings | None" = None) -> None:
        import multiprocessing as mp
        import queue
        import threading

        ctx = mp.get_context("fork" if "fork" in mp.get_all_start_methods() else "spawn")
        self.conn, child = ctx.Pipe()
        self.proc = ctx.Process(target=_output_reader, daemon=True,
                                args=(child, file, dialect, capture, kw, self.conn, predict))
        self.proc.start()
        child.close()
        self.q: "queue.Queue" = queue.Queue()
        self.ls, self.ahead = ls, ahead
        self.last = ("predicted",) if predict is not None else ("end",)   # its last message
        self.sent = self.acked = 0
        self.thread = threading.Thread(target=self._receive, daemon=True)
        self.thread.start()

    def _receive(self) -> None:
        try:
            while True:
                msg = self.conn.recv()
                self.q.put(msg)
                if msg[0] in self.last + ("error", "bug"):
                    return
        except (EOFError, OSError, TypeError, ValueError):
            # EOF, or the connection closed under a blocked recv() (TypeError /
            # ValueError from a closed multiprocessing Connection)
            self.q.put(("bug", "the output reader process ended"))

    def send(self, text: str) -> None:
        self.conn.send_bytes(text.encode("ascii", "replace"))
        self.sent += 1

    def finish(self) -> None:
        try:
            self.conn.send_bytes(b"")
        except OSError:
            pass

    def records(self) -> Iterator[tuple]:
        import queue

        while True:
            try:
                msg = self.q.get_nowait()
            except queue.Empty:
                if self.sent - self.acked <= self.ahead and self.ls.pump():
                    continue
                msg = self.q.get()
            kind = msg[0]
            if kind == "ack":
                self.acked = msg[1]
            elif kind == "recs":
                yield from msg[1]
            elif kind == "end":
                return
            elif kind == "error":
                code, message, file, line, col, source_line, hint = msg[1]
                raise ReposError(code, message, file=file, line=line, col=col,
                                 source_line=source_line, hint=hint)
            else:
                raise RuntimeError(f"verification reader failed: {msg[1]}")

    def predicted(self):
        """The output's :class:`~postproc.sim.predicted.Predicted` figures the child sends
        after its records (None when it timed nothing or ended without them)."""
        if self.last != ("predicted",):
            return None
        msg = self.q.get()
        return msg[1] if msg[0] == "predicted" else None

    def close(self) -> None:
        self.finish()
        self.proc.join(timeout=5)
        if self.proc.is_alive():
            self.proc.terminate()
            self.proc.join()
        self.thread.join(timeout=5)       # the child is gone: its recv() sees EOF
        self.conn.close()


def _predict_settings(settings: "PostSettings", dialect, src: Path):
    """The :class:`~postproc.sim.predicted.PredictSettings` of a post that predicts
    (``settings.predict``: ``"times"``, or ``"explain"`` for the share at >= 95 % of F
    as well), on the profile prediction uses (``settings_machine``); None when it does
    not predict, the input is over the size limit, or no profile resolves."""
    mode = getattr(settings, "predict", "")
    if not mode:
        return None
    from .sim.predicted import PREDICT_MAX_BYTES, PredictSettings
    from .sim.profiles import settings_machine

    if not _fits(src, PREDICT_MAX_BYTES):
        return None
    try:
        profile = settings_machine(settings, dialect)
    except ReposError:
        return None
    return PredictSettings(profile, share=mode == "explain")


def _fits(path, max_bytes: int) -> bool:
    import os

    try:
        return os.path.getsize(path) <= max_bytes
    except (OSError, TypeError):
        return False


class _EndSeen:
    end_seen = True                     # assumed while verifying; checked afterwards


def _verify_while_writing(ls: "_Lockstep", chunks, src: Path, dst, out: AtomicOutput, writer,
                          dialect, emit: EmitSettings, settings: "PostSettings", program: Program):
    """Write and verify in lockstep (:class:`_Lockstep`); returns the ``VerifyReport``.

    The tolerances depend on the output units and on whether the writer added an
    end code, which are known for sure only at the end: the check runs with the
    settings known after the first chunk, and in the rare case the final ones
    differ (a units switch later in the program, no end code in the input) the
    written file and the input are verified again from disk with the final ones.
    """
    from .runs import group_runs
    from .sim.predicted import Keep, Prediction
    from .verify import verify_programs, verify_records
    from .verify.declared import record_kw
    from .verify.records import records

    ls.chunks = chunks
    ls.pump()                           # the header and the first item: sets the units
    fmt = program.info.format
    capture = set()
    if emit.capture is not None and dialect.capture_codes:   # the blocks exactly as written
        capture = {dialect.capture_on.format(args=emit.capture).strip(), dialect.capture_off}
    elif emit.capture is not None:
        capture = set(dialect.capture_codes)       # empty: the writer refuses, located
    vs0 = verify_settings_for(dialect, emit, settings.regen, units=set(writer.units_seen),
                              input_format=fmt, writer=_EndSeen, config=settings.dialect_config)
    predict = _predict_settings(settings, dialect, src)     # time both while verifying
    keep_in = Keep(ls.input) if predict is not None else None
    a = Program(program.info, keep_in if keep_in is not None else ls.input)
    name = str(dst or "<stdout>")
    if settings.parallel_verify and not ls.done:
        kw = dict(record_kw(vs0, "output"), declared=vs0.declared_smoothing)
        remote = _RemoteOutput(ls, name, dialect, capture, kw, predict=predict)
        try:
            for text in ls.lines:       # what the first pump queued locally
                remote.send(text)
            ls.lines.clear()
            ls.remote = remote
            ra = records(a.items, input_dialect=a.info.dialect, expand_cycles_for=dialect,
                         **record_kw(vs0, "input"))
            report = verify_records(ra, remote.records(), vs0, names=(a.info.file, name))
            if predict is not None:     # the child times the output meanwhile
                ls.predicted = Prediction(predict.of(keep_in.items), remote.predicted())
        finally:
            remote.close()
    else:
        b = read_posted_lines(ls.output_text(by_line=bool(capture)), name, dialect, capture)
        b.items = group_runs(b.items)    # runs give their records as arrays (lossless)
        if predict is not None:
            b.items = keep_out = Keep(b.items)
        report = verify_programs(a, b, vs0, output_dialect=dialect)
        if predict is not None:
            ls.predicted = Prediction(predict.of(keep_in.items), predict.of(keep_out.items))
    while ls.pump():
        pass
    out.close_temp()
    if ls.predicted is not None and not _fits(out.temp_path, predict.max_bytes):
        ls.predicted = Prediction()       # over the size limit: not timed, as before
    vs1 = verify_settings_for(dialect, emit, settings.regen, units=writer.units_seen,
                              input_format=fmt, writer=writer, config=settings.dialect_config)
    if vs1 != vs0:
        a = _read(src, settings.read)
        b = read_posted(out.temp_path, dialect, capture)
        b.info = replace(b.info, file=str(dst or "<stdout>"))
        report = verify_programs(a, b, vs1, output_dialect=dialect)
    return report
