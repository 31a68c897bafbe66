"""The settings schema: each setting declared once, next to the value that carries it.

A setting is declared where its value lives: as the default of a frozen-dataclass
field (:func:`setting`: ``RegenSettings``, ``EmitSettings``, ``MachineProfile`` ...)
or, in a class of plain attributes such as ``Dialect``, as the class attribute
itself (:func:`attribute`).  The declaration holds the type (the annotation), the
default, a one-line doc, the range or choices, and optionally the command-line
flag and its TOML key.  Everything else is derived from it:

* the argparse options of a command (:mod:`postproc.settings_cli`);
* ``repost.toml`` / ``[tool.repost]`` validation and ``repost config``
  (:mod:`postproc.config`, through the options);
* the ``[machine]`` table and machine-profile files (``postproc.sim.profile``);
* dialect settings files (``postproc.dialects.config``).

:func:`check` converts and checks one TOML value, :func:`parse_text` one
command-line word; both raise ``ValueError`` with the reason (the callers add the
location and the RP6xx code).  Stdlib only, so it costs nothing at start-up.
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from dataclasses import dataclass
from functools import cache
from typing import Any, Callable

#: key of a dataclass field's metadata holding its :class:`Setting`
SCHEMA = "repost.setting"


@dataclass(frozen=True)
class Setting:
    """One declared setting.  ``name`` and ``type`` come from the field or attribute."""

    default: Any = None
    doc: str = ""
    flag: str | None = None          # long command-line option, e.g. "--tolerance"
    short: str | None = None         # short option, e.g. "-o"
    dest: str | None = None          # argparse dest (default: the flag's name)
    choices: tuple | Callable[[], tuple] | None = None   # a callable: asked when used
    ge: float | None = None          # range: value >= ge, > gt, <= le, < lt
    gt: float | None = None
    le: float | None = None
    lt: float | None = None
    metavar: str | None = None
    negate: bool = False             # the flag stores False ("--no-fast-path")
    why: str | None = None           # the message of a range error, when plainer
    nonempty: bool = False           # strings: not blank (stripped)
    validator: Callable[[Any], Any] | None = None   # after type and range: value -> value
    name: str = ""
    type: Any = None

    # -- derived --------------------------------------------------------------------------
    @property
    def option_dest(self) -> str:
        """The argparse ``dest`` of the flag."""
        if self.dest:
            return self.dest
        if self.negate:                  # "--no-verify" stores False into verify
            return self.name
        return self.flag[2:].replace("-", "_") if self.flag else self.name

    @property
    def key(self) -> str:
        """The TOML key of the command option (the flag without ``--``)."""
        return self.flag[2:] if self.flag else self.name.replace("_", "-")

    def allowed(self) -> tuple | None:
        """The choices (a callable's answer: a registry asked only when needed)."""
        return tuple(self.choices()) if callable(self.choices) else self.choices

    def range_text(self) -> str:
        parts = [f">= {self.ge:g}" if self.ge is not None else "",
                 f"> {self.gt:g}" if self.gt is not None else "",
                 f"<= {self.le:g}" if self.le is not None else "",
                 f"< {self.lt:g}" if self.lt is not None else ""]
        return " and ".join(p for p in parts if p)

    def help(self) -> str:
        """The option's help: the doc and the default (``%`` escaped for argparse)."""
        text = self.doc
        shown = self.default
        if shown is not None and not isinstance(shown, bool) and shown != () \
                and "default" not in text:
            text += f" (default {shown if shown != '' else repr(shown)})"
        return text.replace("%", "%%")


def setting(default: Any = None, doc: str = "", **kw: Any) -> Any:
    """A dataclass field declaring a setting (``x: float = setting(0.5, "why", gt=0)``)."""
    return dataclasses.field(default=default, metadata={SCHEMA: Setting(default, doc, **kw)})


def attribute(default: Any = None, doc: str = "", **kw: Any) -> Any:
    """A class attribute declaring a setting of a plain class (``Dialect``): the class
    calls :func:`collect` after its body (and its subclasses', ``__init_subclass__``),
    which leaves ``default`` as the plain attribute; a subclass overrides it with a
    plain value."""
    return Setting(default, doc, **kw)


def collect(cls: type) -> dict[str, Setting]:
    """Record the :func:`attribute` declarations of ``cls`` (its own and inherited) in
    ``cls.__settings__`` and replace its own by their defaults, so reading a setting is a
    plain class-attribute look-up (the writer reads them per block)."""
    try:
        hints = typing.get_type_hints(cls)
    except (NameError, TypeError):       # a plugin's annotation that does not resolve
        hints = {}
    table = dict(getattr(cls, "__settings__", {}))
    for name, s in list(vars(cls).items()):
        if isinstance(s, Setting):
            table[name] = dataclasses.replace(s, name=name,
                                              type=hints.get(name, type(s.default)))
            setattr(cls, name, s.default)
    cls.__settings__ = table
    return table


@cache
def declared(cls: type) -> dict[str, Setting]:
    """``{name: Setting}`` of every setting ``cls`` declares (with name and type filled in),
    in declaration order; a dataclass's fields without a declaration are left out."""
    if not dataclasses.is_dataclass(cls):
        return dict(getattr(cls, "__settings__", None) or collect(cls))
    hints = typing.get_type_hints(cls)
    out: dict[str, Setting] = {}
    for f in dataclasses.fields(cls):
        s = f.metadata.get(SCHEMA)
        if s is not None:
            out[f.name] = dataclasses.replace(s, name=f.name, type=hints[f.name],
                                              default=f.default)
    return out


# -- checking values -------------------------------------------------------------------

def show(v: Any) -> str:
    """A value as TOML would spell it (for messages and ``repost config``)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):            # a TOML basic string: control characters escaped
        import json

        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(show(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {show(x)}" for k, x in v.items()) + "}"
    if v is None:
        return "(none)"
    return str(v)


def optional_type(tp: Any) -> tuple[bool, Any]:
    """``(allows None, the other type)`` of ``X | None``."""
    if typing.get_origin(tp) in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if len(args) < len(typing.get_args(tp)):
            return True, args[0] if len(args) == 1 else typing.Union[tuple(args)]
    return False, tp


class SettingError(ValueError):
    """A value or key of a settings table that its declaration refuses; ``key`` is the
    path below the table, ``unknown``: no such setting (RP601, else RP602)."""

    def __init__(self, key: tuple[str, ...], message: str, *, unknown: bool = False,
                 hint: str | None = None) -> None:
        super().__init__(message)
        self.key, self.unknown, self.hint = key, unknown, hint


def check_table(cls: type, table: Any, *, text: bool = False) -> dict[str, Any]:
    """``{name: value}`` of a TOML table checked against ``cls``'s declared settings
    (:class:`SettingError` naming the key); a nested table becomes its dataclass."""
    if not isinstance(table, dict):
        raise SettingError((), f"expected a table, got {show(table)}")
    known = declared(cls)
    out: dict[str, Any] = {}
    for key, value in table.items():
        s = known.get(key)
        if s is None:
            import difflib

            near = difflib.get_close_matches(key, list(known), n=3)
            raise SettingError((key,), f"unknown setting {key!r}", unknown=True,
                               hint=("did you mean " + " or ".join(near) + "?") if near else
                               "known keys: " + ", ".join(known))
        try:
            out[key] = check(s, value, text=text)
        except SettingError as exc:
            raise SettingError((key, *exc.key), str(exc), unknown=exc.unknown,
                               hint=exc.hint) from None
        except ValueError as exc:
            raise SettingError((key,), str(exc)) from None
    return out


def check(s: Setting, value: Any, *, text: bool = False) -> Any:
    """``value`` (a TOML value) converted to ``s``'s type and checked against its range
    and choices; ``ValueError`` says why not.  ``text``: strings may spell numbers and
    booleans (values of ``--machine-set`` that are not TOML)."""
    optional, tp = optional_type(s.type)
    if optional and (value is None or value == "none"):
        return None
    v = _typed(tp, value, text)
    allowed = s.allowed()
    if allowed is not None and v not in allowed:
        if not allowed:                     # a registry's names, and it has none
            raise ValueError(f"{show(value)}: nothing is registered for it; repost's built-in "
                             "plugins come from its installed entry points (pip install -e . "
                             "after a change to pyproject.toml)")
        raise ValueError(f"{show(value)} is not one of " + ", ".join(str(c) for c in allowed))
    for x in (v if isinstance(v, tuple) else (v,)):
        if isinstance(x, (int, float)) and not isinstance(x, bool) and not _in_range(s, x):
            raise ValueError(s.why or f"must be {s.range_text()}")
    if s.nonempty:
        if not v.strip():
            raise ValueError("expected a name")
        v = v.strip()
    return s.validator(v) if s.validator is not None else v


def _in_range(s: Setting, x: float) -> bool:
    return not ((s.ge is not None and x < s.ge) or (s.gt is not None and x <= s.gt)
                or (s.le is not None and x > s.le) or (s.lt is not None and x >= s.lt))


def _typed(tp: Any, value: Any, text: bool) -> Any:
    if tp is bool:
        if isinstance(value, bool):
            return value
        if text and isinstance(value, str) and value.lower() in ("true", "false"):
            return value.lower() == "true"
        raise ValueError(f"expected true or false, got {show(value)}")
    if tp in (int, float):
        return _number(tp, value, text)
    if tp is str:
        if not isinstance(value, str):
            raise ValueError(f"expected a string, got {show(value)}")
        return value
    if tp is tuple or typing.get_origin(tp) is tuple:
        return _tuple(tp, value, text)
    if isinstance(tp, type) and dataclasses.is_dataclass(tp) and isinstance(value, dict):
        return tp(**check_table(tp, value, text=text))      # a nested table
    if tp is typing.Any or not isinstance(tp, type) or isinstance(value, tp):
        return value
    raise ValueError(f"expected a {tp.__name__}, got {show(value)}")


def _number(tp: type, value: Any, text: bool) -> float | int:
    what = "an integer" if tp is int else "a number"
    if isinstance(value, str) and text:
        try:
            value = float(value)
        except ValueError:
            raise ValueError(f"expected {what}, got {show(value)}") from None
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"expected {what}, got {show(value)}")
    if not math.isfinite(value):
        raise ValueError("expected a finite number")
    if tp is int:
        if float(value) != int(value):
            raise ValueError(f"expected an integer (a whole number), got {value}")
        return int(value)
    return float(value)


def _tuple(tp: Any, value: Any, text: bool) -> tuple:
    if isinstance(value, str) and text:        # "[1, 2, 3]" / "1,2,3" from the command line
        value = [v for v in value.replace("[", "").replace("]", "").split(",") if v.strip()]
    if isinstance(value, dict) or not isinstance(value, (list, tuple)):
        raise ValueError(f"expected a list, got {show(value)}")
    args = typing.get_args(tp)
    if args and args[-1] is not Ellipsis:
        if len(args) != len(value):
            raise ValueError(f"expected {len(args)} values, got {len(value)}")
        inner = args
    else:
        inner = (args[0] if args else typing.Any,) * len(value)
    return tuple(_typed(t, v, text) for t, v in zip(inner, value))


def parse_text(s: Setting, word: str) -> Any:
    """A command-line word converted for ``s`` (``ValueError`` says why not)."""
    optional, tp = optional_type(s.type)
    if tp in (int, float):
        try:
            v: Any = tp(word)
        except ValueError:
            raise ValueError(f"not {'an integer' if tp is int else 'a number'}: {word!r}") from None
        if not math.isfinite(v) or not _in_range(s, v):
            if s.why:
                raise ValueError(s.why)
            if s.gt == 0 and s.le is None and s.lt is None:
                raise ValueError(f"must be a positive number, not {word}")
            raise ValueError(f"must be {s.range_text()}, not {word}")
        return s.validator(v) if s.validator is not None else v
    return check(s, word, text=True)
