"""What the post writes of its own, told apart from what it must keep.

A post drops some of its input's events on purpose and adds blocks of its own; the
verifier must leave exactly those out and nothing more, or an output with one more
block than declared passes:

* ``VerifySettings.input_ignore_kinds`` -- kinds the writer drops from its input
  (smoothing, where it writes its own or the dialect has no codes): left out of the
  input side only (:func:`record_kw`), so the same kind in the output is a difference;
* ``VerifySettings.declared_smoothing`` -- the smoothing blocks the writer places
  itself (``--smoothing``: the dialect's ``smoothing_on`` / ``smoothing_off``), by the
  text the reader gives them; only those are taken out of the output side, and only
  where the writer places them (:func:`strip_declared`).  An injected ``G8 P1`` is a
  difference; an injected ``G05.1 Q0`` in a cut or a second ``G05.1 Q1`` is out of place.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Iterable, Iterator

from ..errors import Code, ReposError
from ..model import Kind, Run


def record_kw(settings, side: str) -> dict:
    """The :func:`postproc.verify.records.records` keywords of one side (``"input"`` or
    ``"output"``) of a verification with ``settings``."""
    kinds = tuple(settings.ignore_kinds)
    if side == "input":
        kinds += tuple(k for k in settings.input_ignore_kinds if k not in kinds)
    return dict(ignore_kinds=kinds, ignore_codes=settings.ignore_codes,
                curve_tol_mm=settings.arc_sagitta_mm, chunk_moves=settings.stream_chunk_moves)


def smoothing_texts(dialect) -> tuple[str, str] | tuple[()]:
    """``(on, off)``: the text the dialect's own reader gives its ``smoothing_on`` /
    ``smoothing_off`` blocks (``G05.1 Q1`` -> ``G5.1 Q1``), what :func:`strip_declared`
    matches; ``()`` when the dialect has no smoothing codes."""
    from ..parse import read_text
    from ..parse.settings import ReadSettings

    rs = ReadSettings(format="gcode", input_dialect=dialect)
    out = []
    for text in (dialect.smoothing_on, dialect.smoothing_off):
        found = [e.text for b in read_text(text + "\n", file="<dialect>", settings=rs).items
                 for e in getattr(b, "events", ()) if e.kind == "smoothing"] if text else []
        if len(found) != 1:
            return ()
        out += found
    return tuple(out)


_FEEDS = (Kind.FEED, Kind.ARC, Kind.CURVE)


def strip_declared(items: Iterable, declared: tuple[str, ...], file: str = "<output>") -> Iterator:
    """``items`` with the post's own smoothing blocks (``declared``: their ``(on, off)``
    texts) taken out of their blocks, checked where they stand as the writer places
    them: on and off alternate, starting with on; every feed move runs with smoothing
    on; it is off at a tool change, stop, end, canned cycle, machine move or G49 (where
    the writer switches it off) and when the program ends.  Anything else is RP701 at the output's line (an
    injected ``G05.1 Q0`` in a cut, a second ``G05.1 Q1``, a dropped one).  No cost
    without ``declared``."""
    if not declared:
        yield from items
        return
    on_text, off_text = declared
    on = False
    last = None
    for it in items:
        last = it
        if isinstance(it, Run) or it.kind in _FEEDS:
            if not on:
                raise _misplaced(it, file, "a feed move with smoothing off: the post switches "
                                 f"it on ({on_text}) before every cutting move")
        events = () if isinstance(it, Run) else it.events
        if on and _ends_smoothing(it, events):
            raise _misplaced(it, file, f"smoothing on here: the post writes {off_text} before "
                             "a tool change, stop, end, canned cycle, machine move or G49")
        if not events or not any(e.kind == "smoothing" for e in events):
            yield it
            continue
        kept = []
        for e in events:
            if e.kind == "smoothing" and e.text in (on_text, off_text):
                if (e.text == on_text) == on:
                    raise _misplaced(it, file, f"{e.text}: smoothing is already "
                                     f"{'on' if on else 'off'} here, the post writes it once")
                on = not on
            else:
                kept.append(e)
        yield replace(it, events=tuple(kept))
    if on and last is not None:
        raise _misplaced(last, file, f"the program ends with smoothing on: the post writes "
                         f"{off_text} before the end")


_OFF_EVENTS = frozenset(("tool_change", "program_end", "stop"))


def _ends_smoothing(it, events) -> bool:
    """Whether the writer switches smoothing off before block ``it``
    (``postproc.emit.writer.Writer._scope_hooks``)."""
    if isinstance(it, Run):
        return False
    return (it.kind is Kind.CYCLE or it.machine_move is not None
            or any(e.kind in _OFF_EVENTS or (e.kind == "length_offset" and e.value is None)
                   for e in events))


def _misplaced(it, file: str, why: str) -> ReposError:
    if isinstance(it, Run):
        line = int(it.lines[0])
        text = it.blocks[0].text if it.blocks is not None else None
    else:
        line, text = it.line, it.text
    return ReposError(Code.VERIFY_FAILED, f"smoothing block out of place: {why}", file=file,
                      line=line, col=1 if line else 0, source_line=text or None)
