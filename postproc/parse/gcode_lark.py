"""The G-code grammar (``grammars/gcode.lark``) as a line parser.

``parse_line`` turns one source line into *segments*, the representation the
modal interpreter (``gcode_modal``) consumes and the fast path
(``gcode_lexer``) must reproduce exactly:

* ``(L, value, raw)``  a word; ``L`` upper-case letter, ``value`` float,
  ``raw`` the value as written (``"-1.5"``, ``"[#<s>*2]"``);
* ``("(", text)`` / ``(";", text)``  a comment (text without delimiters);
* ``("=", key, value, raw)``  a parameter assignment (``key`` int or name);
* ``(":", number, raw)``  an ISO ``:1234`` program number;
* ``("%", raw)``  a ``%`` delimiter line;  ``("!", raw)`` control flow;
* ``("/",)``  block delete (always first).

Syntax errors become located :class:`~postproc.errors.ReposError` s, classified
in the style of Lark's ``match_examples`` (RP101-RP108).
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from lark import Lark, Token, Tree
from lark.exceptions import UnexpectedInput

from ..errors import Code, ReposError
from .expr import ExprError, Params, evaluate, param_key

GRAMMAR_DIR = Path(__file__).resolve().parent.parent / "grammars"

#: error code -> example lines that fail in that way (Lark match_examples)
ERROR_EXAMPLES: dict[int, list[str]] = {
    102: ["X", "G1 X", "G1 XY1", "N10 G", "G1 X-", "X+", "G1 X(c)", "X;c", "X=", "X]"],
    104: ["X1.2.3", "X1..2", "X--1", "X+-1", "G1.2.3", "X.", "X+."],
    107: ["X[1+]", "X[1", "X[]", "X[1+2", "#1=", "X[1 2]", "X#", "X[SIN 3]",
          "X[1+*2]", "#<a", "X[ATAN[1]]"],
    101: ["$", "G1 X1 &", "@", "=", "G1 = 2", "X1 ="],
}

_HINTS: dict[int, str] = {
    102: "every word is a letter followed by a number, e.g. X12.5",
    103: "close the comment with ')' on the same line (comments do not nest)",
    104: "numbers look like 12, -0.5, 25. or .395 (no exponent, one decimal point)",
    107: "expressions are written in brackets, e.g. X[#1*2]; '#1=5+3' needs #1=[5+3]",
}


@lru_cache(maxsize=1)
def parser() -> Lark:
    """The compiled LALR parser of ``gcode.lark`` (built once per process)."""
    text = (GRAMMAR_DIR / "gcode.lark").read_text(encoding="utf-8")
    return Lark(text, parser="lalr", lexer="contextual", propagate_positions=False,
                import_paths=[str(GRAMMAR_DIR)], maybe_placeholders=False)


def _classify(exc: UnexpectedInput, line: str) -> int:
    col = exc.column if isinstance(exc.column, int) and exc.column > 0 else len(line) + 1
    ch = line[col - 1] if 0 < col <= len(line) else ""
    if ch == "(":
        return 103
    if ch == ")":
        return 103
    if ch in "[]":
        return 107
    if ch in "+-*/" and "#" in line and line[:col - 1].rstrip()[-1:] not in ("", "/"):
        return 107   # an operator outside brackets: "#1=5+3"
    try:
        code = exc.match_examples(parser().parse, ERROR_EXAMPLES, use_accepts=True)
    except Exception:  # pragma: no cover - match_examples is best effort
        code = None
    if code is not None:
        return int(code)
    if "[" in line or "#" in line:
        return 107
    return 101


def _message(code: int, exc: UnexpectedInput, line: str) -> str:
    col = exc.column if isinstance(exc.column, int) and exc.column > 0 else len(line) + 1
    near = line[col - 1:col + 9] if col <= len(line) else "end of line"
    if code == 103:
        if ")" in line[col:] :
            return "'(' inside a comment (comments do not nest)"
        return "unterminated comment: '(' without ')'"
    if code == 102:
        prev = line[:col - 1].rstrip()
        letter = prev[-1:] if prev[-1:].isalpha() else "word"
        return f"word {letter!r} without a number (found {near!r})"
    if code == 104:
        return f"malformed number near {near!r}"
    if code == 107:
        return f"expression error near {near!r}"
    if near == "end of line":
        return "unexpected end of line"
    return f"unexpected character {near[:1]!r}"


def parse_tree(text: str, *, file: str, line: int) -> Tree:
    """Lark tree of one line, or a located ReposError."""
    try:
        return parser().parse(text)
    except UnexpectedInput as exc:
        code = _classify(exc, text)
        col = exc.column if isinstance(exc.column, int) and exc.column > 0 else len(text) + 1
        if code == 102:   # point at the letter that lacks its number
            k = col - 2
            while k >= 0 and text[k] in " \t\f":
                k -= 1
            if k >= 0 and text[k].isalpha():
                col = k + 1
        raise ReposError(code, _message(code, exc, text), file=file, line=line, col=col,
                         source_line=text, hint=_HINTS.get(code)) from None


def bracket_depth(text: str) -> int:
    """Deepest ``[`` nesting outside comments (checked before parsing, RP108)."""
    depth = best = 0
    in_comment = False
    for ch in text:
        if in_comment:
            if ch == ")":
                in_comment = False
        elif ch == "(":
            in_comment = True
        elif ch == ";":
            break
        elif ch == "[":
            depth += 1
            best = max(best, depth)
        elif ch == "]":
            depth -= 1
    return best


def _edge_token(node, last: bool) -> Token:
    """First (or last) token of a subtree, found without recursion."""
    while not isinstance(node, Token):
        node = node.children[-1 if last else 0]
    return node


def _span(node, text: str) -> tuple[int, int]:
    """Character span of a subtree.  Trees carry no positions (parsing is twice as
    fast without them), so the span is taken from its first and last token and
    widened over the filtered ``#`` / ``[`` before and the ``]`` after it."""
    first, lastt = _edge_token(node, False), _edge_token(node, True)
    start, end = first.start_pos, lastt.end_pos
    while start > 0 and text[start - 1] in "#[ \t\f":
        start -= 1
    while start < first.start_pos and text[start] in " \t\f":
        start += 1
    depth = text.count("[", start, end) - text.count("]", start, end)
    while depth > 0 and end < len(text):
        if text[end] == "]":
            depth -= 1
        elif text[end] not in " \t\f":
            break
        end += 1
    return start, end


def _raw(node, text: str) -> str:
    if isinstance(node, Token):
        return str(node)
    if node.data == "number":
        return str(node.children[0])
    a, b = _span(node, text)
    return text[a:b]


def parse_line(text: str, params: Params, *, file: str, line: int, max_depth: int = 32) -> list:
    """Segments of one line through the Lark grammar (see module docstring).

    Expressions are evaluated with ``params`` as they are *before* the line;
    assignments are returned as segments (the interpreter applies them after).
    """
    if bracket_depth(text) > max_depth:
        raise ReposError(Code.EXPRESSION_TOO_DEEP,
                         f"expression brackets nested deeper than {max_depth}", file=file,
                         line=line, col=text.find("[") + 1, source_line=text,
                         hint="raise ReadSettings.max_expression_depth if this is intended")
    tree = parse_tree(text, file=file, line=line)
    segs: list = []
    try:
        if tree.data == "percent":
            return [("%", text.strip())]
        for node in tree.children:
            if isinstance(node, Token):       # BLOCK_DELETE
                segs.append(("/",))
                continue
            kind = node.data
            if kind == "word":
                letter, val = node.children
                value = evaluate(val, params, max_depth)
                segs.append((str(letter).upper(), value, _raw(val, text)))
            elif kind == "comment":
                segs.append(("(", str(node.children[0])[1:-1]))
            elif kind == "semi_comment":
                segs.append((";", str(node.children[0])[1:]))
            elif kind == "assign":
                lhs, val = node.children
                key = param_key(lhs, params, max_depth)
                value = evaluate(val, params, max_depth)
                segs.append(("=", key, value, _raw(node, text)))
            elif kind == "colon_program":
                tok = node.children[0]
                segs.append((":", int(str(tok)[1:]), str(tok)))
            elif kind == "control":
                segs.append(("!", str(node.children[0]).strip()))
            else:  # pragma: no cover - grammar and this loop move together
                raise ExprError(101, f"unexpected element {kind}")
    except ExprError as exc:
        raise ReposError(exc.code, exc.message, file=file, line=line, col=exc.col,
                         source_line=text, hint=exc.hint) from None
    return segs


def segment_columns(text: str) -> list[int]:
    """1-based column of each segment of a valid line (for error locations)."""
    try:
        tree = parser().parse(text)
    except UnexpectedInput:
        return []
    if tree.data == "percent":
        return [1]
    cols = []
    for node in tree.children:
        if isinstance(node, Token):
            cols.append(node.column)
        else:
            cols.append(_span(node, text)[0] + 1)
    return cols


def evaluate_text(text: str, params: Params | None = None, *, max_depth: int = 32) -> float:
    """Evaluate one value as written after a word letter (``[1+2]``, ``#<a>``, ``3.5``).

    Parses with the G-code grammar (``X`` + text) -- a convenience for tests and tools.
    """
    tree = parse_tree("X" + text, file="<expr>", line=1)
    word = tree.children[0]
    return evaluate(word.children[1], params or Params(), max_depth)
