"""Meaning of the non-motion APT post words repost interprets.

Each handler takes the parsed statement and the modal state before it and
returns ``(events, modal changes)``; a bad argument raises :class:`WordError`
pointing at the argument.  Words without a handler are kept as ``opaque``
events by the reader.  Conventions (ISO 4343 / APT post vocabulary):

* ``SPINDL/n[,RPM][,CLW|CCLW]`` (direction defaults to CLW), ``SPINDL/OFF``,
  ``SPINDL/ON`` (previous speed and direction); ``SFM``/``SMM`` refused.
* ``COOLNT/ON|FLOOD|MIST|AIR|THRU|OFF`` (ON restores the last mode, else flood).
* ``LOADTL/n[,ADJUST,h]`` and ``LOAD/TOOL,n[,ADJUST,h]`` load tool n (ADJUST sets
  the length offset register); ``SELECT/TOOL,n`` preselects.
* ``CUTCOM/LEFT|RIGHT[,XYPLAN|YZPLAN|ZXPLAN][,d]`` and ``CUTCOM/OFF``.
* ``CYCLE/type[,flags][,WORD,value|value...]`` starts a cycle, ``CYCLE/OFF`` ends it.
* ``DELAY/s`` is a dwell (seconds); ``STOP`` / ``OPSTOP`` are M0 / M1.
"""

from __future__ import annotations

from ..model import Cycle, Event, Modal
from .apt_syntax import Parsed


class WordError(Exception):
    def __init__(self, index: int, code: int, message: str, hint: str | None = None):
        super().__init__(message)
        self.index, self.code, self.message, self.hint = index, code, message, hint


def _int(p: Parsed, i: int, what: str) -> int:
    if i >= len(p.args) or isinstance(p.args[i], str):
        raise WordError(min(i, len(p.args) - 1), 207, f"{p.word}/ needs a {what} number here")
    v = p.args[i]
    if v != int(v) or not 0 <= v < 1e6:
        raise WordError(i, 207, f"{p.word}/ {what} must be a whole number 0..999999, got {v:g}")
    return int(v)


def spindle(p: Parsed, m: Modal):
    rpm = m.spindle_rpm
    code = None
    i = 0
    args = p.args
    if not args:
        raise WordError(-1, 207, "SPINDL/ needs a speed, ON or OFF")
    while i < len(args):
        a = args[i]
        if not isinstance(a, str):
            if not 0 <= a <= 1e6:
                raise WordError(i, 207, f"spindle speed {a:g} rpm is out of range")
            rpm = float(a)
            code = code or "cw"
        elif a == "RPM":
            pass
        elif a == "CLW":
            code = "cw"
        elif a == "CCLW":
            code = "ccw"
        elif a == "OFF":
            code = "off"
        elif a == "ON":
            code = m.spindle if m.spindle != "off" else "cw"
        elif a == "RANGE" and i + 1 < len(args) and not isinstance(args[i + 1], str):
            i += 1      # gear range: kept in the text, no model field
        elif a in ("SFM", "SMM"):
            raise WordError(i, 207, "constant surface speed (SFM/SMM) is not supported",
                            "give the spindle speed in RPM")
        else:
            raise WordError(i, 207, f"unknown SPINDL/ word {a}")
        i += 1
    if code is None:
        raise WordError(0, 207, "SPINDL/ needs a speed, ON or OFF")
    return [Event("spindle", code, rpm if code != "off" else None)], {"spindle": code,
                                                                      "spindle_rpm": rpm}


_COOLANT = {"FLOOD": "flood", "MIST": "mist", "AIR": "air", "THRU": "through",
            "THRUTOOL": "through", "OFF": "off"}


def coolant(p: Parsed, last_on: str):
    if len(p.args) != 1 or not isinstance(p.args[0], str):
        raise WordError(0, 207, "COOLNT/ takes one word: ON, FLOOD, MIST, AIR, THRU or OFF")
    w = p.args[0]
    if w == "ON":
        code = last_on
    elif w in _COOLANT:
        code = _COOLANT[w]
    else:
        raise WordError(0, 207, f"unknown coolant mode {w}",
                        "use ON, FLOOD, MIST, AIR, THRU or OFF")
    return [Event("coolant", code)], {"coolant": code}


