"""Input formats: plugins in the entry-point group ``repost.formats.v1``.

A format is a :class:`InputFormat` subclass: its ``name`` (what
``--input-format`` and ``ProgramInfo.format`` say), ``read(stream, file=,
settings=)`` returning a :class:`~postproc.model.Program`, and how content
detection (:func:`postproc.parse.detect.detect_format`) recognises it:

* ``claims_head(text)``: the head alone decides (a curve file starts with ``{``);
* ``claims_line(line)``: one significant line votes for this format; lines are
  offered to the formats in ``line_order`` and the first that claims a line
  gets its vote; the most votes wins, a tie goes to the ``fallback`` format.

``gcode_text`` says the program's blocks are G-code text that carry their
own modal words (units, plane, retract mode) and are re-read by the writer
and the verifier.  Built-ins (gcode, apt, curve) register in
``pyproject.toml`` like third-party formats, with the shared manager
(:mod:`postproc.registry`: a name registered twice is refused, RP615; an
unknown name is RP100).  Adding a format is one module plus one entry point.
"""

from __future__ import annotations

import re
from abc import ABC, abstractmethod
from functools import lru_cache

from ..registry import Registry, build_registry
from ..errors import Code

GROUP = "repost.formats.v1"

#: a line of APT / CL data: a ``$$`` comment, ``WORD/...`` or a bare APT keyword
APT_LINE = re.compile(r"^\s*(\$\$|[A-Z][A-Z0-9_\- ]*\s*/|"
                      r"(PARTNO|PPRINT|INSERT|TPRINT|RAPID|MULTAX|END|FINI|STOP|OPSTOP|"
                      r"END-OF-PATH|NOPOST|REMARK|CLEARP|REWIND|MACHIN|UNITS|SPINDL|COOLNT|"
                      r"CUTCOM|CYCLE|LOADTL|FEDRAT|GOTO|CIRCLE)\b)", re.IGNORECASE)
#: a line of G-code: a word address (``N10``, ``G1``, ``X-1.5``, ``#1=``, ``/``, ``O1234``,
#: ``:1234``)
GCODE_LINE = re.compile(r"^\s*(/\s*)?([A-Za-z]\s*[-+]?(\d|\.\d)|#|:\d|\[)")

__all__ = ["GROUP", "InputFormat", "FormatPluginWarning", "format_names", "get_format",
           "gcode_text", "registry"]


class FormatPluginWarning(UserWarning):
    """An input-format plugin could not be loaded (the message names its package)."""


class InputFormat(ABC):
    """One input format (subclass and register under ``repost.formats.v1``)."""

    name = ""
    description = ""
    #: blocks are G-code text carrying their own modal words (see the module docstring)
    gcode_text = False
    #: detection: lower offers a line first; the fallback format wins ties
    line_order = 100
    fallback = False

    def claims_head(self, text: str) -> bool:
        """The head of the file (leading blanks stripped) is certainly this format."""
        return False

    def claims_line(self, line: str) -> bool:
        """One significant line (stripped, not blank, not a comment) looks like this format."""
        return False

    @abstractmethod
    def read(self, stream, *, file: str, settings):
        """The program read from ``stream`` (every format implements it)."""


class GcodeFormat(InputFormat):
    name = "gcode"
    description = "RS274 / ISO G-code (every dialect, docs/input.md)"
    gcode_text = True
    line_order = 20
    fallback = True

    def claims_line(self, line: str) -> bool:
        return GCODE_LINE.match(line) is not None

    def read(self, stream, *, file: str, settings):
        from .gcode import read_gcode

        return read_gcode(stream, file=file, settings=settings)


class AptFormat(InputFormat):
    name = "apt"
    description = "APT / CL data (docs/input-apt.md)"
    line_order = 10

    def claims_line(self, line: str) -> bool:
        return APT_LINE.match(line) is not None

    def read(self, stream, *, file: str, settings):
        from .apt import read_apt

        return read_apt(stream, file=file, settings=settings)


class CurveFormat(InputFormat):
    name = "curve"
    description = "a geomdl JSON curve file"

    def claims_head(self, text: str) -> bool:
        return text.startswith("{")

    def read(self, stream, *, file: str, settings):
        from .curvefile import read_curve

        return read_curve(stream, file=file, settings=settings)


def _format_base() -> type:
    return InputFormat


def make_registry(eps=None) -> Registry:
    """A registry of ``eps`` (default: the installed entry points of :data:`GROUP`)."""
    return build_registry(eps, group=GROUP, twice_code=615, kind="input format",
                          base=_format_base, warning=FormatPluginWarning, unknown_code=100)


@lru_cache(maxsize=1)
def registry() -> Registry:
    """The process-wide registry (entry points are listed once)."""
    return make_registry()


@lru_cache(maxsize=None)
def get_format(name: str) -> InputFormat:
    """The format registered as ``name`` (RP100 unknown, RP615 broken plugin)."""
    from ..errors import ReposError

    return registry().get(name, broken_code=Code.FORMAT_PLUGIN_ERROR, unknown=lambda exc: ReposError(
        Code.NOT_A_PROGRAM, f"unknown input format {name!r}", hint=exc.hint))()


def format_names() -> list[str]:
    """The registered format names (for ``--input-format`` choices)."""
    return registry().names()


def loaded_formats() -> list[InputFormat]:
    """Every format that loads, in detection order (``line_order``, then name)."""
    out = [get_format(n) for n in registry().names() if registry().load(n) is not None]
    return sorted(out, key=lambda f: (f.line_order, f.name))


def gcode_text(name: str) -> bool:
    """Are the blocks of a program in format ``name`` G-code text (False if unknown)?"""
    from ..errors import ReposError

    try:
        return get_format(name).gcode_text
    except ReposError:                  # an unknown or broken format is not G-code text
        return False
