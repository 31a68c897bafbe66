"""Fanuc 0i/30i-style milling programs.

Differs from :class:`~postproc.dialects.rs274.RS274` in: ``%`` / ``O`` number
header and ``%`` footer (program number 1..9999, never ``O0``), two-digit
codes and registers (``G01``, ``M03``, ``H01``), N numbers when enabled
(max 5 digits, never ``N0``), inch resolution 0.0001, dwell ``G04 P`` in
milliseconds (``P`` takes no decimal point on Fanuc), AI contour control
``G05.1 Q1`` / ``G05.1 Q0`` as its smoothing codes.

Read rules (its input and its output read back): ``P`` of ``G4`` and of the
canned cycles in milliseconds, ``G4 X`` in seconds; cycle data (R Z Q P) held
until ``G80`` or a G0-G3 motion code, also across cycle codes; ``G5`` (HPCC),
``G5.1 Q`` (AI contour control) and ``G8 P`` (look-ahead) are smoothing codes.
Detected by a ``%`` tape mark, an ``O1234`` / ``:1234`` program number or a
smoothing code.  Default machine profile ``fanuc-aicc``.
"""

from __future__ import annotations

from .rs274 import RS274


class Fanuc(RS274):
    name = "fanuc"
    description = "Fanuc: % / O number header, G01 style, optional N numbers, G05.1 Q1 smoothing"
    header = ("%",)
    program_number_line = "O{program_number:04d}"
    footer = ("%",)
    program_number_min = 1
    program_number_max = 9999
    block_number_start = 10
    block_number_step = 10
    block_number_max = 99999
    code_digits = 2
    register_digits = 2
    decimals_inch = {**RS274.decimals_inch, "X": 4, "Y": 4, "Z": 4, "I": 4, "J": 4, "K": 4,
                     "R": 4, "Q": 4}
    dwell = "P"
    dwell_p_unit = "ms"
    named_parameters = False
    dwell_x = True
    modal_offsets = True
    cycle_words_scope = "group"
    machine = "fanuc-aicc"
    # + G74 left-hand tapping, G76 fine boring; Fanuc's G87 (back boring with a Q shift,
    # R below Z) is not RS274NGC's I J K form
    cycles = tuple(c for c in RS274.cycles if c != "G87") + ("G74", "G76")
    cycle_repeat_word = "K"                      # 0i / 30i: K repeats (L on older controls)
    work_offsets = ("G54", "G55", "G56", "G57", "G58", "G59", "G54.1")   # G54.1 P1..P48
    smoothing_on = "G05.1 Q1"
    smoothing_off = "G05.1 Q0"
    tcp_on = "G43.4 H{tool}"      # tool-centre-point control (5-axis RTCP)
    tcp_off = "G49"
    # [ \t]* rather than \s* after ^: \s would run over blank lines from every line
    # start (quadratic in the head); the first non-blank line starting with % is \A\s*%
    detect_patterns = (r"\A\s*%", r"^[ \t]*(%[ \t\r]*$|O\d+\b|:\d+)", r"G0?5\.1\s*Q|G0?8\s*P")
    detect_priority = 10

    def gcode_meaning(self, code: str) -> tuple[str, str] | None:
        if code in ("G5", "G5.1", "G8"):
            return ("smoothing", code)
        if code in ("G5.2", "G5.3"):
            return ("refuse", f"{code} has no meaning for Fanuc milling")
        return super().gcode_meaning(code)
