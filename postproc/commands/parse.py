"""``repost parse FILE``: print the tool-path model repost read from a program.

``--format jsonl`` (default) prints one JSON object per source block
(:meth:`postproc.model.Block.as_dict`; runs are unpacked into their blocks),
``json`` one object ``{"schema": "repost.parse/1", "info": ..., "blocks": [...]}``,
``text`` one readable line per block.  The schema is documented in
``docs/input.md``.  The output streams: memory does not grow with the file.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import asdict

HELP = "print the tool-path model read from a G-code or APT/CL program"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from ..parse.settings import ReadSettings
    from ..settings import declared
    from .parser import add_settings

    parser.add_argument("file", metavar="FILE", help="program to read (G-code, APT/CL or curve JSON)")
    parser.add_argument("--format", choices=("jsonl", "json", "text"), default="jsonl",
                        help="output format (default: jsonl, one JSON object per block)")
    parser.add_argument("--input-dialect", choices=("auto", "rs274", "fanuc", "gnc62", "linuxcnc",
                                                    "apt", "nx"),
                        default="auto", help="meaning of dialect-dependent codes (default: auto)")
    add_settings(parser, declared(ReadSettings), ("format", "apt_msys", "encoding", "strict_lark"))


def _clean(obj):
    """Replace NaN / infinity by None so the output is valid JSON."""
    if isinstance(obj, float):
        return None if math.isnan(obj) or math.isinf(obj) else obj
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    return obj


def _dumps(d) -> str:
    try:
        return json.dumps(d, allow_nan=False, ensure_ascii=False)
    except ValueError:
        return json.dumps(_clean(d), allow_nan=False, ensure_ascii=False)


def _fmt(v) -> str:
    return "-" if v is None else f"{v:.4f}"


def _text_line(d: dict) -> str:
    xyz = " ".join(_fmt(d.get(k)) for k in ("x", "y", "z")) if "x" in d else ""
    feed = d.get("feed_mm_min")
    ev = ",".join(e["kind"] for e in d.get("events", ()))
    return (f"{d['line']:>7} {d['kind']:<6} {xyz:<38} "
            f"F{'-' if feed is None else f'{feed:g}':<8} {ev:<24} | {d['text']}")


def run(args: argparse.Namespace) -> int:
    from ..errors import ReposError
    from ..parse import ReadSettings, read_program

    settings = ReadSettings(format=args.input_format, input_dialect=args.input_dialect,
                            encoding=args.encoding, strict_lark=args.strict_lark,
                            apt_msys=args.apt_msys)
    out = sys.stdout
    try:
        program = read_program(args.file, settings)
        if args.format == "json":
            out.write('{"schema": "repost.parse/1", "blocks": [')
            first = True
            for block in program.blocks():
                out.write(("\n" if first else ",\n") + _dumps(block.as_dict()))
                first = False
            out.write('\n], "info": ' + _dumps(asdict(program.info)) + "}\n")
        elif args.format == "text":
            for block in program.blocks():
                out.write(_text_line(block.as_dict()) + "\n")
        else:
            for block in program.blocks():
                out.write(_dumps(block.as_dict()) + "\n")
    except ReposError as err:
        out.flush()
        print(err.format(), file=sys.stderr)
        return 1
    return 0
