"""Parameters and expressions of LinuxCNC / Fanuc macro B programs.

Evaluates the expression trees that ``grammars/gcode.lark`` produces
(``X[#<xscale>*-56.12]``, ``SIN[30]``, ``ATAN[1]/[2]``) with LinuxCNC's
semantics (LinuxCNC ``interp_read.cc`` / ``interp_execute.cc``):

* operators by precedence, lowest first: ``AND OR XOR`` < ``EQ NE GT GE LT LE``
  < ``+ -`` < ``* / MOD`` < ``**``; equal precedence is left-associative;
  comparisons and logic give 1.0 / 0.0; ``EQ``/``NE`` compare with a tolerance
  of 1e-4; ``a MOD b`` is ``fmod`` made non-negative;
* functions take and give degrees (``SIN COS TAN ASIN ACOS ATAN``); ``FIX`` is
  floor, ``FUP`` ceiling, ``ROUND`` rounds half away from zero; ``EXISTS``
  tests a named parameter;
* numbered parameters read 0 until set; a *system* parameter (#5000 and up)
  the program did not set, or an undefined named parameter, is an error, since
  repost does not know the controller's state;
* assignments on a line take effect after the line (the reader collects them
  and calls :meth:`Params.commit`).

Cost is bounded: nesting depth (``ReadSettings.max_expression_depth``, RP108),
magnitude (``max_abs_mm`` scaled, RP105).  Nothing is ever ``eval``-ed.
"""

from __future__ import annotations

import math
from typing import Callable

from lark import Token

#: LinuxCNC's TOLERANCE_EQUAL for EQ / NE.
EQ_TOLERANCE = 1e-4
#: first LinuxCNC system parameter (offsets, tool data, ...)
SYSTEM_PARAM_START = 5000
MAX_PARAM_INDEX = 99999
#: named parameters a program may define (bounds memory for crafted input)
MAX_NAMED = 100000
#: largest magnitude an intermediate value may reach
MAX_MAGNITUDE = 1.0e12


class ExprError(Exception):
    """Expression failure; ``code`` is an RP code, ``col`` 1-based or 0."""

    def __init__(self, code: int, message: str, col: int = 0, hint: str | None = None):
        super().__init__(message)
        self.code, self.message, self.col, self.hint = code, message, col, hint


def normalize_name(raw: str) -> str:
    """LinuxCNC named parameter key: ``<X Scale>`` -> ``xscale``."""
    return "".join(raw.strip("<>").split()).lower()


class Params:
    """Numbered and named parameters with after-the-line assignment."""

    __slots__ = ("numbered", "named", "pending")

    def __init__(self) -> None:
        self.numbered: dict[int, float] = {}
        self.named: dict[str, float] = {}
        self.pending: list[tuple[int | str, float]] = []

    def get_num(self, idx: float, col: int = 0) -> float:
        i = _index(idx, col)
        if i in self.numbered:
            return self.numbered[i]
        if i >= SYSTEM_PARAM_START:
            raise ExprError(111, f"system parameter #{i} is not known to repost", col,
                            hint="set it in the program before reading it")
        return 0.0

    def get_named(self, name: str, col: int = 0) -> float:
        try:
            return self.named[name]
        except KeyError:
            raise ExprError(111, f"named parameter #<{name}> is not defined", col) from None

    def assign(self, key: int | str, value: float) -> None:
        self.pending.append((key, value))

    def commit(self) -> None:
        for key, value in self.pending:
            if isinstance(key, int):
                self.numbered[key] = value
            else:
                if key not in self.named and len(self.named) >= MAX_NAMED:
                    self.pending.clear()
                    raise ExprError(107, f"more than {MAX_NAMED} named parameters")
                self.named[key] = value
        self.pending.clear()


def _index(idx: float, col: int) -> int:
    if not math.isfinite(idx) or not 1 <= idx <= MAX_PARAM_INDEX + 1:   # '#999...9' is inf
        raise ExprError(107, f"parameter number {idx:g} is not an integer in 1..{MAX_PARAM_INDEX}",
                        col)
    i = int(round(idx))
    if abs(idx - i) > 1e-6 or not 1 <= i <= MAX_PARAM_INDEX:
        raise ExprError(107, f"parameter number {idx:g} is not an integer in 1..{MAX_PARAM_INDEX}",
                        col)
    return i


def _check(v: float, col: int) -> float:
    if math.isnan(v) or math.isinf(v) or abs(v) > MAX_MAGNITUDE:
        raise ExprError(105, f"expression value {v!r} is NaN, infinite or absurdly large", col)
    return v


def _deg(f: Callable[[float], float]) -> Callable[[float], float]:
    return lambda x: f(math.radians(x))


def _round(x: float) -> float:
    return float(math.floor(x + 0.5)) if x >= 0 else -float(math.floor(-x + 0.5))


def _domain(name: str, ok: Callable[[float], bool], f: Callable[[float], float]):
    def g(x: float) -> float:
        if not ok(x):
            raise ValueError(f"{name}[{x:g}] is outside the domain of {name}")
        return f(x)
    return g


