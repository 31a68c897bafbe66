"""Command-line options derived from the settings schema (:mod:`postproc.settings`).

:func:`add_options` adds one argparse option per declared setting that has a
``flag``: its type conversion and range check (:func:`postproc.settings.parse_text`,
a usage error on a bad word), choices, default, metavar and help all come from
the declaration.  The parser remembers which setting each option is
(:func:`options_of`), so ``postproc.config`` validates ``repost.toml`` keys by
the same declaration and ``repost config`` lists them.
"""

from __future__ import annotations

import argparse
import typing
from typing import Any, Iterable

from .settings import Setting, declared, optional_type, parse_text

#: attribute of an ArgumentParser holding ``{dest: Setting}`` of its schema options
_ATTR = "repost_options"


def options_of(parser: argparse.ArgumentParser) -> dict[str, Setting]:
    """``{dest: Setting}`` of the options :func:`add_options` gave ``parser``."""
    return getattr(parser, _ATTR, {})


def _word_type(s: Setting):
    def convert(word: str) -> Any:
        try:
            return parse_text(s, word)
        except ValueError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None
    convert.__name__ = s.name        # argparse names the type in "invalid ... value"
    return convert


def add_option(parser: argparse.ArgumentParser, s: Setting, group: Any = None) -> argparse.Action:
    """Add the option of ``s`` to ``parser`` (in ``group``, an argument group of it)."""
    if not s.flag:
        raise ValueError(f"setting {s.name!r} has no command-line flag")
    flags = [f for f in (s.short, s.flag) if f]
    kw: dict[str, Any] = {"dest": s.option_dest, "help": s.help()}
    optional, tp = optional_type(s.type)
    into = group or parser
    if tp is bool:
        kw.update(action="store_false" if s.negate else "store_true", default=s.default)
    elif typing.get_origin(tp) is tuple or tp is tuple:
        kw.update(action="append", default=list(s.default), metavar=s.metavar)
    else:
        kw.update(default=s.default, metavar=s.metavar)
        if s.choices is not None:
            kw["choices"] = s.allowed()
        elif tp is not str or s.validator is not None or s.nonempty:
            kw["type"] = _word_type(s)
    action = into.add_argument(*flags, **kw)
    if tp is bool and optional:     # tri-state: --x, --no-x, neither (None: decided later)
        into.add_argument("--no-" + s.flag[2:], dest=s.option_dest, action="store_false",
                          help="do not " + s.doc.split(" (default")[0])
    opts = dict(options_of(parser))
    opts[action.dest] = s
    setattr(parser, _ATTR, opts)
    return action


def add_options(parser: argparse.ArgumentParser, cls: type, names: Iterable[str],
                group: Any = None) -> None:
    """Add the options of ``cls``'s settings ``names`` (declared order kept by the caller)."""
    table = declared(cls)
    for name in names:
        add_option(parser, table[name], group)
