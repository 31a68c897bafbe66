"""Readers: text in, :class:`postproc.model.Program` out.

``read_program(path)`` detects the format by content (``postproc.parse.detect``)
unless ``ReadSettings.format`` names it, and streams blocks from the file.
"""

from __future__ import annotations

import io
from pathlib import Path

from ..model import Program
from .settings import ReadSettings

__all__ = ["ReadSettings", "read_program", "read_text"]


def _reader(fmt: str):
    """The reader of format ``fmt`` (the ``repost.formats.v1`` registry; RP100 unknown)."""
    from .formats import get_format

    return get_format(fmt).read


def read_text(text: str, *, file: str = "<input>",
              settings: ReadSettings = ReadSettings()) -> Program:
    """Read a program held in a string (tests, stdin)."""
    from .detect import detect_format

    fmt = settings.format if settings.format != "auto" else detect_format(text[:8192], file=file)
    return _reader(fmt)(io.StringIO(text, newline=""), file=file, settings=settings)


def read_program(path: str | Path, settings: ReadSettings = ReadSettings()) -> Program:
    """Open ``path`` and return its program; the item stream reads lazily.

    The file stays open until the stream is exhausted or garbage-collected.
    """
    from .detect import detect_format, open_text, sample_head

    name = "<stdin>" if str(path) == "-" else str(path)      # - is standard input
    stream = open_text(path, settings)   # raises RP100/RP113 with location
    head = sample_head(stream)           # after leading blank lines
    fmt = settings.format if settings.format != "auto" else detect_format(head, file=name)
    return _reader(fmt)(stream, file=name, settings=settings)
