"""The :class:`Dialect` base class: every output decision a controller dialect makes.

A dialect is a small subclass that states only what differs from its parent
(sqlfluff's dialect style): each decision is a class attribute declared once
with :func:`postproc.settings.attribute` (type, default, doc, choices or
range; :data:`SETTINGS` lists them), so a TOML file (``--dialect-config``, see
``postproc.dialects.config``) can override any of them without Python.
Emission itself is shared: :meth:`Dialect.emit` hands the items to
``postproc.emit.writer.Writer``, which reads these attributes.

A dialect owns both directions: the G-code reader (``postproc.parse.gcode``)
is given the dialect *object* and reads its programs by the read rules below
(units of ``P``, ``G4 X``, which cycle words stay modal, the meaning of
dialect-dependent codes, capture blocks), so a program written by a dialect is
read back by the same rules it was written with (``dwell_p_unit`` serves both).
Detection hints (``detect_patterns``, ``detect_suffixes``) choose the input
dialect of ``--input-dialect auto``; ``machine`` names its default machine
profile.
"""

from __future__ import annotations

import re
from typing import Any, Iterable, Mapping

from ..model import Item, ProgramInfo
from ..emit.numbers import NumberFormat
from ..emit.settings import EmitSettings
from ..settings import attribute, check, collect

ARC_FORMATS = ("ijk", "r")
COMMENT_STYLES = ("paren", "semicolon")
DWELL_FORMATS = ("P", "X")
#: older spellings of ``dwell``: (word, unit of P)
DWELL_ALIASES = {"P_seconds": ("P", "s"), "P_ms": ("P", "ms"), "X_seconds": ("X", None)}
P_UNITS = ("s", "ms")
CYCLE_WORD_SCOPES = ("cycle", "group")
CYCLE_REPEAT_WORDS = ("L", "K")
APT_INSERTS = ("comment", "verbatim")
NEWLINES = ("\n", "\r\n")


