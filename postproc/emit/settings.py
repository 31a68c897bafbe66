"""Emit settings: what the user chose for this output (the dialect holds the rest)."""

from __future__ import annotations

from dataclasses import dataclass

from ..settings import setting

CAPTURE_SCOPES = ("program", "tool", "run")
UNITS = ("input", "mm", "inch")


@dataclass(frozen=True)
class EmitSettings:
    """Per-post choices layered over the dialect's own settings.

    ``program_number``: overrides the input's program number (dialects that
    write one); ``block_numbers``: ``None`` keeps the dialect default.
    ``units``: ``input`` keeps each block's source units (an inch program
    stays inch), ``mm`` / ``inch`` convert.  ``smoothing``: switch the
    dialect's smoothing mode on around cutting (per tool).  ``capture``: the
    argument words of the dialect's capture block (``"A3 D576 C2"``), with
    ``capture_scope`` one of :data:`CAPTURE_SCOPES`.  ``blend_tolerance_mm``:
    path blending tolerance written by dialects that have one (LinuxCNC
    ``G64 P``).  ``header_comment``: one comment written after the header.
    """

    program_number: int | None = setting(
        None, "program number (dialects with an O line; overrides the input's)",
        flag="--program-number", metavar="N", ge=1,
        why="program numbers start at 1 (O0 is never written)")
    block_numbers: bool | None = setting(None, "write N numbers (default: the dialect's)",
                                         flag="--block-numbers")
    units: str = setting("input", "output units (input: keep the input's)", flag="--units",
                         choices=UNITS)
    smoothing: bool = setting(False, "switch the dialect's smoothing mode on around cutting "
                              "(per tool)", flag="--smoothing")
    capture: str | None = setting(None, 'data-capture words, e.g. "A3 D576 C2" '
                                  "(gnc62: G237 ... / G238)", flag="--capture", metavar="WORDS")
    capture_scope: str = setting("program", "one capture per program, per tool or per "
                                 "cutting run", flag="--capture-scope", choices=CAPTURE_SCOPES)
    blend_tolerance_mm: float | None = setting(
        None, "path blending tolerance (linuxcnc G64 P; default: the machine profile's)",
        flag="--blend-tolerance", dest="blend_tolerance", metavar="MM", gt=0)
    header_comment: str | None = None
