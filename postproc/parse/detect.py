"""Input format detection and safe text opening.

``open_text(path, settings)`` returns a seekable text stream with line ends
kept as written (``newline=""``):

* an empty (or blank) file is refused with RP100, and so is a binary one (a
  NUL byte, or more than 10 % control bytes, in its first 64 KiB);
* ``encoding="auto"`` decodes UTF-8 (a BOM is skipped; UTF-16 with a BOM is
  decoded as such) and reads any byte that is not valid UTF-8 as Latin-1, as
  CAM systems write Latin-1 / GBK bytes into comments; such bytes outside a
  comment are then refused by the grammar (RP101);
* an explicit encoding is strict: text it cannot decode is RP113.

``detect_format(head_text)`` decides by content, never by file name:

* ``{`` first -> ``curve`` (a geomdl JSON curve);
* otherwise the first 200 significant lines (blank lines, ``%`` lines and
  ``( )`` / ``;`` comment lines are skipped) are classified: an APT line is a
  ``$$`` comment, ``WORD/...`` (a major word of letters, digits, ``_``, ``-``
  or spaces, then ``/``) or a bare APT keyword (``PARTNO``, ``RAPID``, ``END``,
  ``FINI``, ...); a G-code line starts with a word address (``N10``, ``G1``,
  ``X-1.5``, ``#1=``, ``/``, ``O1234``, ``:1234``).  More APT lines than G-code
  lines -> ``apt``; otherwise ``gcode``.
"""

from __future__ import annotations

import codecs
import errno
import io
import os
import re
import shutil
import stat
import sys
import tempfile
from pathlib import Path

from ..errors import Code, ReposError
from .settings import ReadSettings

HEAD_BYTES = 65536
_CONTROL = bytes(c for c in range(32) if c not in (9, 10, 12, 13)) + b"\x7f"


def _latin1_fallback(err: UnicodeDecodeError):
    return err.object[err.start:err.end].decode("latin-1"), err.end


codecs.register_error("repost-latin1", _latin1_fallback)


def detect_format(head_text: str, file: str = "<input>") -> str:
    """The input format of ``head_text`` by the rule in the module docstring: each
    registered format (``postproc.parse.formats``) claims a head or votes per line."""
    text = head_text.lstrip("\ufeff \t\r\n\f")
    if not text:
        raise ReposError(Code.NOT_A_PROGRAM, "input is empty (no program text)", file=file, line=1,
                         col=1,
                         hint="check that the CAM system wrote the file completely")
    from .formats import loaded_formats

    formats = loaded_formats()          # the repost.formats.v1 registry, in line order
    for fmt in formats:
        if fmt.claims_head(text):
            return fmt.name
    votes = dict.fromkeys((f.name for f in formats), 0)
    seen = 0
    for raw in text.splitlines():
        line = raw.strip()
        if not line or line.startswith("%"):
            continue
        if line.startswith("(") or line.startswith(";"):
            continue
        seen += 1
        for fmt in formats:
            if fmt.claims_line(line):
                votes[fmt.name] += 1
                break
        if seen >= 200:
            break
    fallback = next((f.name for f in formats if f.fallback), "gcode")
    best = max(votes.values(), default=0)
    winners = [n for n, v in votes.items() if v == best]
    return fallback if fallback in winners else winners[0]


def _first_text(raw) -> tuple[bytes, int]:
    """The ``HEAD_BYTES`` from the first non-blank byte of ``raw`` on, and the
    number of line ends before them (a program after many blank lines is not
    empty); one linear scan."""
    lines = 0
    raw.seek(0)
    while True:
        pos = raw.tell()
        chunk = raw.read(HEAD_BYTES)
        if not chunk:
            return b"", lines
        body = chunk.lstrip()
        if body:
            start = pos + len(chunk) - len(body)
            lines += chunk.count(b"\n", 0, len(chunk) - len(body))
            raw.seek(start)
            return raw.read(HEAD_BYTES), lines
        lines += chunk.count(b"\n")


def sample_head(stream, chars: int = 8192) -> str:
    """The first ``chars`` characters of ``stream`` after its leading blank lines
    (the sample :func:`detect_format` classifies); the stream is rewound."""
    while True:
        chunk = stream.read(HEAD_BYTES)
        if not chunk or chunk.strip():
            break
    text = chunk.lstrip() if chunk else ""
    if len(text) < chars and chunk:
        text += stream.read(chars - len(text))
    stream.seek(0)
    return text[:chars]