class Dialect:
    """Generic word-address defaults; subclasses override class attributes.

    Instances are immutable views of the class with an optional override
    mapping (already validated by :func:`postproc.dialects.config.load_config`
    or by :meth:`validate`).
    """

    name: str = "base"
    description: str = attribute("word-address G-code", "one line shown by `repost dialects`")
    header: tuple[str, ...] = attribute(
        (), "lines written first ({program_number}, {program_name} expand)")
    footer: tuple[str, ...] = attribute((), "lines written last, after the end code")
    program_number_line: str = attribute(
        "", "line after the header holding the program number ('' = none)")
    program_number_min: int = attribute(1, "smallest allowed program number", ge=0)
    program_number_max: int = attribute(9999, "largest allowed program number")
    default_program_number: int = attribute(
        1, "used when neither the input nor --program-number gives one")
    default_end_code: str = attribute("M30", "end code written when the input has none "
                                      "('' = none)")
    end_codes: tuple[str, ...] = attribute(("M2", "M30"),
                                           "program end codes this controller accepts")
    preamble: tuple[str, ...] = attribute(
        ("G90 G17",), "safety lines written before the body of non-G-code input")
    block_numbers: bool = attribute(False, "write N numbers")
    block_number_start: int = attribute(10, "first N number", ge=1)
    block_number_step: int = attribute(10, "N increment", ge=1)
    block_number_max: int = attribute(
        99999, "largest N number; numbering wraps to the start after it")
    number_comment_blocks: bool = attribute(False, "give comment-only blocks an N number too")
    word_order: str = attribute(
        "#GXYZABCIJKRPQLDHFSTM?(",
        "address letters in output order ('#' params, '?' verbatim, '(' comments)")
    decimals: dict = attribute({"X": 4, "Y": 4, "Z": 4, "A": 4, "B": 4, "C": 4, "I": 4, "J": 4,
                                "K": 4, "R": 4, "Q": 4, "F": 3, "S": 0, "P": 3},
                               "digits after the point per address, metric output")
    decimals_inch: dict = attribute({"X": 5, "Y": 5, "Z": 5, "A": 4, "B": 4, "C": 4, "I": 5,
                                     "J": 5, "K": 5, "R": 5, "Q": 5, "F": 4, "S": 0, "P": 3},
                                    "digits after the point per address, inch output")
    force_point: bool = attribute(True, "always write the decimal point (X80.)")
    trailing_zeros: bool = attribute(False, "keep zeros after the point (X80.0000)")
    leading_zero: bool = attribute(True, "write 0.5 rather than .5")
    code_digits: int = attribute(1, "minimum digits of G and M codes (2: G01, M03)",
                                 ge=0, le=3)
    register_digits: int = attribute(1, "minimum digits of H and D registers (2: H01)",
                                     ge=0, le=4)
    space: str = attribute(" ", "separator between words")
    uppercase: bool = attribute(True, "write words in upper case")
    suppress_motion: bool = attribute(True, "do not repeat an unchanged modal motion code")
    suppress_feed: bool = attribute(True, "do not repeat an unchanged F")
    suppress_axes: bool = attribute(True, "do not repeat unchanged axis words")
    arc_format: str = attribute("ijk", "ijk or r", choices=ARC_FORMATS)
    arc_turns: bool = attribute(False, "the P word gives helix turns (RS274NGC)")
    comment_style: str = attribute("paren", "paren: (text); semicolon: ; text",
                                   choices=COMMENT_STYLES)
    keep_comments: bool = attribute(True, "write comments")
    ascii_only: bool = attribute(True, "replace non-ASCII characters in comments")
    end_of_block: str = attribute("", "text appended to every block (e.g. ';')")
    newline: str = attribute("\n", "line end written to files", choices=NEWLINES)
    max_line_length: int = attribute(0, "longest block in characters (0 = no limit)", ge=0)
    smoothing_on: str = attribute("", "block switching smoothing on ('' = none)")
    smoothing_off: str = attribute("", "block switching smoothing off")
    capture_on: str = attribute(
        "", "capture start block, {args} = the --capture words ('' = none)")
    capture_off: str = attribute("", "capture end block")
    blend: str = attribute("", "path blending block, {tolerance} in output units ('' = none)")
    dwell: str = attribute("P", "G4 dwell word written: P (in dwell_p_unit) or X (seconds)",
                           choices=DWELL_FORMATS + tuple(DWELL_ALIASES))
    dwell_p_unit: str = attribute(
        "s", "unit of P in G4 and canned cycles, read and written: s or ms", choices=P_UNITS)
    dwell_x: bool = attribute(False, "read G4 X<seconds> as a dwell (Fanuc)")
    named_parameters: bool = attribute(
        True, "the control has named parameters (#<name> = v, RS274NGC); where it has not "
        "(Fanuc macro B: numbered only) an input's assignments, already evaluated into the "
        "words, are written as comments")
    modal_offsets: bool = attribute(
        False, "H and D are modal: G43 / G41 without the word keep the last one (Fanuc); "
        "else the tool in the spindle (RS274NGC)")
    cycle_words_scope: str = attribute(
        "cycle", "canned-cycle R Z Q P stay modal: cycle (while the same cycle code stays, "
        "RS274NGC) or group (until G80 / G0-G3, Fanuc)", choices=CYCLE_WORD_SCOPES)
    machine: str = attribute("", "default machine profile (postproc/sim/profiles) "
                             "('' = generic)")
    cycles: tuple[str, ...] = attribute(
        ("G73", "G81", "G82", "G83", "G84", "G85", "G86", "G87", "G88", "G89"),
        "canned cycles the controller runs, read and written (G73 G81 ...)")
    cycle_repeat_word: str = attribute(
        "L", "canned-cycle repeat count word, read and written: L or K",
        choices=CYCLE_REPEAT_WORDS)
    work_offsets: tuple[str, ...] = attribute(
        ("G54", "G55", "G56", "G57", "G58", "G59", "G59.1", "G59.2", "G59.3"),
        "work offset codes the controller has (G54 ... G59.3, G54.1)")
    coolant_codes: dict = attribute({"flood": "M8", "mist": "M7", "off": "M9"},
                                    "coolant mode -> M code")
    spindle_codes: dict = attribute({"cw": "M3", "ccw": "M4", "off": "M5"},
                                    "spindle mode -> M code")
    tool_change_code: str = attribute("M6", "M code of a tool change")
    #: orient in an expanded cycle (postproc.emit.cycle_moves)
    spindle_orient: str = attribute(
        "M19", "block orienting the spindle in a canned cycle written as moves (G76, G87)")
    #: extra APT cycle -> G code (postproc.emit.cycles.APT_CYCLES)
    apt_cycles: dict = attribute(
        {}, 'extra APT cycle name -> G code mappings (e.g. "DRILL,DEEP" = "G83")')
    apt_insert: str = attribute(
        "comment", "APT INSERT text: comment (default) or verbatim (copied as G-code)",
        choices=APT_INSERTS)
    #: 5-axis RTCP framing (docs/kinematics.md)
    tcp_on: str = attribute(
        "", "block switching tool-centre-point control on, {tool} = H register ('' = none)")
    tcp_off: str = attribute("", "block switching tool-centre-point control off")
    #: regular expressions over the first 64 KiB that mark this dialect's input, and file
    #: name endings; a class's *own* hints only (a subclass does not inherit them)
    detect_patterns: tuple[str, ...] = ()
    detect_suffixes: tuple[str, ...] = ()
    detect_priority: int = 0          # higher is tried first

    def __init_subclass__(cls, **kw: Any) -> None:
        super().__init_subclass__(**kw)
        collect(cls)           # a plugin may declare settings of its own with attribute()

    def __init__(self, overrides: Mapping[str, Any] | None = None) -> None:
        self._overrides: dict[str, Any] = {}
        overrides = dict(overrides or {})
        if overrides.get("dwell") in DWELL_ALIASES:
            word, unit = DWELL_ALIASES[overrides["dwell"]]
            overrides["dwell"] = word
            if unit is not None:
                overrides.setdefault("dwell_p_unit", unit)
        for key, value in overrides.items():
            if key not in self.__settings__:
                raise KeyError(key)
            if isinstance(value, dict) and isinstance(getattr(type(self), key), dict):
                value = {**getattr(type(self), key), **value}   # partial table override
            self._overrides[key] = value
            setattr(self, key, value)
        problem = self.validate()
        if problem is not None:
            raise ValueError(*problem)

    # -- settings -----------------------------------------------------------------
    def settings(self) -> dict[str, Any]:
        """Every setting with its effective value (``repost dialects --show``)."""
        return {k: getattr(self, k) for k in self.__settings__}

    def validate(self) -> tuple[str, str] | None:
        """``(key, message)`` of the first invalid setting, or ``None``."""
        for s in self.__settings__.values():      # the declared choices, ranges, checks
            if s.choices is not None or s.range_text() or s.validator is not None:
                try:
                    check(s, getattr(self, s.name))
                except ValueError as exc:
                    return s.name, str(exc)
        if not self.program_number_min <= self.program_number_max:
            return "program_number_max", "must be >= program_number_min >= 0"
        if not self.program_number_min <= self.default_program_number <= self.program_number_max:
            return "default_program_number", (
                f"must be within {self.program_number_min}..{self.program_number_max}")
        if self.block_number_max < self.block_number_start:
            return "block_number_max", "must be >= block_number_start"
        for key in ("decimals", "decimals_inch"):
            for addr, d in getattr(self, key).items():
                if not (isinstance(addr, str) and len(addr) == 1 and addr.isalpha()):
                    return key, f"address {addr!r} must be one letter"
                if not isinstance(d, int) or isinstance(d, bool) or not 0 <= d <= 6:
                    return key, f"{addr}: decimals must be an integer 0..6"
        for ch in self.word_order:
            if not (ch.isalpha() or ch in "#?("):
                return "word_order", f"unexpected character {ch!r}"
        from ..parse.gcode_codes import CYCLES

        unknown = [c for c in self.cycles if c not in CYCLES]
        if unknown:
            return "cycles", f"{unknown[0]} is not a canned cycle ({', '.join(sorted(CYCLES))})"
        if self.comment_style == "semicolon" and ";" in self.end_of_block:
            return "end_of_block", ("a ';' block end would be read back as part of a "
                                    "semicolon comment (comment_style = \"semicolon\")")
        from .checks import output_text_problem   # what reaches the output text

        return output_text_problem(self)

    # -- derived ---------------------------------------------------------------------
    @property
    def supports_capture(self) -> bool:
        return bool(self.capture_on)

    @property
    def supports_smoothing(self) -> bool:
        return bool(self.smoothing_on)

    @property
    def capture_codes(self) -> frozenset[str]:
        """The G codes of the capture pair (``G237``, ``G238``), read back as events."""
        return frozenset(t.split()[0].upper() for t in (self.capture_on, self.capture_off)
                         if t.strip() and t.split()[0][:1] in "Gg")

    # -- read rules ------------------------------------------------------------------
    def p_seconds(self, value: float) -> float:
        """A ``P`` dwell word of G4 or a canned cycle, as read, in seconds."""
        return float(value) / 1000.0 if self.dwell_p_unit == "ms" else float(value)

    def gcode_meaning(self, code: str) -> tuple[str, str] | None:
        """Meaning of a dialect-dependent G code in this dialect's input:
        ``("smoothing", code)``, ``("event", text)``, ``("refuse", why)``, or ``None``
        when ``code`` is not dialect-dependent.  The generic rule: the capture
        codes are events; ``G5``/``G5.x``/``G8`` mean different things on Fanuc
        (smoothing) and LinuxCNC (splines, lathe mode), so they are refused."""
        if code in self.capture_codes:
            return ("event", "data capture on" if code == self.capture_on.split()[0].upper()
                    else "data capture off")
        if code in ("G5", "G5.1", "G5.2", "G5.3", "G8"):
            return ("refuse", f"{code} means different things on Fanuc (smoothing) and "
                              "LinuxCNC (splines / lathe mode)")
        return None

    @classmethod
    def detects(cls, head: str, file: str) -> bool:
        """Whether ``head`` (the first 64 KiB) or the file name marks this dialect's
        input, by this class's own ``detect_patterns`` / ``detect_suffixes``."""
        own = vars(cls)
        if file.lower().endswith(tuple(own.get("detect_suffixes", ()))):
            return True
        return any(re.search(p, head, re.IGNORECASE | re.MULTILINE)
                   for p in own.get("detect_patterns", ()))

    def number_format(self, address: str, units: str) -> NumberFormat:
        table = self.decimals_inch if units == "inch" else self.decimals
        d = table.get(address, 4 if address not in "FS" else 3)
        return NumberFormat(decimals=d, point=self.force_point,
                            trailing_zeros=self.trailing_zeros, leading_zero=self.leading_zero)

    def resolution_mm(self, units: str = "mm") -> float:
        """Half an output step of X/Y/Z, in mm: the round-off bound of any coordinate."""
        table = self.decimals_inch if units == "inch" else self.decimals
        d = min(table.get(a, 4) for a in "XYZ")
        step = 10.0 ** -d * (25.4 if units == "inch" else 1.0)
        return step / 2.0

    # -- emission --------------------------------------------------------------------
    def emit(self, info: ProgramInfo, items: Iterable[Item],
             settings: EmitSettings = EmitSettings()):
        """The output of ``items`` in this dialect: an
        :class:`~postproc.emit.writer.Emission` (iterating it gives the lines, without
        line ends).  ``post_file`` calls this, so a plugin may override it: return
        ``super().emit(...)`` transformed with :meth:`Emission.map`, or any iterable
        of lines (``post_file`` then counts them itself)."""
        from ..emit.writer import Writer

        return Writer(self, info, settings).emission(items)

    def __repr__(self) -> str:
        extra = f" overrides={sorted(self._overrides)}" if self._overrides else ""
        return f"<dialect {self.name}{extra}>"


collect(Dialect)
#: name -> :class:`~postproc.settings.Setting` of every dialect setting (the TOML keys of
#: a dialect config), declared once above with :func:`~postproc.settings.attribute`
SETTINGS = Dialect.__settings__
