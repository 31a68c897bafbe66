"""``repost config``: every option of a command with its value and where it came from.

The rows are the command's options (those of the settings schema listed under
their declared key) with the values and sources :func:`postproc.config.parse_args`
records (the command line, ``repost.toml`` / ``[tool.repost]``, or the default);
the ``[machine]`` and ``[dialect]`` tables follow as dotted keys.
"""

from __future__ import annotations

import argparse
from typing import Any, Sequence

from .config import _SKIP_DESTS, _actions, _long_name, parse_args
from .settings import optional_type, show
from .settings_cli import options_of


def _key(a: argparse.Action, schema: dict) -> str:
    """The key an option is listed under: a flag by its dest, others by the long option."""
    s = schema.get(a.dest)
    if s is not None:
        return _norm(s.option_dest) if optional_type(s.type)[1] is bool else s.key
    return _norm(a.dest) if a.nargs == 0 else _long_name(a)


def _shown(value: Any) -> Any:
    """``value`` as listed: a ``[machine]`` entry of ``machine_set`` (a checked
    ``(key, value)`` pair) spelled as the ``KEY=VALUE`` word it stands for."""
    if isinstance(value, list) and any(isinstance(v, tuple) for v in value):
        return [f"{v[0]}={show(v[1])}" if isinstance(v, tuple) else v for v in value]
    return value


def _norm(key: str) -> str:
    return key.replace("_", "-")


def effective(parser: argparse.ArgumentParser, argv: Sequence[str], *, command: str = "post",
              cwd: str | None = None) -> tuple[str | None, list[tuple[str, Any, str]]]:
    """``(config path, [(key, value, source)])`` for ``repost config``: every
    option of ``command`` (positional arguments made optional)."""
    for a in _actions(parser):
        if not a.option_strings and a.nargs in (None, "+"):
            a.nargs, a.required = "*", False
            a.default = [] if a.default is None else a.default
    args = parse_args(parser, argv, command=command, cwd=cwd)
    rows: list[tuple[str, Any, str]] = []
    seen: set[str] = set()
    schema = options_of(parser)
    for a in _actions(parser):
        if a.dest in _SKIP_DESTS or a.dest is argparse.SUPPRESS or not a.option_strings \
                or a.dest in seen:
            continue
        seen.add(a.dest)
        rows.append((_key(a, schema), _shown(getattr(args, a.dest, None)),
                     args.config_sources[a.dest]))
    for sect, values in (("machine", args.config_machine), ("dialect", args.dialect_overrides)):
        for k, v in values.items():
            rows.append((f"{sect}.{k}", v, args.config_extra_sources.get(f"{sect}.{k}", "")))
    return args.config_path, rows


def format_effective(path: str | None, rows: list[tuple[str, Any, str]], command: str) -> str:
    lines = [f"# effective settings of `repost {command}`",
             f"# settings file: {path or '(none found)'}"]
    body = [(k, show(v), s) for k, v, s in rows]
    w = min(48, max((len(k) + len(v) + 3 for k, v, _ in body), default=0))
    for k, v, s in body:
        lines.append(f"{(k + ' = ' + v).ljust(w)}  # {s}")
    return "\n".join(lines)
