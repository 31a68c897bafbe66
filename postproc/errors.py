"""Located, numbered errors (ezdxf style: stable codes, grouped by pipeline stage).

Code ranges (stable; never renumber, only add):

* 1xx parse   -- the input text cannot be read faithfully
* 2xx model   -- the text parses but describes an impossible / unsupported program
* 3xx fit     -- refitting a run into a NURBS curve failed
* 4xx regen   -- regenerating cutter-location points failed
* 5xx emit    -- the output program cannot be written in the chosen dialect
* 6xx settings -- machine profiles, dialect configs, repost.toml
* 7xx verify  -- the posted program does not match its input
* 9xx internal -- a bug in repost, caught by the command line's last guard

Every error renders as ``file:line:col: RPnnn error: message`` followed by the
offending source line, a caret under the column, and an optional hint.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from enum import IntEnum

class Code(IntEnum):
    """Error codes by name (ezdxf's audit codes style): ``Code.VERIFY_FAILED`` is 701.

    Each member carries its one-line ``meaning``; :data:`CODES` and
    ``docs/errors.md`` are generated from this enum.  Add members, never renumber.
    """

    meaning: str

    def __new__(cls, value: int, meaning: str) -> "Code":
        obj = int.__new__(cls, value)
        obj._value_ = value
        obj.meaning = meaning
        return obj

    NOT_A_PROGRAM = 100, "input is not a program (empty, binary or unknown format)"
    UNEXPECTED_CHARACTER = 101, "unexpected character"
    WORD_WITHOUT_NUMBER = 102, "word without a number"
    UNTERMINATED_COMMENT = 103, "unterminated comment"
    MALFORMED_NUMBER = 104, "malformed number"
    NUMBER_OUT_OF_RANGE = 105, "number out of range (NaN, infinity or absurd magnitude)"
    LINE_TOO_LONG = 106, "line too long"
    EXPRESSION_ERROR = 107, "expression error"
    EXPRESSION_TOO_DEEP = 108, "expression nested too deeply"
    UNSUPPORTED_CONTROL_FLOW = 109, "unsupported control-flow construct (O-word, GOTO, IF, WHILE)"
    UNKNOWN_CODE = 110, "unknown or unsupported G or M code"
    UNKNOWN_PARAMETER = 111, "unknown parameter"
    MALFORMED_APT = 112, "malformed APT/CL statement"
    NOT_TEXT = 113, "input is not valid text (encoding)"
    TOO_MANY_WORDS = 114, "too many words or statements on one line"
    SUBPROGRAM_NOT_EXPANDED = 115, "subprogram call cannot be expanded (not in the file, too deep, too large)"
    ARC_WITHOUT_CENTRE = 201, "arc without centre or radius"
    ARC_INCONSISTENT = 202, "arc geometry is inconsistent (radius mismatch)"
    CONFLICTING_WORDS = 203, "conflicting words in one block (e.g. two motion codes, mixed units)"
    MOTION_BEFORE_STATE = 204, "motion before units or position are known"
    INVALID_NURBS = 205, "invalid NURBS definition"
    FEED_WITHOUT_RATE = 206, "feed move without a feed rate"
    INVALID_WORD_VALUE = 207, "invalid value for a word"
    APT_CIRCLE_WITHOUT_GOTO = 220, "APT CIRCLE/ not followed by its end point GOTO/"
    ARC_PLANE_TILTED = 221, "arc plane is not XY, ZX or YZ (no longer raised: APT tilted CIRCLE/ arcs are linearised)"
    INVALID_FRAME = 222, "invalid coordinate frame (APT MSYS axes not orthonormal)"
    ROTARY_OUT_OF_LIMITS = 230, "tool vector out of the machine's rotary-axis limits on both solutions"
    ROTARY_FLIP_OUT_OF_LIMITS = 231, "rotary flip needed where the other solution is out of limits too"
    REFIT_NOT_CONVERGED = 301, "refit did not converge within the fit tolerance"
    INVALID_CURVE_FILE = 302, "curve file is not a valid NURBS curve"
    REGEN_CHORD_TOLERANCE = 401, "regeneration failed to meet the chord tolerance"
    INVALID_REGEN_SETTINGS = 402, "invalid regeneration settings"
    OBJECTIVE_PLUGIN_ERROR = 403, "objective plugin error (registered twice, or fails to load)"
    NOT_WRITABLE_IN_DIALECT = 501, "value cannot be written in this dialect"
    CAPTURE_UNSUPPORTED = 502, "capture blocks are not supported by this dialect"
    OUTPUT_EXISTS = 503, "output already exists or is the input"
    OUTPUT_NOT_WRITTEN = 504, "output could not be written"
    UNKNOWN_DIALECT = 505, "unknown dialect"
    DIALECT_PLUGIN_ERROR = 506, "dialect plugin error"
    UNKNOWN_SETTINGS_KEY = 601, "unknown settings key"
    INVALID_SETTINGS_VALUE = 602, "invalid settings value"
    UNKNOWN_MACHINE_PROFILE = 603, "unknown machine profile"
    SETTINGS_UNREADABLE = 604, "settings file cannot be read"
    INPUT_NOT_FOUND = 605, "input file or folder not found"
    NO_PROGRAMS_FOUND = 606, "no programs found (empty folder or pattern without matches)"
    LINK_LOOP = 607, "symbolic link loop or broken link"
    INPUT_UNREADABLE = 608, "input cannot be read (permission, not a regular file)"
    OUTPUT_COLLISION = 609, "two inputs map to the same output file"
    BATCH_WORKER_FAILED = 610, "batch worker failed (process died or internal error)"
    INVALID_CAPTURE_FILE = 611, "invalid measured capture file (repost measured CSV)"
    UNKNOWN_KINEMATICS = 612, "unknown machine kinematics family"
    KINEMATICS_PLUGIN_ERROR = 613, "kinematics plugin error (registered twice, or fails to load)"
    PLOTTING_NOT_INSTALLED = 614, 'plotting library not installed (pip install "repost[plot]")'
    FORMAT_PLUGIN_ERROR = 615, "input-format plugin error (registered twice, or fails to load)"
    CORNER_MODEL_PLUGIN_ERROR = 616, "corner-model plugin error (registered twice, or fails to load)"
    VERIFY_FAILED = 701, "verification failed"
    TOLERANCE_EXCEEDED = 702, "the executed path may leave --tolerance (CL deviation + controller blending)"
    INTERNAL_ERROR = 901, "internal error (a bug in repost: please report it)"


#: Catalogue of codes -> one-line meaning (from :class:`Code`).
CODES: dict[int, str] = {int(c): c.meaning for c in Code}


@dataclass(frozen=True)
class Location:
    """Where in which file something was read.  Lines and columns are 1-based."""

    file: str = "<input>"
    line: int = 0
    col: int = 0
    source_line: str | None = None


class ReposError(Exception):
    """A user-facing error with a stable code and a source location."""

    def __init__(
        self,
        code: Code | int,
        message: str,
        *,
        file: str = "<input>",
        line: int = 0,
        col: int = 0,
        source_line: str | None = None,
        hint: str | None = None,
    ) -> None:
        try:
            self.code = Code(code)          # a Code or its number; compares equal to the int
        except ValueError:
            raise ValueError(f"unregistered error code {code}") from None
        self.message = message
        self.location = Location(file, line, col, source_line)
        self.hint = hint
        super().__init__(self.format())

    # convenience accessors
    @property
    def file(self) -> str:
        return self.location.file

    @property
    def line(self) -> int:
        return self.location.line

    @property
    def col(self) -> int:
        return self.location.col

    def located(self, *, file: str | None = None, line: int | None = None,
                col: int | None = None, source_line: str | None = None) -> "ReposError":
        """Return a copy with missing location parts filled in."""
        loc = self.location
        return ReposError(
            self.code,
            self.message,
            file=loc.file if file is None or loc.file != "<input>" else file,
            line=loc.line or (line or 0),
            col=loc.col or (col or 0),
            source_line=loc.source_line if loc.source_line is not None else source_line,
            hint=self.hint,
        )

    def format(self) -> str:
        """The error for a terminal: text from the program (file name, message, the
        line, hint) has its control characters escaped (:func:`escape_text`)."""
        loc = self.location
        col = max(loc.col, 1) if loc.line > 0 else loc.col    # columns are 1-based
        head = (f"{escape_text(loc.file)}:{loc.line}:{col}: RP{int(self.code)} error: "
                f"{escape_text(self.message)}")
        parts = [head]
        if loc.source_line is not None:
            shown = loc.source_line.rstrip("\r\n").expandtabs(1)
            if len(shown) > 200:
                shown = shown[:200] + "..."
            parts.append("    " + escape_text(shown))
            if loc.col > 0:
                lead = len(escape_text(shown[:min(loc.col - 1, 200)]))
                parts.append("    " + " " * lead + "^")
        if self.hint:
            parts.append(f"  hint: {escape_text(self.hint)}")
        return "\n".join(parts)

    def __reduce__(self):  # picklable across worker processes
        loc = self.location
        return (_rebuild, (self.code, self.message, loc.file, loc.line, loc.col,
                           loc.source_line, self.hint))


def _escape_char(c: str) -> str:
    o = ord(c)
    return f"\\x{o:02x}" if o < 0x100 else f"\\u{o:04x}"


#: C0 and C1 controls, DEL, and the Unicode bidirectional / invisible formatting marks
_UNSAFE = re.compile("[\x00-\x1f\x7f-\x9f\u200b-\u200f\u202a-\u202e\u2066-\u2069\ufeff]")


def escape_text(text: str) -> str:
    """``text`` safe to print on a terminal: control characters (ESC sequences,
    carriage returns, bells) and invisible direction marks become ``\\xNN`` /
    ``\\uNNNN``, so a crafted program cannot drive the operator's terminal."""
    return _UNSAFE.sub(lambda m: _escape_char(m.group()), text) if _UNSAFE.search(text) \
        else text


#: output names an error may carry before the output exists (the writer, stdout)
UNWRITTEN_OUTPUT = ("<output>", "<stdout>")


def about_input(err: ReposError, in_file: str, out_names=()) -> ReposError:
    """An error located in the output (``out_names``, :data:`UNWRITTEN_OUTPUT`) that
    was never written -- a block the dialect cannot take, the posted text read back --
    is about the input: located at ``in_file``, the posted line in the message and
    the posted block in the hint.  Errors about the output itself (RP503 exists,
    RP504 cannot be written) stay where they are."""
    if err.code in (Code.OUTPUT_EXISTS, Code.OUTPUT_NOT_WRITTEN) or err.file not in (*UNWRITTEN_OUTPUT, *map(str, out_names)):
        return err
    where = f"posted line {err.line}: " if err.line else ""
    hints = [err.hint] if err.hint else []
    if err.location.source_line:
        hints.append(f"the posted block: {err.location.source_line.strip()[:120]}")
    hints.append("nothing was written")
    return ReposError(err.code, where + err.message, file=in_file, hint="; ".join(hints))


def _rebuild(code, message, file, line, col, source_line, hint):
    return ReposError(code, message, file=file, line=line, col=col,
                      source_line=source_line, hint=hint)


def catalogue_markdown() -> str:
    """The text of ``docs/errors.md`` (regenerate with ``python -m postproc.errors``)."""
    groups = {1: "Parse", 2: "Model", 3: "Fit", 4: "Regeneration", 5: "Emit",
              6: "Settings", 7: "Verify", 9: "Internal"}
    out = ["# Error codes", "",
           "<!-- generated by `python -m postproc.errors > docs/errors.md`; do not edit -->", "",
           "Every error repost reports is `file:line:col: RPnnn error: message`, then the",
           "offending line with a caret under the column and, where one helps, a hint.",
           "Codes are stable: a code keeps its meaning forever; new codes are only added.",
           "The exit status is 1 for every one of them (2 is kept for command-line usage errors).", ""]
    for hundred, title in groups.items():
        rows = [(c, m) for c, m in sorted(CODES.items()) if c // 100 == hundred]
        if not rows:
            continue
        out += [f"## {hundred}xx {title}", "", "| code | meaning |", "| --- | --- |"]
        out += [f"| RP{c} | {m} |" for c, m in rows]
        out.append("")
    return "\n".join(out)


if __name__ == "__main__":  # pragma: no cover
    print(catalogue_markdown(), end="")
