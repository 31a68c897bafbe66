"""Settings from TOML (``repost.toml``, ``[tool.repost]``), mapped onto command options.

Where settings come from, lowest priority first:

1. the option's default: its declaration in the settings schema
   (:mod:`postproc.settings`), which also made the option;
2. a config file: ``--config FILE``, else ``repost.toml`` in the working
   folder, else the ``[tool.repost]`` table of ``pyproject.toml`` there;
3. the command line.

There is no second list of options: a key is valid when the command has an
option of that name (long option without ``--``, or its ``dest``; ``-`` and
``_`` are the same).  An option made from a declaration
(:func:`postproc.settings_cli.options_of`) checks the value by that declaration
(type, range, choices); an option a command still adds with argparse itself is
checked by its argparse action (``type``, ``choices``, ``nargs``; flags take
``true``/``false``).  The file's layout:

* top-level keys (or a ``[post]`` table): options of the post command;
* ``[analyze]``, ``[verify]``, ... (any command name): that command's options;
* ``[machine]``: ``name`` is ``--machine``; every other key is a machine
  profile override, checked by :class:`postproc.sim.profile.MachineProfile`'s
  declarations and handed on as a ``(key, value)`` pair in ``machine_set``;
* ``[dialect]``: ``name`` is ``--dialect``; other keys are dialect settings,
  passed to the dialect as ``args.dialect_overrides`` (the dialect validates them).

Errors are located (:mod:`postproc.settings_toml`): RP601 unknown key, RP602 bad
value, RP604 unreadable file.
"""

from __future__ import annotations

import argparse
import difflib
import os
import sys
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

from .errors import Code, ReposError
from .settings import Setting, SettingError, check, check_table, optional_type, show
from .settings_cli import options_of
from .settings_toml import TomlDoc, key_positions, read_toml  # noqa: F401 - re-exported

CONFIG_NAME = "repost.toml"
SHARED_SECTIONS = ("machine", "dialect")
_SKIP_DESTS = frozenset({"help", "version", "config"})

#: a loaded settings file (``postproc.settings_toml.TomlDoc``)
ConfigFile = TomlDoc
_toml = show


def load_config(path: str, *, pyproject: bool | None = None) -> TomlDoc:
    """Read and parse ``path`` (RP604 when it cannot be read or is not TOML); inside a
    ``pyproject.toml`` the ``[tool.repost]`` table."""
    doc = read_toml(path)
    is_py = os.path.basename(path) == "pyproject.toml" if pyproject is None else pyproject
    if is_py:
        doc.prefix = ("tool", "repost")
        data = doc.data.get("tool", {}).get("repost", {})
        if not isinstance(data, dict):
            raise ReposError(Code.INVALID_SETTINGS_VALUE, "[tool.repost] must be a table", file=path)
        doc.data = data
    return doc


def find_config(cwd: str | None = None, explicit: str | None = None) -> str | None:
    """The settings file to use: ``--config``, ``repost.toml``, or a pyproject.toml
    with a ``[tool.repost]`` table (in that order); None when there is none."""
    if explicit:
        return explicit
    cwd = cwd or os.getcwd()
    p = os.path.join(cwd, CONFIG_NAME)
    if os.path.isfile(p):
        return p
    p = os.path.join(cwd, "pyproject.toml")
    if os.path.isfile(p):
        try:
            tool = read_toml(p).data.get("tool", {})
        except ReposError:
            return p          # let load_config report it, located
        if isinstance(tool, dict) and "repost" in tool:
            return p
    return None


# -- argparse's view (options that commands declare with argparse, not the schema) ------

def _actions(parser: argparse.ArgumentParser) -> list[argparse.Action]:
    return parser._actions  # noqa: SLF001 - argparse has no public action list


def _appends(a: argparse.Action) -> bool:
    return isinstance(a, (argparse._AppendAction, argparse._ExtendAction))  # noqa: SLF001


def _counts(a: argparse.Action) -> bool:
    return isinstance(a, argparse._CountAction)  # noqa: SLF001


def _long_name(a: argparse.Action) -> str:
    for s in a.option_strings:
        if s.startswith("--"):
            return s[2:]
    return a.dest.replace("_", "-")


def _is_flag(a: argparse.Action) -> bool:
    return a.nargs == 0 and not _counts(a)


