"""Reader settings (passed in; readers read no globals)."""

from __future__ import annotations

from dataclasses import dataclass

from ..settings import setting

APT_MSYS_MODES = ("auto", "apply", "keep")


@dataclass(frozen=True)
class ReadSettings:
    """How to read a program.

    ``format``: ``auto`` (by content, see ``postproc.parse.detect``), ``gcode``,
    ``apt`` or ``curve``.  ``input_dialect``: ``auto`` or a dialect name whose
    meaning of dialect-dependent codes applies (``fanuc``: ``G05.1 Q1`` is AI
    contour control; ``linuxcnc``: ``G5.1`` is a quadratic spline, ...).
    The ``max_*`` bounds cap what crafted input can cost.
    """

    #: ``auto`` or a name of the ``repost.formats.v1`` registry (the command line offers
    #: those as choices: ``postproc.commands.post``)
    format: str = setting("auto", "input format (default: detected by content)",
                          flag="--input-format")
    input_dialect: str = setting(
        "auto", "input dialect: auto, rs274, fanuc, gnc62, linuxcnc (G-code); apt, nx (CL)",
        flag="--input-dialect", metavar="NAME")
    encoding: str = setting("auto", "text encoding (auto: UTF-8, other bytes as Latin-1)",
                            flag="--encoding")
    max_line_length: int = 65536        # characters per line (RP106)
    max_words_per_line: int = 256       # RP114
    max_expression_depth: int = 32      # bracket nesting (RP108)
    max_subprogram_depth: int = 16      # nested subprogram calls expanded (RP115)
    max_expanded_lines: int = 1_000_000  # lines of a program with subprograms expanded (RP115)
    max_subprogram_chars: int = 1 << 26  # a program with subprograms is read whole: its size cap
    max_abs_mm: float = 1.0e6           # |coordinate| above this is absurd (RP105)
    max_feed_mm_min: float = 1.0e7
    strict_lark: bool = setting(False, "parse every line with the Lark grammar (no fast path; "
                                "slow)", flag="--strict-lark")
    default_feed_mm_min: float | None = None   # feed of curve files without "feed_mm_min" (--feed)
    apt_msys: str = setting(
        "auto", "APT MSYS/: auto (apply, but keep a Z-flipping frame of a file whose tool "
        "vectors are all (0,0,1)), apply the transform to the program frame, or keep CL "
        "coordinates as written (post NX CLSF in its MCS)",
        flag="--apt-msys", choices=APT_MSYS_MODES)
    max_shapes: int = 4096              # line shapes cached by the G-code fast path
    #: APT CIRCLE/ in a tilted plane -> chords within this (--tolerance)
    arc_chord_tol_mm: float = 0.01
    arc_radius_tol_mm: float = 0.005    # |start radius - end radius| allowed (RP202) ...
    #: ... or relative to the start radius (LinuxCNC spiral tolerance)
    arc_radius_tol_rel: float = 0.001