def _adjust(p: Parsed, start: int):
    """Optional ``ADJUST,h`` after the tool number; other trailing values stay in the text."""
    args = p.args
    for i in range(start, len(args)):
        if args[i] == "ADJUST":
            return _int(p, i + 1, "length offset")
    return None


def load_tool(p: Parsed, m: Modal):
    """LOADTL/n[,ADJUST,h] and LOAD/TOOL,n[,ADJUST,h]."""
    if p.word == "LOAD":
        if not p.args or p.args[0] != "TOOL":
            return None
        first = 1
    else:
        first = 0
    tool = _int(p, first, "tool")
    h = _adjust(p, first + 1)
    ev = [Event("tool_change", value=tool)]
    ch: dict = {"tool": tool, "next_tool": None if m.next_tool == tool else m.next_tool}
    if h is not None:
        ev.append(Event("length_offset", code="on", value=h))
        ch["length_offset"] = h
    return ev, ch


def select_tool(p: Parsed):
    if not p.args or p.args[0] != "TOOL":
        return None
    tool = _int(p, 1, "tool")
    if len(p.args) > 2:
        raise WordError(2, 207, "SELECT/TOOL,n takes one tool number")
    return [Event("tool_select", value=tool)], {"next_tool": tool}


_PLANES = ("XYPLAN", "YZPLAN", "ZXPLAN")


def cutcom(p: Parsed):
    args = p.args
    if not args or args[0] not in ("LEFT", "RIGHT", "OFF"):
        raise WordError(0, 207, "CUTCOM/ takes LEFT, RIGHT or OFF")
    code = args[0].lower()
    d = None
    for i in range(1, len(args)):
        a = args[i]
        if isinstance(a, str):
            if a not in _PLANES or code == "off":
                raise WordError(i, 207, f"unexpected CUTCOM/ word {a}")
        elif d is None and code != "off":
            d = _int(p, i, "offset register")
        else:
            raise WordError(i, 207, "CUTCOM/ takes at most one offset register")
    return [Event("cutter_comp", code, d)], {"cutter_comp": code, "cutter_comp_d": d}


#: cycle keywords whose value is not a length (kept as written)
_NON_LENGTH = {"DWELL", "REV", "RPM", "PECKS", "NUMBER", "TIMES"}
_FEED_WORDS = {"MMPM": 1.0, "IPM": 25.4, "MMPR": 1.0, "IPR": 25.4}


def cycle(p: Parsed, scale: float) -> Cycle | None:
    """The :class:`Cycle` a ``CYCLE/type,...`` statement starts (None for OFF / INIT).

    Leading words are the cycle code and its flags (``DRILL,DEEP``); then
    ``WORD,value`` pairs; values without a keyword are positional (``P1``, ``P2``..).
    Lengths are converted to mm, ``IPM``/``IPR`` values to mm/min / mm/rev.
    """
    args = p.args
    if not args or not isinstance(args[0], str):
        raise WordError(0, 207, "CYCLE/ needs a cycle type (DRILL, DEEP, TAP, BORE, ...) or OFF")
    if args[0] in ("OFF", "INIT") and len(args) == 1:
        return None
    code = [args[0]]
    params: list[tuple[str, float]] = []
    i = 1
    while i < len(args) and isinstance(args[i], str) and (
            i + 1 >= len(args) or isinstance(args[i + 1], str)):
        code.append(args[i])
        i += 1
    npos = 0
    while i < len(args):
        a = args[i]
        if isinstance(a, str):
            if i + 1 < len(args) and not isinstance(args[i + 1], str):
                v = float(args[i + 1])
                if a in _FEED_WORDS:
                    v *= _FEED_WORDS[a]
                elif a not in _NON_LENGTH:
                    v *= scale
                params.append((a, v))
                i += 2
                continue
            code.append(a)         # a trailing flag word
            i += 1
            continue
        npos += 1
        params.append((f"P{npos}", float(a) * scale))
        i += 1
    return Cycle(code=",".join(code), params=tuple(params),
                 retract_mode="G98" if any(k == "RTRCTO" for k, _ in params) else "G99")


def cycle_return(c: Cycle) -> float:
    """Distance along the tool axis from the cycle point to where the tool ends:
    RTRCTO if given, else RAPTO, else 0 (the point itself)."""
    d = dict(c.params)
    if "RTRCTO" in d:
        return d["RTRCTO"]
    if "RAPTO" in d:
        return d["RAPTO"]
    return 0.0
