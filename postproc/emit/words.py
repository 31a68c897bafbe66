"""Translating model :class:`~postproc.model.Event` s into dialect words.

G-code input keeps its events as read; APT / curve input has no G-code text,
so every event is translated here the same way: ``spindle`` -> ``S.. M3``,
``tool_change`` -> ``T.. M6``, ``length_offset`` -> ``G43 H..`` / ``G49``,
``coolant`` -> the dialect's coolant M code, ``comment`` -> a comment in the
dialect's style.  ``param`` / ``gcode`` / ``mcode`` events are written as
their source text; ``opaque`` events become comments, except the unknown
one-letter words of G-code input, whose text is copied verbatim, and APT
``INSERT`` text when the dialect's ``apt_insert = "verbatim"`` (default
``comment``: CAM systems put free text there, e.g. ``[HOLDER=...]``); ``%`` tape marks are dropped
(the dialect writes its own).
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING

from ..errors import Code, ReposError
from ..model import Event
from ..parse.gcode_codes import canon, code_of  # noqa: F401  (canon: the vocabulary's)

if TYPE_CHECKING:  # pragma: no cover
    from ..dialects.base import Dialect

_COMMENTS = re.compile(r"\([^)]*\)|;.*$")
_S_WORD = re.compile(r"S\s*[\d.#\[]", re.IGNORECASE)
_SPINDLE_M = re.compile(r"M\s*0*[345](?![\d.])", re.IGNORECASE)

#: Event kinds whose output is a comment (the address used for word ordering is "(").
COMMENT = "("



def code(dialect: "Dialect", text: str) -> str:
    """``G1`` -> ``G01`` when ``code_digits == 2`` (integer part padded only)."""
    letter, num = text[0].upper(), text[1:]
    whole, dot, frac = num.partition(".")
    if whole.isdigit():
        whole = whole.lstrip("0") or "0"
        whole = whole.rjust(dialect.code_digits, "0")
    return f"{letter}{whole}{dot}{frac}"




def register(dialect: "Dialect", letter: str, value) -> str:
    return f"{letter}{int(value):0{dialect.register_digits}d}"


def clean_comment(text: str, dialect: "Dialect") -> str:
    """Comment text the dialect can hold: no nested parentheses, one line, ASCII if asked.

    The same normalisation is applied by ``postproc.verify`` before comparing.
    """
    t = " ".join(str(text).replace("(", "[").replace(")", "]").split())
    if dialect.ascii_only:
        t = "".join(ch if 32 <= ord(ch) < 127 else "?" for ch in t)
    return t


def comment_word(text: str, dialect: "Dialect") -> str:
    t = clean_comment(text, dialect)
    return f"; {t}" if dialect.comment_style == "semicolon" else f"({t})"


Words = list[tuple[str, str]]

#: events that set one modal group: kind -> (vocabulary group, the code when unknown);
#: ``units`` is written in the output units in force, the others as the event says
_MODAL_EVENTS = {"units": ("units", "G21"), "distance": ("distance", "G90"),
                 "plane": ("plane", "G17"), "feed_mode": ("feed_mode", "G94")}


def event_words(e: Event, dialect: "Dialect", *, units: str, smoothing_injected: bool,
                warn, where: dict, gcode_input: bool = True, source: str = "") -> Words:
    """``(address, text)`` words of one event (possibly none).

    ``units`` is the output units in force; ``smoothing_injected``: repost is
    writing its own smoothing blocks, so source smoothing events are dropped.
    ``warn(msg)`` records a lossy translation; ``where`` locates errors.  The G codes
    of modal states come from the one vocabulary table (``parse.gcode_codes.code_of``).
    """
    k = e.kind
    if k in _MODAL_EVENTS:
        group, default = _MODAL_EVENTS[k]
        return [("G", code(dialect, code_of(group, units if k == "units" else e.code,
                                            default)))]
    if k in ("program_number", "block_delete"):
        return []                                      # header / the "/" prefix
    if k in ("comment", "opaque"):
        return _comment_words(e, dialect, gcode_input)
    if k == "spindle":
        return _spindle_words(e, dialect, gcode_input, source)
    if k in ("coolant", "work_offset"):
        return (_coolant_words if k == "coolant" else _work_offset_words)(e, dialect, where)
    if k == "smoothing":
        return _smoothing_words(e, dialect, smoothing_injected, warn)
    if k == "param" and not dialect.named_parameters and (e.text or "").lstrip().startswith("#<"):
        # evaluated into the words already; '#<name>' would alarm the control
        warn("named parameters written as comments (their values are in the words)")
        return [(COMMENT, comment_word((e.text or "").replace("#<", "").replace(">", ""),
                                       dialect))]
    words = _simple_words(e, dialect)
    if words is None:
        warn(f"event {k!r} has no G-code form; written as a comment")
        return [(COMMENT, comment_word(f"{k} {e.code} {e.text}".strip(), dialect))]
    return words


def _simple_words(e: Event, dialect: "Dialect") -> Words | None:
    """The words of an event written from its own fields (None: a kind without them)."""
    k = e.kind
    if k == "tool_change":                              # "M6" alone: the preselected tool
        m6 = ("M", code(dialect, dialect.tool_change_code))
        return [("T", f"T{int(e.value)}"), m6] if e.value is not None else [m6]
    if k == "tool_select":
        return [("T", f"T{int(e.value)}")] if e.value is not None else []
    if k == "cutter_comp":
        words = [("G", code(dialect, code_of("cutter_comp", e.code, "G40")))]
        if e.code != "off" and e.value is not None:
            words.append(("D", register(dialect, "D", e.value)))
        return words
    if k == "length_offset":
        if e.value is None:
            return [("G", code(dialect, code_of("length", "off")))]
        return [("G", code(dialect, code_of("length", "on"))),
                ("H", register(dialect, "H", e.value))]
    if k == "stop":
        return [("M", code(dialect, e.code or "M0"))]
    if k == "program_end":
        known = {canon(c) for c in dialect.end_codes}
        c = e.code if canon(e.code) in known else dialect.default_end_code
        return [("M", code(dialect, c))] if c else []
    if k == "cycle_off":
        return [("G", code(dialect, "G80"))]
    if k in ("param", "gcode", "mcode"):
        return [({"param": "#", "gcode": "G", "mcode": "M"}[k],
                 e.text if k == "param" else e.text or e.code)]
    return None


def _comment_words(e: Event, dialect: "Dialect", gcode_input: bool) -> Words:
    """A comment, or an ``opaque`` event: dropped ``%`` tape marks (the dialect writes
    its own), verbatim APT ``INSERT`` text (``apt_insert = "verbatim"``) and unknown
    one-letter words of G-code input, else a comment."""
    if e.kind == "opaque":
        if e.code == "%":
            return []
        if (e.code.upper() == "INSERT" and dialect.apt_insert == "verbatim") or (
                gcode_input and len(e.code) == 1):
            return [("?", e.text)]
    return [(COMMENT, comment_word(e.text, dialect))] if dialect.keep_comments else []


def _spindle_words(e: Event, dialect: "Dialect", gcode_input: bool, source: str) -> Words:
    """G-code input: what the source block wrote (an S word, an M3/M4/M5, or both); the
    event alone cannot tell ``S5000`` from ``S5000 M5`` when stopped."""
    src = _COMMENTS.sub(" ", source) if gcode_input and source else None
    want_s = (src is None and e.code != "off") or (src is not None and _S_WORD.search(src))
    want_m = src is None or _SPINDLE_M.search(src)
    words = []
    if e.value is not None and want_s:
        words.append(("S", f"S{int(round(float(e.value)))}"))
    if e.code in dialect.spindle_codes and want_m:
        words.append(("M", code(dialect, dialect.spindle_codes[e.code])))
    return words


def _coolant_words(e: Event, dialect: "Dialect", where: dict) -> Words:
    parts = str(e.code).split("+")                 # "flood+mist": M8 M7 in one block
    ms = [dialect.coolant_codes.get(p) for p in parts]
    if all(ms):
        return [("M", code(dialect, m)) for m in ms]
    if e.text:
        return [("M", e.text)]
    raise ReposError(Code.NOT_WRITABLE_IN_DIALECT,
                     f"coolant mode {e.code!r} has no M code in dialect {dialect.name}",
                     hint="set coolant_codes in a --dialect-config file", **where)


def _work_offset_words(e: Event, dialect: "Dialect", where: dict) -> Words:
    parts = str(e.code).split()
    if parts and canon(parts[0]) not in {canon(c) for c in dialect.work_offsets}:
        raise ReposError(Code.NOT_WRITABLE_IN_DIALECT,
                         f"work offset {e.code} is not a work offset of dialect "
                         f"{dialect.name}", **where,
                         hint=f"if the controller has {parts[0]}, add it to work_offsets in "
                              "a --dialect-config file; else choose another offset in the "
                              "CAM system")
    return [("G", w if i else code(dialect, w)) for i, w in enumerate(parts)]


def _smoothing_words(e: Event, dialect: "Dialect", smoothing_injected: bool, warn) -> Words:
    if smoothing_injected:
        return []
    text = dialect.smoothing_on if e.code == "on" else dialect.smoothing_off
    if text:
        return [("G", text)]
    warn(f"smoothing {e.code} ({e.text or 'source'}) dropped: dialect {dialect.name} "
         "has no smoothing codes")
    return []
