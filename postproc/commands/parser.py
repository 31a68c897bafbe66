"""The argument parser of one subcommand (``postproc.subcommands``), with ``--config``."""

from __future__ import annotations

import argparse
import sys

from ..subcommands import load

#: exit status of a command-line usage error
EXIT_USAGE = 2


class Parser(argparse.ArgumentParser):
    """argparse that exits with status 2 and a one-line message on usage errors."""

    def error(self, message: str):  # noqa: D401 - argparse API
        self.print_usage(sys.stderr)
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def _format_choices() -> tuple[str, ...]:
    """``auto`` and the input formats of the ``repost.formats.v1`` registry."""
    from ..parse.formats import format_names

    return ("auto", *format_names())


def add_settings(parser: argparse.ArgumentParser, table: dict, names, group=None) -> None:
    """Add the options of the declared settings ``names`` of ``table`` (``{name: Setting}``,
    e.g. ``declared(ReadSettings)``) to ``parser``; an input format is offered from the
    format registry (asked when needed: the declaration cannot import it)."""
    from dataclasses import replace

    from ..settings_cli import add_option

    for name in names:
        s = table[name]
        if s.flag == "--input-format":
            s = replace(s, choices=_format_choices)
        add_option(parser, s, group)


def build_parser(name: str) -> argparse.ArgumentParser:
    """The argument parser of subcommand ``name`` (with ``--config`` unless it is ``config``)."""
    mod = load(name)
    prog = "repost" if name == "post" else f"repost {name}"
    parser = Parser(prog=prog, description=mod.HELP)
    mod.add_arguments(parser)
    if name != "config":
        from ..config import add_config_argument
        add_config_argument(parser)
    return parser
