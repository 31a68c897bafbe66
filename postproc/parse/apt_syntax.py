"""The APT grammar (``grammars/apt.lark``) as a statement parser, plus its fast path.

``parse(stmt)`` turns one logical statement (see :mod:`postproc.parse.apt_lex`)
into a :class:`Parsed` record: the grammar rule, the major word, the arguments
(``float`` for numbers, upper-case ``str`` for words) and the 1-based column of
each argument.  ``fast_goto(stmt)`` recognises the dominant ``GOTO/x,y,z[,i,j,k]``
shape with one regular expression and returns the *same* record the grammar
gives (proved by tests/test_apt_fastpath.py on the corpus and fuzzed input); it
returns ``None`` for anything else, which then goes through Lark.

Syntax errors raise :class:`AptSyntaxError` (column, message, hint), classified
in the style of Lark's ``match_examples`` against :data:`ERROR_EXAMPLES`.
"""

from __future__ import annotations

import re
from functools import lru_cache
from pathlib import Path

from lark import Lark, Token, Tree
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

GRAMMAR_DIR = Path(__file__).resolve().parent.parent / "grammars"


class Parsed:
    """A parsed statement: grammar rule, major word (upper case; "TOOL PATH" for
    tool_path), arguments (``float`` | upper-case ``str``) in source order, the
    1-based column of each argument and, for free text / TOOL PATH, the rest of
    the line after the optional '/'.  The fast paths compute ``cols`` lazily."""

    __slots__ = ("rule", "word", "args", "_cols", "rest", "_m")

    def __init__(self, rule: str, word: str, args: tuple, cols: tuple[int, ...] | None = (),
                 rest: str = "", match=None):
        self.rule, self.word, self.args = rule, word, args
        self._cols, self.rest, self._m = cols, rest, match

    @property
    def cols(self) -> tuple[int, ...]:
        if self._cols is None:
            m = self._m
            self._cols = tuple(m.start(i) + 1 for i in range(1, len(self.args) + 1))
        return self._cols

    def key(self) -> tuple:
        return (self.rule, self.word, self.args, self.cols, self.rest)

    def __eq__(self, other) -> bool:
        return isinstance(other, Parsed) and self.key() == other.key()

    __hash__ = None

    def __repr__(self) -> str:
        return "Parsed(%r, %r, %r, %r, %r)" % self.key()


class AptSyntaxError(Exception):
    def __init__(self, col: int, message: str, hint: str | None = None):
        super().__init__(message)
        self.col, self.message, self.hint = col, message, hint


#: label -> statements that fail in that way (Lark ``match_examples``).
ERROR_EXAMPLES: dict[str, list[str]] = {
    "GOTO/ and FROM/ take 3 numbers (x,y,z) or 6 (x,y,z,i,j,k)": [
        "GOTO/1,2,3,4", "GOTO/1,2,3,4,5", "GOTO/1,2", "GOTO/1", "FROM/1,2,3,4",
        "GOTO/1,2,3,4,5,6,7", "FROM/1,2"],
    "CIRCLE/ takes 6, 7 or 11 numbers": [
        "CIRCLE/1,2,3,0,0,1,5,6", "CIRCLE/1,2,3,0,0", "CIRCLE/1,2,3",
        "CIRCLE/1,2,3,0,0,1,5,6,7,8,9,10"],
    "a number is missing": ["GOTO/1,,3", "GOTO/,1,2", "GOTO/", "FEDRAT/", "MSYS/1,2",
                            "KNOT/", "CNTRL/1,2", "GODLTA/", "GODLTA/1,2"],
    "malformed number": ["GOTO/1.2.3,4,5", "GOTO/1..2,3,4", "GOTO/--1,2,3", "GOTO/1e,2,3",
                         "GOTO/1,2,3.4.5", "GOTO/NAN,1,2", "GOTO/INF,1,2"],
    "FEDRAT/ needs a feed and optionally MMPM, IPM, MMPR or IPR": [
        "FEDRAT/MMPM", "FEDRAT/10,RPM", "FEDRAT/10,MMPM,5", "FEDRAT/MMPM,MMPM"],
    "missing '/' after the major word": ["GOTO 1,2,3", "FEDRAT 100", "CIRCLE 1,2,3,0,0,1",
                                         "SPINDL 1000"],
}

_HINTS: dict[str, str] = {
    "GOTO/ and FROM/ take 3 numbers (x,y,z) or 6 (x,y,z,i,j,k)":
        "a tool vector needs all of i,j,k; omit it to keep the previous one",
    "CIRCLE/ takes 6, 7 or 11 numbers":
        "CIRCLE/xc,yc,zc,i,j,k[,r] or NX's CIRCLE/xc,yc,zc,i,j,k,r,tol,thick,dia,corner",
    "malformed number": "numbers look like 12, -0.5, 25., .395 or 1.5E-3",
    "missing '/' after the major word": "APT statements are WORD/arg,arg,...",
}