_FUNCS: dict[str, Callable[[float], float]] = {
    "ABS": abs,
    "ACOS": _domain("ACOS", lambda x: -1 <= x <= 1, lambda x: math.degrees(math.acos(x))),
    "ASIN": _domain("ASIN", lambda x: -1 <= x <= 1, lambda x: math.degrees(math.asin(x))),
    "COS": _deg(math.cos),
    "SIN": _deg(math.sin),
    "TAN": _deg(math.tan),
    "EXP": lambda x: math.exp(x) if x < 700 else math.inf,
    "FIX": lambda x: float(math.floor(x)),
    "FUP": lambda x: float(math.ceil(x)),
    "ROUND": _round,
    "LN": _domain("LN", lambda x: x > 0, math.log),
    "SQRT": _domain("SQRT", lambda x: x >= 0, math.sqrt),
}


def _binop(op: str, a: float, b: float) -> float:
    if op == "+":
        return a + b
    if op == "-":
        return a - b
    if op == "*":
        return a * b
    if op == "/":
        if b == 0:
            raise ValueError("division by zero")
        return a / b
    if op == "MOD":
        if b == 0:
            raise ValueError("MOD by zero")
        r = math.fmod(a, b)
        return r + abs(b) if r < 0 else r
    if op == "**":
        if a < 0 and b != int(b):
            raise ValueError("negative number raised to a non-integer power")
        if a == 0 and b < 0:
            raise ValueError("zero raised to a negative power")
        try:
            return float(a ** b)
        except OverflowError:
            return math.inf
    if op == "EQ":
        return 1.0 if abs(a - b) < EQ_TOLERANCE else 0.0
    if op == "NE":
        return 0.0 if abs(a - b) < EQ_TOLERANCE else 1.0
    if op == "GT":
        return 1.0 if a > b else 0.0
    if op == "GE":
        return 1.0 if a >= b else 0.0
    if op == "LT":
        return 1.0 if a < b else 0.0
    if op == "LE":
        return 1.0 if a <= b else 0.0
    if op == "AND":
        return 1.0 if (a != 0 and b != 0) else 0.0
    if op == "OR":
        return 1.0 if (a != 0 or b != 0) else 0.0
    if op == "XOR":
        return 1.0 if ((a != 0) != (b != 0)) else 0.0
    raise ValueError(f"unknown operator {op}")  # pragma: no cover - grammar prevents it


def _col(node) -> int:
    if isinstance(node, Token):
        return node.column or 0
    for child in getattr(node, "children", ()):
        c = _col(child)
        if c:
            return c
    return 0


def evaluate(node, params: Params, max_depth: int, depth: int = 0) -> float:
    """Value of a value/expression subtree of ``gcode.lark``."""
    if depth > max_depth:
        raise ExprError(108, f"expression nested deeper than {max_depth} levels", _col(node),
                        hint="raise ReadSettings.max_expression_depth if this is intended")
    if isinstance(node, Token):  # pragma: no cover - numbers arrive as trees
        return _check(float(node), node.column or 0)
    data = node.data
    ch = node.children
    d = depth + 1
    if data == "number":
        return _check(float(ch[0]), ch[0].column or 0)
    if data == "bracket":
        return evaluate(ch[0], params, max_depth, d)
    if data == "neg":
        v = evaluate(ch[1], params, max_depth, d)
        return -v if ch[0] == "-" else v
    if data == "binop":
        # walk the left spine iteratively: long operator chains cost no stack depth
        spine = []
        while getattr(node, "data", None) == "binop":
            spine.append((node.children[1], node.children[2]))
            node = node.children[0]
        value = evaluate(node, params, max_depth, depth)
        for op_tok, right in reversed(spine):
            b = evaluate(right, params, max_depth, depth)
            try:
                value = _check(_binop(str(op_tok).upper(), value, b), op_tok.column or 0)
            except ValueError as exc:
                raise ExprError(107, str(exc), op_tok.column or 0) from None
        return value
    if data == "num_param":
        return params.get_num(float(ch[0]), ch[0].column or 0)
    if data == "named_param":
        return params.get_named(normalize_name(str(ch[0])), ch[0].column or 0)
    if data == "ind_param":
        return params.get_num(evaluate(ch[0], params, max_depth, d), _col(node))
    if data == "func_call":
        name = str(ch[0]).upper()
        if name == "EXISTS":
            inner = ch[1].children[0]
            if getattr(inner, "data", None) != "named_param":
                raise ExprError(107, "EXISTS needs a named parameter, e.g. EXISTS[#<name>]",
                                ch[0].column or 0)
            return 1.0 if normalize_name(str(inner.children[0])) in params.named else 0.0
        x = evaluate(ch[1], params, max_depth, d)
        try:
            return _check(_FUNCS[name](x), ch[0].column or 0)
        except ValueError as exc:
            raise ExprError(107, str(exc), ch[0].column or 0) from None
    if data == "atan2":
        y = evaluate(ch[1], params, max_depth, d)
        x = evaluate(ch[2], params, max_depth, d)
        return _check(math.degrees(math.atan2(y, x)), ch[0].column or 0)
    raise ExprError(107, f"unsupported expression element {data}", _col(node))  # pragma: no cover


def param_key(node, params: Params, max_depth: int) -> int | str:
    """The key an assignment's left-hand side names (index or normalized name)."""
    if node.data == "named_param":
        return normalize_name(str(node.children[0]))
    if node.data == "num_param":
        return _index(float(node.children[0]), node.children[0].column or 0)
    return _index(evaluate(node.children[0], params, max_depth, 1), _col(node))
