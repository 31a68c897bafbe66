"""Which APT ``MSYS/`` frames a 3-axis program is better read without (``apt_msys = "auto"``).

NX writes CL points in the machine coordinate system (MCS) that ``MSYS/`` places
in the part's world frame.  When that frame is *flipped* (its Z axis is the world's
-Z: a proper 180-degree rotation about an axis in the XY plane, plus an origin)
and every tool vector of the file is (0, 0, 1) in the MCS, the program is a plain
3-axis program in the MCS: applying the frame would turn the tool upside down
(tool axis (0, 0, -1), which no 3-axis machine has), while the MCS coordinates are
exactly what NX's own 3-axis posts write.  ``"auto"`` therefore keeps such frames
(coordinates as written) and applies every other one; a file with any other tool
vector (5-axis) keeps the model's contract (the frame applied).

:func:`flips_only` decides that before reading: a substring search for ``MSYS``
(cheap), and only when one is present a lexical pass over the statements that
stops at the first tool vector other than (0, 0, 1).
"""

from __future__ import annotations

import re

from ..errors import ReposError
from .apt_geom import Frame
from .apt_lex import statements
from .apt_syntax import GOTO_RE, AptSyntaxError, fast_keyword, parse

MSYS_MODES = ("auto", "apply", "keep")
_MSYS_RE = re.compile(r"MSYS", re.I)
_VEC_TOL = 1e-9
_CHUNK = 1 << 20


def flipped(frame: Frame, tol: float = 1e-6) -> bool:
    """The frame's Z axis is the world's -Z."""
    z = frame.z
    return abs(z[0]) <= tol and abs(z[1]) <= tol and abs(z[2] + 1.0) <= tol


def _mentions_msys(stream) -> bool:
    tail = ""
    while True:
        chunk = stream.read(_CHUNK)
        if not chunk:
            return False
        if _MSYS_RE.search(tail + chunk):
            return True
        tail = chunk[-4:]


def flips_only(stream, *, max_line_length: int = 65536) -> bool:
    """True when the CL text has a flipped ``MSYS/`` and every written tool vector
    is (0, 0, 1) (or none is written).  Reads the seekable ``stream`` and rewinds it;
    malformed statements are left to the reader (they count as no evidence)."""
    try:
        if not _mentions_msys(stream):
            return False
        stream.seek(0)
        any_flip = False
        for st in statements(stream, file="<scan>", max_line_length=max_line_length):
            s = st.stmt.lstrip()
            head = s[:4].upper()
            if head == "MSYS":
                p = fast_keyword(s) or _parse(s)
                if p is not None and len(p.args) == 9 and Frame.check(p.args[3:6],
                                                                      p.args[6:9]) is None:
                    any_flip = any_flip or flipped(Frame((0.0, 0.0, 0.0), tuple(p.args[3:6]),
                                                         tuple(p.args[6:9])))
            elif head == "GOTO" or head == "FROM":
                v = _vector(s)
                if v is not None and (abs(v[0]) > _VEC_TOL or abs(v[1]) > _VEC_TOL or
                                      not v[2] > 0):
                    return False
        return any_flip
    except ReposError:      # a lexical error: the reader reports it, located
        return False
    finally:
        stream.seek(0)


def _parse(s: str):
    try:
        return parse(s)
    except AptSyntaxError:
        return None


def _vector(s: str):
    m = GOTO_RE.match(s)
    if m is not None:
        g = m.groups()
        return None if g[3] is None else (float(g[3]), float(g[4]), float(g[5]))
    p = fast_keyword(s) or _parse(s)
    if p is None or len(p.args) != 6:
        return None
    return tuple(float(a) for a in p.args[3:6])