def _check_bytes(head: bytes, file: str, line0: int = 0) -> str | None:
    """Refuse empty / binary heads (``line0`` line ends before ``head``); returns a
    BOM-implied encoding or None."""
    if head.startswith((codecs.BOM_UTF16_LE, codecs.BOM_UTF16_BE)):
        return "utf-16"
    if not head.strip():
        raise ReposError(Code.NOT_A_PROGRAM, "input is empty (no program text)", file=file, line=1,
                         col=1,
                         hint="check that the CAM system wrote the file completely")
    nul = head.find(b"\x00")
    if nul >= 0:
        line = line0 + head.count(b"\n", 0, nul) + 1
        raise ReposError(Code.NOT_A_PROGRAM, "input is binary, not a program (NUL byte)", file=file,
                         line=line, col=nul - (head.rfind(b"\n", 0, nul) + 1) + 1,
                         hint="repost reads G-code and APT/CL text files")
    control = sum(head.count(bytes([c])) for c in _CONTROL)
    if control > 0.1 * len(head):
        raise ReposError(Code.NOT_A_PROGRAM, "input is binary, not a program (control bytes)",
                         file=file,
                         line=1, col=1, hint="repost reads G-code and APT/CL text files")
    return "utf-8-sig" if head.startswith(codecs.BOM_UTF8) else None


def _kind(mode: int) -> str:
    return ("a folder" if stat.S_ISDIR(mode) else "a FIFO" if stat.S_ISFIFO(mode)
            else "a socket" if stat.S_ISSOCK(mode)
            else "a device" if stat.S_ISCHR(mode) or stat.S_ISBLK(mode) else "not a regular file")


def check_input(path: str | Path) -> None:
    """Refuse what cannot be an input before opening it (a FIFO would block, a
    device never ends): RP605 missing (one code, single file and batch), RP607
    a broken or looping link, RP608 not a regular file or not readable.
    ``-`` (standard input) is always accepted."""
    name = str(path)
    if name == "-":
        return
    try:
        st = os.stat(name)
    except OSError as exc:
        if os.path.islink(name):
            raise ReposError(Code.LINK_LOOP, f"input is a broken or looping symbolic link "
                             f"({exc.strerror})", file=name) from None
        if exc.errno in (errno.ENOENT, errno.ENOTDIR):
            raise ReposError(Code.INPUT_NOT_FOUND, "input file not found", file=name) from None
        raise ReposError(Code.INPUT_UNREADABLE, f"input cannot be read ({exc.strerror})",
                         file=name) from None
    if not stat.S_ISREG(st.st_mode):
        raise ReposError(Code.INPUT_UNREADABLE,
                         f"input is not a regular file ({_kind(st.st_mode)})", file=name,
                         hint="repost reads program files; use - to read standard input")
    if not os.access(name, os.R_OK):
        raise ReposError(Code.INPUT_UNREADABLE, "input cannot be read (Permission denied)",
                         file=name,
                         hint="check the file's permissions")


#: standard input is read into this much memory, then spills to a temporary file
STDIN_SPOOL_BYTES = 8 << 20


def _open_stdin():
    """Standard input as a seekable binary stream (spooled: bounded memory)."""
    spool = tempfile.SpooledTemporaryFile(max_size=STDIN_SPOOL_BYTES)
    src = getattr(sys.stdin, "buffer", sys.stdin)
    shutil.copyfileobj(src, spool)
    spool.seek(0)
    return spool


def open_text(path: str | Path, settings: ReadSettings = ReadSettings()) -> io.TextIOBase:
    """Open ``path`` (``-``: standard input) as a seekable text stream (module docstring)."""
    check_input(path)
    try:
        raw = _open_stdin() if str(path) == "-" else open(path, "rb")
    except OSError as exc:
        raise ReposError(Code.INPUT_UNREADABLE, f"input cannot be read ({exc.strerror or exc})",
                         file=str(path)) from None
    path = Path(path)
    head = raw.read(HEAD_BYTES)
    skipped = 0
    if len(head) == HEAD_BYTES and not head.strip():   # blank so far: is text to come?
        head, skipped = _first_text(raw)
    raw.seek(0)
    try:
        implied = _check_bytes(head, str(path), skipped)
    except ReposError:
        raw.close()
        raise
    if settings.encoding == "auto":
        enc, errors = implied or "utf-8", "repost-latin1"
    else:
        enc, errors = settings.encoding, "strict"
        try:
            codecs.lookup(enc)
        except LookupError:
            raw.close()
            raise ReposError(Code.NOT_TEXT, f"unknown text encoding {enc!r}",
                             file=str(path)) from None
        try:
            head.decode(enc)
        except UnicodeDecodeError as exc:
            if exc.end < len(head) - 4:  # not just a character cut at the head's end
                raw.close()
                line = head.count(b"\n", 0, exc.start) + 1
                col = exc.start - (head.rfind(b"\n", 0, exc.start) + 1) + 1
                raise ReposError(Code.NOT_TEXT, f"input is not valid {enc} text ({exc.reason})",
                                 file=str(path), line=line, col=col,
                                 hint="use --encoding auto to read other bytes as "
                                      "Latin-1") from None
    return io.TextIOWrapper(raw, encoding=enc, errors=errors, newline="")