def _scalar(a: argparse.Action, value: Any, key: str) -> Any:
    if isinstance(value, (list, dict)):
        raise ValueError("expected a single value, not a " +
                         ("list" if isinstance(value, list) else "table"))
    t = a.type
    if t is None:
        if not isinstance(value, str):
            raise ValueError(f"expected a string, got {show(value)}")
        v = value
    elif t in (int, float):
        if isinstance(value, bool):
            raise ValueError(f"expected a number, got {show(value)}")
        if t is int and isinstance(value, float) and not value.is_integer():
            raise ValueError(f"expected an integer, got {value}")
        try:
            v = t(value) if not (t is int and isinstance(value, float)) else int(value)
        except (TypeError, ValueError):
            raise ValueError(f"expected {'an integer' if t is int else 'a number'}, "
                             f"got {show(value)}") from None
    else:
        try:
            v = t(value if isinstance(value, str) else show(value).strip('"'))
        except (argparse.ArgumentTypeError, TypeError, ValueError) as exc:
            raise ValueError(str(exc) or f"invalid value {show(value)}") from None
    if a.choices is not None and v not in a.choices:
        raise ValueError(f"{show(value)} is not one of "
                         + ", ".join(str(c) for c in a.choices))
    return v


def _expect_bool(value: Any) -> bool:
    if not isinstance(value, bool):
        raise ValueError(f"expected true or false, got {show(value)}")
    return value


def convert(a: argparse.Action, key: str, value: Any) -> Any:
    """The value argparse action ``a`` would store for ``key = value`` (ValueError if
    invalid), for options a command declares with argparse rather than the schema."""
    key = key.replace("_", "-")
    if isinstance(a, argparse.BooleanOptionalAction):
        neg = key.startswith("no-") and ("--" + key) in a.option_strings
        return (not _expect_bool(value)) if neg else _expect_bool(value)
    if _is_flag(a):
        on = _expect_bool(value)
        if key == a.dest.replace("_", "-") and key not in (s[2:] for s in a.option_strings):
            return value if isinstance(a.const, bool) else (a.const if on else a.default)
        return a.const if on else a.default
    if _counts(a):
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            raise ValueError(f"expected a count (0, 1, 2, ...), got {show(value)}")
        return value
    multi_store = a.nargs in ("*", "+") or isinstance(a.nargs, int)
    items = value if isinstance(value, list) else [value]
    if isinstance(a, argparse._AppendAction) and multi_store:  # noqa: SLF001
        # append + nargs: a list of lists (one inner list per occurrence)
        return [[_scalar(a, x, key) for x in (it if isinstance(it, list) else [it])]
                for it in items]
    if _appends(a):
        return [_scalar(a, x, key) for x in items]
    if multi_store:
        if a.nargs == "+" and not items:
            raise ValueError("expected at least one value")
        if isinstance(a.nargs, int) and len(items) != a.nargs:
            raise ValueError(f"expected {a.nargs} values, got {len(items)}")
        return [_scalar(a, x, key) for x in items]
    return _scalar(a, value, key)


# -- keys of a settings file -> command options ---------------------------------------

@dataclass(frozen=True)
class Option:
    """A settings-file key of one command: the ``dest`` it sets and how a TOML value
    becomes the value the command line would give (``ValueError`` when invalid)."""

    dest: str
    convert: Callable[[Any], Any]
    positional: bool = False


def _schema_keys(s: Setting) -> dict[str, Callable[[Any], Any]]:
    """The key spellings of a schema option and the conversion of each (a flag's
    spelling says whether the flag is given; the dest's spelling is the value)."""
    optional, tp = optional_type(s.type)
    if tp is bool:
        keys = {s.option_dest: _expect_bool,
                s.key: (lambda v: not _expect_bool(v)) if s.negate else _expect_bool}
        if optional:
            keys["no-" + s.key] = lambda v: not _expect_bool(v)
        return keys
    if tp is tuple or getattr(tp, "__origin__", None) is tuple:
        def conv(v: Any) -> list:
            return list(check(s, v if isinstance(v, list) else [v]))
    else:
        def conv(v: Any) -> Any:
            if isinstance(v, (list, dict)):
                raise ValueError("expected a single value, not a "
                                 + ("list" if isinstance(v, list) else "table"))
            return check(s, v)
    return {s.key: conv, s.option_dest: conv}


def _norm(key: str) -> str:
    return key.replace("_", "-")


def option_index(parser: argparse.ArgumentParser) -> tuple[dict[str, Option], list[str]]:
    """``({key spelling: Option}, [option names])`` of ``parser``: the options of the
    settings schema (:func:`postproc.settings_cli.options_of`) by their declaration,
    the others by their argparse action.  ``-`` and ``_`` are the same in a key."""
    idx: dict[str, Option] = {}
    schema = options_of(parser)
    for dest, s in schema.items():
        for key, conv in _schema_keys(s).items():
            idx.setdefault(_norm(key), Option(dest, conv))
    for a in _actions(parser):
        if a.dest in _SKIP_DESTS or a.dest is argparse.SUPPRESS or a.dest in schema:
            continue
        spellings = [s[2:] for s in a.option_strings if s.startswith("--")] + [a.dest]
        for key in spellings:
            conv = (lambda v, a=a, key=key: convert(a, key, v))
            idx.setdefault(_norm(key), Option(a.dest, conv, positional=not a.option_strings))
    names = sorted({s[2:] for a in _actions(parser) for s in a.option_strings
                    if s.startswith("--")})
    return idx, names


