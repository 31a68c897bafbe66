"""Reader settings (passed in; readers read no globals)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class ReadSettings:
    """How to read a program.

    ``format``: ``auto`` (by content, see ``postproc.parse.detect``), ``gcode``,
    ``apt`` or ``curve``.  ``input_dialect``: ``auto`` or a dialect name whose
    meaning of dialect-dependent codes applies (``fanuc``: ``G05.1 Q1`` is AI
    contour control; ``linuxcnc``: ``G5.1`` is a quadratic spline, ...).
    The ``max_*`` bounds cap what crafted input can cost.
    """

    format: str = "auto"
    input_dialect: str = "auto"
    encoding: str = "auto"              # auto: UTF-8, else Latin-1 for comment bytes
    max_line_length: int = 65536        # characters per line (RP106)
    max_words_per_line: int = 256       # RP114
    max_expression_depth: int = 32      # bracket nesting (RP108)
    max_subprogram_depth: int = 16      # nested subprogram calls expanded (RP115)
    max_expanded_lines: int = 1_000_000  # lines of a program with subprograms expanded (RP115)
    max_subprogram_chars: int = 1 << 26  # a program with subprograms is read whole: its size cap
    max_abs_mm: float = 1.0e6           # |coordinate| above this is absurd (RP105)
    max_feed_mm_min: float = 1.0e7
    strict_lark: bool = False           # True: every line through the Lark grammar (no fast path)
    default_feed_mm_min: float | None = None   # feed of curve files without "feed_mm_min" (--feed)
    #: APT MSYS/: "auto" | "apply" (to the program frame) | "keep" (as written, MCS)
    apt_msys: str = "auto"
    max_shapes: int = 4096              # line shapes cached by the G-code fast path
    #: APT CIRCLE/ in a tilted plane -> chords within this (--tolerance)
    arc_chord_tol_mm: float = 0.01
    arc_radius_tol_mm: float = 0.005    # |start radius - end radius| allowed (RP202) ...
    #: ... or relative to the start radius (LinuxCNC spiral tolerance)
    arc_radius_tol_rel: float = 0.001
