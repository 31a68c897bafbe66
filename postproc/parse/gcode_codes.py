"""What each G and M code means to repost, per input dialect.

One vocabulary for both directions: the reader classifies codes by these
tables and the writer (``postproc.emit``) writes modal states with
:func:`code_of`, the inverse of :data:`MODAL`.

G codes are named canonically (``G01`` -> ``G1``, ``G05.1`` -> ``G5.1``) and
classified into RS274NGC modal groups; a code outside these tables is refused
(RP110) rather than guessed.  Dialect-dependent codes (``G5``, ``G5.1``,
``G8``, capture codes) are resolved by the input dialect
(``Dialect.gcode_meaning``).
"""

from __future__ import annotations

#: motion group (group 1)
MOTION = {"G0", "G1", "G2", "G3"}
#: every canned cycle repost models; which of them a dialect runs is its ``cycles`` setting
CYCLES = {"G73", "G74", "G76", "G81", "G82", "G83", "G84", "G85", "G86", "G87", "G88", "G89"}
#: modal groups: code -> (group name, value)
MODAL: dict[str, tuple[str, str]] = {
    "G17": ("plane", "XY"), "G18": ("plane", "ZX"), "G19": ("plane", "YZ"),
    "G20": ("units", "inch"), "G21": ("units", "mm"),
    "G90": ("distance", "absolute"), "G91": ("distance", "incremental"),
    "G90.1": ("arc_distance", "absolute"), "G91.1": ("arc_distance", "incremental"),
    "G93": ("feed_mode", "inverse_time"), "G94": ("feed_mode", "per_min"),
    "G95": ("feed_mode", "per_rev"),
    "G40": ("cutter_comp", "off"), "G41": ("cutter_comp", "left"),
    "G42": ("cutter_comp", "right"), "G41.1": ("cutter_comp", "left"),
    "G42.1": ("cutter_comp", "right"),
    "G43": ("length", "on"), "G49": ("length", "off"),
    "G43.1": ("length_other", "G43.1"), "G43.2": ("length_other", "G43.2"),
    # Fanuc tool centre point control (RTCP, with H), the tcp_on of fanuc/gnc62 5-axis posts
    "G43.4": ("length_other", "G43.4"), "G43.5": ("length_other", "G43.5"),
    "G98": ("retract", "G98"), "G99": ("retract", "G99"),
    "G61": ("path", "G61"), "G61.1": ("path", "G61.1"), "G64": ("path", "G64"),
    "G96": ("spindle_mode", "G96"), "G97": ("spindle_mode", "G97"),
    "G15": ("cancel", "G15"), "G50": ("cancel", "G50"), "G50.1": ("cancel", "G50.1"),
    "G69": ("cancel", "G69"), "G92.1": ("cancel", "G92.1"), "G92.2": ("cancel", "G92.2"),
    "G28.1": ("store", "G28.1"), "G30.1": ("store", "G30.1"),
}
#: (group, value) -> the G code that sets it: the writer's side of :data:`MODAL` (the first
#: code listed for a value wins: ``G41``, not ``G41.1``)
CODE_OF: dict[tuple[str, str], str] = {}
for _code, _gv in MODAL.items():
    CODE_OF.setdefault(_gv, _code)
del _code, _gv


def code_of(group: str, value: str, default: str | None = None) -> str | None:
    """The G code that sets modal ``group`` to ``value`` (``("plane", "ZX")`` -> ``G18``)."""
    return CODE_OF.get((group, value), default)


WORK_OFFSETS = {"G54", "G55", "G56", "G57", "G58", "G59", "G59.1", "G59.2", "G59.3", "G54.1"}
#: non-modal codes handled as moves / dwell
NON_MODAL_MOVES = {"G28", "G30", "G53"}

#: codes refused: they change the frame or motion in ways repost does not model
REFUSED: dict[str, str] = {
    "G7": "lathe diameter mode", "G10": "setting offsets or tool data (G10) changes the frame",
    "G12": "circular pocket", "G13": "circular pocket",
    "G16": "polar coordinates", "G31": "skip function", "G33": "spindle-synchronised motion",
    "G33.1": "rigid tapping", "G38.2": "probing", "G38.3": "probing", "G38.4": "probing",
    "G38.5": "probing", "G51": "scaling", "G51.1": "mirroring", "G52": "local coordinate system",
    "G68": "coordinate rotation", "G70": "inch/metric (old code) or lathe cycle",
    "G71": "inch/metric (old code) or lathe cycle", "G92": "coordinate system offset (G92)",
    "G92.3": "restoring G92 offsets",
}

#: M codes with a model meaning
M_SPINDLE = {3: "cw", 4: "ccw", 5: "off"}
M_COOLANT = {7: "mist", 8: "flood", 9: "off"}
M_STOP = {0: "M0", 1: "M1"}
M_END = {2: "M2", 30: "M30"}
M_CONTROL = {98: "subprogram call (M98)", 99: "subprogram return (M99)"}


def canon(text: str) -> str:
    """Canonical code text for comparisons: ``M02`` -> ``M2``, ``g01`` -> ``G1``."""
    t = str(text).strip().upper()
    if len(t) < 2:
        return t
    whole, dot, frac = t[1:].partition(".")
    if whole.isdigit():
        whole = whole.lstrip("0") or "0"
    return f"{t[0]}{whole}{dot}{frac}"


def gcode_name(value: float) -> str | None:
    """Canonical name of a G/M number (``1.0`` -> ``G1``, ``5.1`` -> ``G5.1``); None if odd."""
    if value < 0 or value >= 10000:
        return None
    tenths = round(value * 10)
    if abs(value * 10 - tenths) > 1e-6:
        return None
    whole, frac = divmod(int(tenths), 10)
    return f"G{whole}" if frac == 0 else f"G{whole}.{frac}"