@dataclass
class Applied:
    """What a config file contributes to one command's parse."""

    values: dict[str, Any] = field(default_factory=dict)      # dest -> value
    sources: dict[str, str] = field(default_factory=dict)     # dest -> "FILE:line"
    keys: dict[str, str] = field(default_factory=dict)        # dest -> key as written
    machine: dict[str, Any] = field(default_factory=dict)     # profile overrides
    dialect: dict[str, Any] = field(default_factory=dict)     # dialect settings
    extra_sources: dict[str, str] = field(default_factory=dict)  # "machine.key" -> source
    path: str | None = None
    doc: TomlDoc | None = None                                # the file, to locate errors


def _unknown(cfg: TomlDoc, keypath: tuple[str, ...], known: Sequence[str], what: str
             ) -> ReposError:
    near = difflib.get_close_matches(keypath[-1].replace("_", "-"), list(known), n=3)
    hint = ("did you mean " + " or ".join(near) + "?") if near else f"see `repost {what} --help`"
    return cfg.error(Code.UNKNOWN_SETTINGS_KEY, keypath, f"unknown setting {'.'.join(keypath)!r} for repost {what}",
                     hint=hint)


def _apply_table(index: tuple[dict[str, Option], list[str]], cfg: TomlDoc,
                 table: dict[str, Any], path: tuple[str, ...], command: str,
                 out: Applied) -> None:
    idx, names = index
    for key, value in table.items():
        kp = path + (key,)
        opt = idx.get(_norm(key))
        if opt is None:
            raise _unknown(cfg, kp, names, command)
        if opt.positional:
            raise cfg.error(Code.UNKNOWN_SETTINGS_KEY, kp, f"{key!r} is a command-line argument of repost {command}, "
                            "not a setting", hint="give inputs on the command line")
        try:
            v = opt.convert(value)
        except ValueError as exc:
            raise cfg.error(Code.INVALID_SETTINGS_VALUE, kp, f"{'.'.join(kp)}: {exc}") from None
        out.values[opt.dest] = v
        out.sources[opt.dest] = cfg.source(kp)
        out.keys[opt.dest] = key


def machine_overrides(cfg: TomlDoc, table: dict[str, Any], path: tuple[str, ...]
                      ) -> dict[str, Any]:
    """``[machine]`` overrides checked by MachineProfile's declarations (RP601 / RP602,
    located; a ``[machine.kinematics]`` table becomes a KinematicsProfile)."""
    from .sim.profile import MachineProfile

    try:
        return check_table(MachineProfile, table)
    except SettingError as exc:
        kp = path + exc.key
        if exc.unknown:
            raise cfg.error(Code.UNKNOWN_SETTINGS_KEY, kp, f"unknown setting {'.'.join(kp)!r}",
                            hint=exc.hint) from None
        raise cfg.error(Code.INVALID_SETTINGS_VALUE, kp, f"{'.'.join(kp)}: {exc}") from None


def _shared(index, cfg: TomlDoc, tables: dict[str, Any], out: Applied) -> None:
    """The ``[machine]`` and ``[dialect]`` tables: ``name`` is the option of that name,
    the other keys are profile overrides / dialect settings."""
    idx = index[0]
    for sect in SHARED_SECTIONS:
        table = dict(tables.get(sect, {}))
        if not table:
            continue
        name = table.pop("name", None)
        if name is not None and sect in idx:
            opt = idx[sect]
            try:
                out.values[opt.dest] = opt.convert(name)
            except ValueError as exc:
                raise cfg.error(Code.INVALID_SETTINGS_VALUE, (sect, "name"), f"{sect}.name: {exc}") from None
            out.sources[opt.dest] = cfg.source((sect, "name"))
            out.keys[opt.dest] = f"{sect}.name"
        if sect == "machine":
            out.machine = machine_overrides(cfg, table, (sect,))
        else:
            out.dialect = dict(table)
        for k in table:
            out.extra_sources[f"{sect}.{k}"] = cfg.source((sect, k))
    if out.machine and "machine-set" in idx:    # (key, value) pairs, before the command line's
        dest = idx["machine-set"].dest
        out.values[dest] = list(out.values.get(dest) or []) + list(out.machine.items())
        out.sources.setdefault(dest, cfg.source(("machine",)))


