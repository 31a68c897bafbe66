"""RS274NGC as LinuxCNC 2.9 reads it.

Differs from :class:`~postproc.dialects.rs274.RS274` in: no program-number
line (O words are subroutine labels in LinuxCNC), ``M2`` when the input has
no end code, ``G64 P<tol>`` path blending (``--blend-tolerance`` or the
machine profile's ``corner_tolerance_mm``), helix turns as the ``P`` word,
lines of at most 255 characters (LinuxCNC's LINELEN).  No smoothing codes:
``G5.1`` is a quadratic spline in LinuxCNC, never AI contour control.

Read rules: RS274NGC's (``P`` in seconds; cycle words kept while the same
cycle code stays), ``G8`` is lathe radius mode (an event), ``G5``/``G5.x``
splines are refused.  Detected by a ``.ngc`` file name, ``#<name>``
parameters or ``o``-word control flow; default machine profile
``linuxcnc-2.9``.
"""

from __future__ import annotations

from .rs274 import RS274


class LinuxCNC(RS274):
    name = "linuxcnc"
    description = "LinuxCNC 2.9 RS274NGC: no O line, M2 end, G64 P blending"
    default_end_code = "M2"
    blend = "G64 P{tolerance}"
    arc_turns = True
    max_line_length = 255
    tcp_on = "M428"               # trt sample configs: switchable kinematics, TCP
    tcp_off = "M429"              # identity kinematics
    machine = "linuxcnc-2.9"
    # G64 P is a length: with 3 inch decimals 0.01 mm (0.00039 in) became P0., which
    # LinuxCNC reads as *no* tolerance; 5 decimals (0.000254 mm) as X Y Z
    decimals_inch = {**RS274.decimals_inch, "P": 5}
    # + G74 left-hand tapping; G76 is lathe threading there, G87 / G88 are unimplemented
    cycles = tuple(c for c in RS274.cycles if c not in ("G87", "G88")) + ("G74",)
    spindle_orient = "M19 R0"      # LinuxCNC orients only with an R angle word
    detect_suffixes = (".ngc",)
    detect_patterns = (r"#<|^[ \t]*o[ \t]*(\d+|<[^>]*>)[ \t]*(sub|call|if|while|do|repeat)\b",)
    detect_priority = 30

    def gcode_meaning(self, code: str) -> tuple[str, str] | None:
        if code == "G8":
            return ("event", "lathe radius mode")
        if code in ("G5", "G5.1", "G5.2", "G5.3"):
            return ("refuse", {"G5": "cubic spline", "G5.1": "quadratic spline",
                               "G5.2": "NURBS block", "G5.3": "NURBS block end"}[code]
                    + " (LinuxCNC) is not supported; repost would not follow the curve")
        return super().gcode_meaning(code)