@lru_cache(maxsize=1)
def parser() -> Lark:
    """The compiled LALR parser of ``apt.lark`` (built once per process)."""
    text = (GRAMMAR_DIR / "apt.lark").read_text(encoding="utf-8")
    return Lark(text, parser="lalr", lexer="contextual", import_paths=[str(GRAMMAR_DIR)],
                maybe_placeholders=False)


_RULE_WORD = {"goto": "GOTO", "from_": "FROM", "godlta": "GODLTA", "circle": "CIRCLE",
              "fedrat": "FEDRAT", "rapid": "RAPID", "multax": "MULTAX", "nurbs": "NURBS",
              "knot": "KNOT", "cntrl": "CNTRL", "msys": "MSYS", "tool_path": "TOOL PATH",
              "end_of_path": "END-OF-PATH"}


def _tree_to_parsed(tree: Tree) -> Parsed:
    st = tree.children[0]
    rule = str(st.data)
    args: list = []
    cols: list[int] = []
    word = _RULE_WORD.get(rule, "")
    rest = ""
    for ch in st.children:
        if isinstance(ch, Tree):
            tok = ch.children[0]
            if ch.data == "num":
                args.append(float(tok))
            else:
                args.append(str(tok).upper())
            cols.append(tok.column)
        elif isinstance(ch, Token):
            t = ch.type
            if t in ("WORD", "FREE_WORD") and not word:
                word = str(ch).upper()
            elif t == "REST":
                rest = str(ch)
            elif t in ("FEED_UNIT", "ONOFF", "UNIT_NAME"):
                args.append(str(ch).upper())
                cols.append(ch.column)
            elif rule == "units" and not word:
                word = str(ch).upper()
    if rule == "free_text":
        r = rest.lstrip(" \t\f")
        rest = r[1:] if r.startswith("/") else rest
    if rule == "units" and not word:
        word = "UNITS"
    return Parsed("from" if rule == "from_" else rule, word, tuple(args), tuple(cols), rest)


def parse(stmt: str) -> Parsed:
    """Parse one logical statement with the grammar; raises :class:`AptSyntaxError`."""
    try:
        tree = parser().parse(stmt)
    except UnexpectedInput as exc:
        raise _syntax_error(exc, stmt) from None
    return _tree_to_parsed(tree)


def _syntax_error(exc: UnexpectedInput, stmt: str) -> AptSyntaxError:
    col = exc.column if isinstance(exc.column, int) and exc.column > 0 else len(stmt) + 1
    label = None
    try:
        label = exc.match_examples(parser().parse, ERROR_EXAMPLES, use_accepts=True)
    except Exception:  # pragma: no cover - classification must never mask the error
        label = None
    if label is None:
        if isinstance(exc, UnexpectedCharacters):
            ch = stmt[col - 1] if 0 < col <= len(stmt) else ""
            label = f"unexpected character {ch!r}"
        elif isinstance(exc, UnexpectedEOF) or (isinstance(exc, UnexpectedToken)
                                                 and exc.token.type == "$END"):
            label = "statement ends too early"
        else:
            tok = getattr(exc, "token", "")
            label = f"unexpected {str(tok)!r}"
    return AptSyntaxError(col, f"malformed APT statement: {label}", _HINTS.get(label))


# ---- fast path --------------------------------------------------------------
_WS = r"[ \t\f]*"
_NUM = r"([+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?)"
GOTO_RE = re.compile(
    rf"{_WS}GOTO{_WS}/{_WS}{_NUM}{_WS},{_WS}{_NUM}{_WS},{_WS}{_NUM}"
    rf"(?:{_WS},{_WS}{_NUM}{_WS},{_WS}{_NUM}{_WS},{_WS}{_NUM})?{_WS}\Z", re.I)


def fast_goto(stmt: str) -> Parsed | None:
    """The grammar's ``goto`` record for a plain ``GOTO/`` statement, else ``None``."""
    m = GOTO_RE.match(stmt)
    if m is None:
        return None
    if m.lastindex == 6:
        a, b, c, i, j, k = m.groups()
        return Parsed("goto", "GOTO", (float(a), float(b), float(c), float(i), float(j), float(k)),
                      None, "", m)
    return Parsed("goto", "GOTO", (float(m.group(1)), float(m.group(2)), float(m.group(3))),
                  None, "", m)


_MAJOR_RE = re.compile(r"[ \t\f]*([A-Za-z][A-Za-z0-9_]*)")


def major_word(stmt: str) -> str:
    """The leading word of a statement (upper case), "" if it has none."""
    m = _MAJOR_RE.match(stmt)
    return m.group(1).upper() if m else ""