def apply_config(parser: argparse.ArgumentParser, cfg: TomlDoc, command: str = "post",
                 commands: Sequence[str] | None = None) -> Applied:
    """Validate ``cfg`` for ``command`` and make its values the parser's defaults."""
    if commands is None:
        from .subcommands import COMMANDS
        commands = tuple(COMMANDS)
    out = Applied(path=cfg.path, doc=cfg)
    top = {k: v for k, v in cfg.data.items() if not isinstance(v, dict)}
    tables = {k: v for k, v in cfg.data.items() if isinstance(v, dict)}
    for name in tables:
        if name not in commands and name not in SHARED_SECTIONS:
            raise cfg.error(Code.UNKNOWN_SETTINGS_KEY, (name,), f"unknown section [{name}]",
                            hint="sections: [machine], [dialect] and one per command: "
                                 + ", ".join(f"[{c}]" for c in commands))
    index = option_index(parser)
    if command == "post":
        _apply_table(index, cfg, top, (), command, out)
    if command in tables:
        _apply_table(index, cfg, tables[command], (command,), command, out)
    _shared(index, cfg, tables, out)
    for a in _actions(parser):
        if a.dest in out.values and a.required:
            a.required = False     # the file provides it
    parser.set_defaults(**out.values)
    return out


def check_dialect_table(applied: Applied, name: str) -> None:
    """The ``[dialect]`` settings checked by dialect ``name``'s declarations now, so a
    bad key is located in the settings file (RP601 / RP602).  An unknown dialect is left
    to the command (a usage error)."""
    from .dialects import registry
    from .dialects.config import apply_overrides

    reg = registry()
    cls = reg.load(name) if name in reg.entry_points else None
    if cls is not None and applied.doc is not None:
        apply_overrides(cls, applied.dialect, doc=applied.doc, at=("dialect",))


# -- the whole parse ------------------------------------------------------

_UNSET = object()


def add_config_argument(parser: argparse.ArgumentParser) -> None:
    if not any("--config" in a.option_strings for a in _actions(parser)):
        parser.add_argument("--config", metavar="FILE", default=None,
                            help="settings file (default: ./repost.toml or [tool.repost] "
                                 "in ./pyproject.toml)")


def _pre_config(argv: Sequence[str]) -> str | None:
    for i, a in enumerate(argv):
        if a == "--":
            break
        if a == "--config" and i + 1 < len(argv):
            return argv[i + 1]
        if a.startswith("--config="):
            return a.split("=", 1)[1]
    return None


def explicit_dests(parser: argparse.ArgumentParser, argv: Sequence[str]) -> set[str]:
    """The ``dest`` s the command line sets (re-parses ``argv`` with sentinels)."""
    ns = argparse.Namespace()
    for a in _actions(parser):
        if a.option_strings and a.dest is not argparse.SUPPRESS:
            setattr(ns, a.dest, None if _appends(a) or _counts(a) else _UNSET)
    def _fail(message: str):
        raise SystemExit(2)

    saved = parser.error
    parser.error = _fail  # type: ignore[method-assign]  (no usage text a second time)
    try:
        ns, _ = parser.parse_known_args(list(argv), ns)
    except SystemExit:
        return set()
    finally:
        parser.error = saved  # type: ignore[method-assign]
    return {a.dest for a in _actions(parser) if a.option_strings
            and getattr(ns, a.dest, _UNSET) not in (_UNSET, None)}


def parse_args(parser: argparse.ArgumentParser, argv: Sequence[str], *, command: str = "post",
               cwd: str | None = None) -> argparse.Namespace:
    """``parser.parse_args(argv)`` with the settings file's values as defaults.

    Adds ``--config`` to the parser; the namespace gains ``config_path``,
    ``config_sources`` (dest -> "default" | "FILE:line" | "command line"),
    ``config_machine`` (the ``[machine]`` overrides, for display: they are already
    in ``machine_set`` as checked ``(key, value)`` pairs, before the command line's
    ``KEY=VALUE`` words) and
    ``dialect_overrides`` (the ``[dialect]`` settings).  Raises ReposError (RP6xx)
    for a bad file.
    """
    add_config_argument(parser)
    path = find_config(cwd, _pre_config(argv))
    applied = Applied()
    if path is not None:
        applied = apply_config(parser, load_config(path), command)
    args = parser.parse_args(list(argv))
    if applied.dialect and isinstance(getattr(args, "dialect", None), str):
        check_dialect_table(applied, args.dialect)
    explicit = explicit_dests(parser, argv)
    src = {}
    for a in _actions(parser):
        if a.dest in _SKIP_DESTS or a.dest is argparse.SUPPRESS:
            continue
        if a.dest in explicit or not a.option_strings:
            src[a.dest] = "command line"
            if a.dest in applied.sources and _appends(a):
                src[a.dest] = applied.sources[a.dest] + " + command line"
        else:
            src[a.dest] = applied.sources.get(a.dest, "default")
    args.config_path = path
    args.config_sources = src
    args.config_machine = applied.machine
    args.dialect_overrides = applied.dialect
    args.config_extra_sources = applied.extra_sources
    return args


if __name__ == "__main__":  # pragma: no cover
    print(key_positions(sys.stdin.read()))
