"""The ``repost`` command line.

``repost IN... [-o OUT] [options]`` posts programs (the default command);
``repost SUBCOMMAND ...`` runs one of :data:`COMMANDS`.  Each command lives in
its own module under ``postproc.commands`` exposing ``HELP`` (one line),
``add_arguments(parser)`` and ``run(args) -> int``; it is imported only when
it runs, so heavy imports (scipy, matplotlib, dask) stay inside the command
that needs them.

Exit status: 0 ok, 1 the input could not be processed (a located error is
printed), 2 command-line usage error, 130 interrupted.
"""

from __future__ import annotations

import errno
import os
import sys
from typing import Sequence

from .commands.parser import build_parser
from .errors import escape_text
from .runtime import GC_GEN0_THRESHOLD, tune_gc  # noqa: F401 - re-exported
from .subcommands import COMMANDS
from .subcommands import load as _load

EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130


def _top_help() -> str:
    lines = ["usage: repost IN... [-o OUT] [--dialect NAME] [options]",
             "       repost COMMAND [options]", "", "commands:"]
    for name in COMMANDS:
        try:
            help_text = _load(name).HELP
        except ImportError:  # pragma: no cover - a command missing from this build
            continue
        lines.append(f"  {name:<15} {help_text}")
    lines.append("")
    lines.append("Run 'repost COMMAND --help' for a command's options; "
                 "'repost --help-post' for the post options.")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    args_list = list(sys.argv[1:] if argv is None else argv)
    if not args_list or args_list[0] in ("-h", "--help"):
        print(_top_help())
        return EXIT_OK if args_list else EXIT_USAGE
    if args_list[0] == "--version":
        from . import __version__
        print(f"repost {__version__}")
        return EXIT_OK
    if args_list[0] == "--help-post":
        args_list = ["post", "--help"]
    if args_list[0] == "help" and not os.path.exists("help"):   # 'repost help [COMMAND]'
        if len(args_list) > 1 and args_list[1] in COMMANDS:
            args_list = [args_list[1], "--help"]
        else:
            print(_top_help())
            return EXIT_OK
    typo = _mistyped_command(args_list[0])
    if typo is not None:
        print(f"repost: error: unknown command {args_list[0]!r}, did you mean {typo}?\n"
              "Run 'repost --help' for the commands.", file=sys.stderr)
        return EXIT_USAGE
    name = args_list[0] if args_list[0] in COMMANDS else "post"
    rest = args_list[1:] if args_list[0] in COMMANDS else args_list
    parser = build_parser(name)
    if name == "config":
        args = parser.parse_args(rest)
    else:
        # repost.toml / [tool.repost] / --config FILE supply defaults; flags win
        from .config import parse_args as parse_with_config
        from .errors import ReposError
        try:
            args = parse_with_config(parser, rest, command=name)
        except ReposError as err:
            print(err.format(), file=sys.stderr)
            return EXIT_FAILED
    try:
        code = int(_load(name).run(args) or 0)
        sys.stdout.flush()               # a full standard output fails here, not at exit
        return code
    except KeyboardInterrupt as exc:     # Ctrl-C, or SIGTERM / SIGHUP (Terminated)
        print("repost: interrupted", file=sys.stderr)
        return 128 + exc.signum if hasattr(exc, "signum") else EXIT_INTERRUPTED
    except BrokenPipeError:  # `repost parse big.nc | head`
        _silence_stdout()
        return EXIT_OK
    except OSError as exc:
        if exc.errno not in WRITE_ERRNOS:
            return _internal_error(exc, argv=args_list)
        _silence_stdout()
        where = exc.filename if isinstance(exc.filename, str) else "<stdout>"
        what = "standard output" if where == "<stdout>" else "output"
        print(f"{where}:0:0: RP504 error: {what} could not be written: {exc.strerror}",
              file=sys.stderr)
        return EXIT_FAILED
    except Exception as exc:  # noqa: BLE001 - the last guard: a bug, never a traceback
        return _internal_error(exc, argv=args_list)


#: errno values of a write that failed for lack of room or a dead device
WRITE_ERRNOS = frozenset(getattr(errno, n) for n in ("ENOSPC", "EIO", "EFBIG", "EDQUOT", "EPIPE")
                         if hasattr(errno, n))
#: set to 1 to get the traceback of an internal error (RP901)
DEBUG_ENV = "REPOST_DEBUG"


def _silence_stdout() -> None:
    """Point file descriptor 1 at /dev/null so the interpreter's exit flush of the
    unwritten rest cannot fail again ("Exception ignored ...")."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.__stdout__.fileno())
        os.close(devnull)
    except (OSError, AttributeError, ValueError):
        pass


def _internal_error(exc: BaseException, *, argv: Sequence[str]) -> int:
    """RP901 on stderr: the exception in one line and how to report it; the
    traceback only with ``REPOST_DEBUG=1``."""
    if os.environ.get(DEBUG_ENV, "") not in ("", "0"):
        import traceback

        traceback.print_exception(exc, file=sys.stderr)
    text = f"{type(exc).__name__}: {exc}"
    if len(text) > 300:
        text = text[:300] + "..."
    print(f"repost: RP901 error: internal error: {escape_text(text)}\n"
          f"  hint: this is a bug in repost; please report it to the repost maintainers with "
          f"the command line and the input file ({DEBUG_ENV}=1 shows the traceback)", file=sys.stderr)
    return EXIT_FAILED


def _mistyped_command(word: str) -> str | None:
    """The command ``word`` is a typo of (``analyse`` -> ``analyze``), or None.  A
    word that names an existing file (or an option, or a glob) is an input."""
    import difflib

    if word in COMMANDS or word.startswith("-") or os.path.lexists(word) \
            or any(c in word for c in "*?[/.\\"):
        return None
    close = difflib.get_close_matches(word.lower(), list(COMMANDS), n=1, cutoff=0.75)
    return close[0] if close else None


def console_main() -> int:
    """The ``repost`` console script: :func:`tune_gc`, SIGTERM / SIGHUP remove our
    temporaries (``postproc.emit.output.install_signal_cleanup``), then :func:`main`."""
    from .emit.output import install_signal_cleanup

    tune_gc()
    install_signal_cleanup()
    return main()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(console_main())
