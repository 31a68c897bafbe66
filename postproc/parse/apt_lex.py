"""Logical APT/CL statements from a text stream (before the grammar sees them).

APT card rules as CL writers use them:

* ``$$`` starts a comment that runs to the end of the line; a line holding only
  a ``$$`` comment is a comment statement.
* a single ``$`` continues the statement on the next line; text after that
  ``$`` is a comment.  The logical statement is the concatenation of the parts
  before each ``$`` (so ``CUTTER/ 10.,$`` + ``  5.`` reads ``CUTTER/ 10.,  5.``).
* free-text statements (``PARTNO``, ``PPRINT``, ``INSERT``, ``TPRINT``) take the
  whole line literally: no ``$`` or ``$$`` is interpreted inside them.
* blank lines carry nothing and are skipped.

Each logical statement remembers its source segments so a column in the joined
text maps back to ``line:col`` of the physical line (:func:`locate`).
Memory per statement is bounded by ``ReadSettings.max_line_length``.
"""

from __future__ import annotations

import re
from typing import Iterable, Iterator, NamedTuple

from ..errors import Code, ReposError

_FREE_RE = re.compile(r"[ \t\f]*(PARTNO|PPRINT|INSERT|TPRINT)(?![A-Za-z0-9_])", re.I)


class Segment(NamedTuple):
    offset: int      # 0-based offset of this part in the joined statement
    line: int        # 1-based source line
    source: str      # the physical line (without line end)


class Statement(NamedTuple):
    """One logical statement.

    ``stmt`` is the text the grammar parses ("" for a pure comment), ``text``
    the statement as written (joined lines for continuations, the whole line
    including a trailing ``$$`` comment otherwise), ``comments`` the comment
    texts found on its lines, ``segments`` the physical source parts.
    """

    line: int
    text: str
    stmt: str
    comments: tuple[str, ...]
    segments: tuple[Segment, ...]       # () for a one-line statement


def locate(st: Statement, col: int) -> tuple[int, int, str]:
    """Map a 1-based column of ``st.stmt`` to (line, col, source line)."""
    if not st.segments:
        return st.line, max(1, col), st.text
    seg = st.segments[0]
    for s in st.segments:
        if s.offset <= col - 1:
            seg = s
        else:
            break
    return seg.line, max(1, col - seg.offset), seg.source


def statements(lines: Iterable[str], *, file: str, max_line_length: int) -> Iterator[Statement]:
    """Yield the logical statements of ``lines`` (an iterable of physical lines)."""
    parts: list[str] = []
    segs: list[Segment] = []
    comments: list[str] = []
    size = 0
    first = 0
    lineno = 0
    for raw in lines:
        lineno += 1
        line = raw.rstrip("\r\n")
        if len(line) > max_line_length:
            raise ReposError(Code.LINE_TOO_LONG, f"line longer than {max_line_length} characters",
                             file=file,
                             line=lineno, col=max_line_length + 1,
                             source_line=line[:200],
                             hint="CL statements are short; is this a CL file?")
        if not parts:
            if "$" not in line:
                if line and not line.isspace():
                    yield Statement(lineno, line, line, (), ())
                continue
            if _FREE_RE.match(line):
                yield Statement(lineno, line, line, (), ())
                continue
            i = line.index("$")
            if line[i + 1:i + 2] == "$":
                head = line[:i]
                comment = line[i + 2:].strip()
                if head.strip():
                    yield Statement(lineno, line, head, (comment,), ())
                else:
                    yield Statement(lineno, line, "", (comment,), ())
                continue
            first = lineno
            size = 0
        # a continued statement (or its first line)
        i = line.find("$")
        if i >= 0 and line[i + 1:i + 2] == "$":
            # `$$` on a continuation line ends the statement; the rest is comment
            part, comment, more = line[:i], line[i + 2:].strip(), False
        elif i >= 0:
            part, comment, more = line[:i], line[i + 1:].strip(), True
        else:
            part, comment, more = line, "", False
        segs.append(Segment(size, lineno, line))
        parts.append(part)
        size += len(part)
        if comment:
            comments.append(comment)
        if size > max_line_length:
            raise ReposError(Code.LINE_TOO_LONG,
                             f"continued statement longer than {max_line_length} characters",
                             file=file, line=lineno, col=1, source_line=line[:200])
        if not more:
            stmt = "".join(parts)
            yield Statement(first, stmt, "" if stmt.isspace() else stmt, tuple(comments),
                            tuple(segs))
            parts, segs, comments = [], [], []
    if parts:
        last = segs[-1]
        raise ReposError(Code.MALFORMED_APT, "statement continued with '$' at the end of the file",
                         file=file,
                         line=last.line, col=len(last.source), source_line=last.source,
                         hint="a single '$' continues a statement on the next line; "
                              "use '$$' to start a comment")