# Plain post statements (WORD/arg,arg,... with numbers and words only) and bare
# words: the grammar's `post` / `bare` / `rapid` records without Lark.  Major
# words with their own grammar rule (keywords, free text) are left to Lark.
_KEYWORDS = frozenset({"GOTO", "FROM", "GODLTA", "CIRCLE", "FEDRAT", "RAPID", "MULTAX", "NURBS",
                       "KNOT", "CNTRL", "MSYS", "UNITS", "UNIT", "PARTNO", "PPRINT", "INSERT",
                       "TPRINT"})
_ARG = r"(?:[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?|[A-Za-z0-9_]+)"
_POST_RE = re.compile(
    rf"{_WS}([A-Za-z][A-Za-z0-9_]*){_WS}(?:(/){_WS}(?:{_ARG}(?:{_WS},{_WS}{_ARG})*{_WS})?)?\Z")
_TOKEN_RE = re.compile(r"[^ \t\f,]+")
_NUM_FULL = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?\Z")
_WORD_FULL = re.compile(
    r"(?:[A-Za-z]|[0-9]+(?![eE][+-]?[0-9]+(?![A-Za-z0-9_]))[A-Za-z_])[A-Za-z0-9_]*\Z")


def fast_post(stmt: str) -> Parsed | None:
    """The grammar's record for a plain post statement, bare word or RAPID, else None."""
    m = _POST_RE.match(stmt)
    if m is None:
        return None
    word = m.group(1).upper()
    slash = m.group(2)
    if word in _KEYWORDS:
        if word == "RAPID" and m.end(2 if slash else 1) == len(stmt.rstrip(" \t\f")):
            return Parsed("rapid", "RAPID", (), ())
        return None
    if not slash:
        return Parsed("bare", word, (), ())
    args: list = []
    cols: list[int] = []
    start = m.end(2)
    for t in _TOKEN_RE.finditer(stmt, start):
        s = t.group()
        if _NUM_FULL.match(s):
            args.append(float(s))
        elif _WORD_FULL.match(s):
            args.append(s.upper())
        else:
            return None
        cols.append(t.start() + 1)
    return Parsed("post", word, tuple(args), tuple(cols))


# Keyword statements whose arguments are all numbers (CIRCLE, CNTRL, KNOT, MSYS,
# FROM, GODLTA) and FEDRAT/: the grammar's record when the count fits the rule.
_COUNTS = {"GOTO": (3, 6), "FROM": (3, 6), "GODLTA": (1, 3), "CIRCLE": (6, 7, 11),
           "CNTRL": (3,), "MSYS": (9,)}
_RULES = {"GOTO": "goto", "FROM": "from", "GODLTA": "godlta", "CIRCLE": "circle",
          "CNTRL": "cntrl", "MSYS": "msys", "KNOT": "knot"}
_NUMSTMT_RE = re.compile(
    rf"{_WS}([A-Za-z]+){_WS}/{_WS}({_NUM[1:-1]}(?:{_WS},{_WS}{_NUM[1:-1]})*){_WS}\Z")
_NUMTOK_RE = re.compile(r"[^ \t\f,]+")
_FEDRAT_RE = re.compile(
    rf"{_WS}FEDRAT{_WS}/{_WS}(?:{_NUM}(?:{_WS},{_WS}(MMPM|IPM|MMPR|IPR))?"
    rf"|(MMPM|IPM|MMPR|IPR){_WS},{_WS}{_NUM}){_WS}\Z",
    re.I)


def fast_keyword(stmt: str) -> Parsed | None:
    """The grammar's record for an all-number keyword statement or FEDRAT/, else None."""
    m = _NUMSTMT_RE.match(stmt)
    if m is not None:
        word = m.group(1).upper()
        rule = _RULES.get(word)
        if rule is None:
            return None if word != "FEDRAT" else _fedrat(stmt)
        toks = list(_NUMTOK_RE.finditer(stmt, m.start(2), m.end(2)))
        counts = _COUNTS.get(word)
        if counts is not None and len(toks) not in counts:
            return None
        return Parsed(rule, "FROM" if rule == "from" else word,
                      tuple(float(t.group()) for t in toks), tuple(t.start() + 1 for t in toks))
    return _fedrat(stmt)


def _fedrat(stmt: str) -> Parsed | None:
    m = _FEDRAT_RE.match(stmt)
    if m is None:
        return None
    if m.group(1) is not None:
        if m.group(2) is None:
            return Parsed("fedrat", "FEDRAT", (float(m.group(1)),), (m.start(1) + 1,))
        return Parsed("fedrat", "FEDRAT", (float(m.group(1)), m.group(2).upper()),
                      (m.start(1) + 1, m.start(2) + 1))
    return Parsed("fedrat", "FEDRAT", (m.group(3).upper(), float(m.group(4))),
                  (m.start(3) + 1, m.start(4) + 1))
