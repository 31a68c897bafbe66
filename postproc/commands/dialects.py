"""``repost dialects``: the output dialects, one line each (``--show NAME``: its settings)."""

from __future__ import annotations

import argparse
import sys
import warnings

HELP = "list the output dialects (built-in and plugins)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--show", metavar="NAME", default=None,
                        help="print every setting of one dialect (TOML, for --dialect-config)")
    parser.add_argument("--dialect-config", metavar="FILE", default=None,
                        help="with --show: apply this config first")


def _toml(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") \
            .replace("\r", "\\r") + '"'
    if isinstance(v, (tuple, list)):
        return "[" + ", ".join(_toml(x) for x in v) + "]"
    raise TypeError(type(v))


def run(args: argparse.Namespace) -> int:
    from ..dialects import available, get_dialect
    from ..errors import Code, ReposError

    try:
        if args.show:
            d = get_dialect(args.show, args.dialect_config)
            tables = {}
            print(f"# dialect {d.name}: {d.description}")
            for k, v in d.settings().items():
                if isinstance(v, dict):
                    tables[k] = v
                else:
                    print(f"{k} = {_toml(v)}")
            for k, v in tables.items():
                print(f"\n[{k}]")
                for kk, vv in v.items():
                    print(f"{kk} = {_toml(vv)}")
            return 0
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            rows = available()
        width = max((len(n) for n, _ in rows), default=0)
        for name, desc in rows:
            print(f"{name:<{width}}  {desc}")
        for w in caught:
            print(f"repost: warning: {w.message}", file=sys.stderr)
    except ReposError as err:
        if err.code == Code.UNKNOWN_DIALECT:       # a usage error, as for the post command
            print(f"repost dialects: error: {err.message}" + (f" ({err.hint})" if err.hint else ""),
                  file=sys.stderr)
            return 2
        print(err.format(), file=sys.stderr)
        return 1
    return 0
