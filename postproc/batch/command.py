"""Batch mode of ``repost IN... -o OUTDIR``: options, detection, the whole run.

Wiring (in ``postproc/commands/post.py``)::

    from ..batch.command import add_batch_arguments, is_batch, run_batch_command
    add_batch_arguments(parser)                    # in add_arguments, after the post options
    if is_batch(inputs, output):                   # in run, once settings are built
        return run_batch_command(inputs, output, settings, args)

Options already defined by the post command (``--force``, ``--jobs``,
``--quiet``, ``--verbose``) are not added twice; their values are used.
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import Any, Callable, TextIO

from ..errors import Code, ReposError
from .discover import CL_EXTS, GCODE_EXTS, DiscoverSettings, discover, normalize_exts
from .incremental import Manifest, settings_fingerprint
from .outcome import FAILED, FileOutcome, error_dict
from .predict import Predicting
from .progress import Progress
from .report import report_data, write_report
from .runner import EXECUTORS, BatchSettings, run_batch
from .summary import print_table

EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130


def positive_int(text: str) -> int:
    try:
        v = int(text)
    except (TypeError, ValueError):
        raise argparse.ArgumentTypeError(f"invalid positive integer: {text!r}") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, not {v}")
    return v


def add_batch_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the batch options (see docs/batch.md) to the post command's parser."""
    g = parser.add_argument_group("batch (several inputs, a folder or a glob, -o OUTDIR)")
    existing = parser._option_string_actions  # noqa: SLF001 - argparse has no public query

    def add(*flags: str, **kw) -> None:
        if not any(f in existing for f in flags):   # the post command may define it already
            g.add_argument(*flags, **kw)

    add("-r", "--recursive", action="store_true", help="search folders recursively")
    add("-j", "--jobs", type=positive_int, default=None, metavar="N",
        help="worker processes (default: the machine's cores)")
    add("--executor", choices=EXECUTORS, default="local",
        help="where files are posted: local processes or a Dask cluster")
    add("--scheduler", metavar="ADDRESS", default=None,
        help="Dask scheduler address for --executor dask (tcp://host:8786)")
    add("--incremental", action="store_true",
        help="skip files whose output is newer than the input and made with the same settings")
    add("--report", metavar="FILE", default=None,
        help="write the summary as FILE.json (schema repost.batch-report/1) or FILE.html")
    add("--gcode-ext", action="append", metavar="EXTS", default=None,
        help="G-code extensions (comma-separated, repeatable; default: "
             + " ".join(GCODE_EXTS) + ")")
    add("--cl-ext", action="append", metavar="EXTS", default=None,
        help="APT/CL extensions (default: " + " ".join(CL_EXTS) + ")")
    add("--cl-output-ext", default=".nc", metavar="EXT",
        help="extension of outputs posted from CL inputs (default .nc)")
    add("--no-predict", dest="predict", action="store_false",
        help="skip the predicted machining time before/after (halves the work per file)")
    add("--force", action="store_true", help="replace existing outputs")
    add("-q", "--quiet", action="store_true", help="print only errors")
    add("-v", "--verbose", action="store_true", help="one line per file also on a terminal")


def is_batch(inputs: list[str] | str, output: str | None) -> bool:
    """Batch mode: several inputs, a folder or glob, or ``-o`` naming a folder."""
    if isinstance(inputs, str):
        inputs = [inputs]
    if len(inputs) > 1:
        return True
    for i in inputs:
        if os.path.isdir(i) or (not os.path.lexists(i) and any(c in i for c in "*?[")):
            return True
    return bool(output and output != "-" and (os.path.isdir(output)
                                              or output.endswith(("/", os.sep))))


def _g(args: Any, name: str, default=None):
    return getattr(args, name, default) if args is not None else default


def _problem_outcome(p) -> FileOutcome:
    e = p.error
    return FileOutcome(e.file, None, e.file, FAILED, error=error_dict(e))


def usage_error(outdir: str | None, args: Any, dask_client=None) -> str | None:
    """What makes a batch command line unusable, found before any file is posted (exit 2)."""
    if not outdir or outdir == "-":
        return "several inputs or a folder need -o OUTDIR (a folder)"
    if os.path.exists(outdir) and not os.path.isdir(outdir):
        return f"-o {outdir}: not a folder (batch output must be a folder)"
    if (_g(args, "executor", "local") or "local") == "dask" and not _g(args, "scheduler") \
            and dask_client is None:
        return "--executor dask needs --scheduler ADDRESS"
    report = _g(args, "report")
    if report and os.path.splitext(report)[1].lower() not in (".json", ".html", ".htm"):
        return f"--report {report}: use a .json or .html file name"
    folder = os.path.dirname(os.path.abspath(report)) if report else ""
    if report and not os.path.isdir(folder):
        return f"--report {report}: folder {folder} does not exist"
    return None


def run_batch_command(inputs: list[str], outdir: str | None, settings: Any, args: Any = None,
                      *, post: Callable | None = None, stdout: TextIO | None = None,
                      stderr: TextIO | None = None, dask_client=None) -> int:
    """Discover, post, print the summary, write the report; the exit status."""
    out = stdout or sys.stdout
    err = stderr or sys.stderr
    usage = usage_error(outdir, args, dask_client)
    if usage is not None:
        print(f"repost: error: {usage}", file=err)
        return EXIT_USAGE
    executor = _g(args, "executor", "local") or "local"
    scheduler = _g(args, "scheduler")
    report = _g(args, "report")
    quiet, verbose = bool(_g(args, "quiet")), bool(_g(args, "verbose"))
    gexts = normalize_exts(_g(args, "gcode_ext") or GCODE_EXTS)
    cexts = normalize_exts(_g(args, "cl_ext") or CL_EXTS)
    ds = DiscoverSettings(gcode_exts=gexts, cl_exts=cexts,
                          recursive=bool(_g(args, "recursive")),
                          cl_output_ext=normalize_exts([_g(args, "cl_output_ext") or ".nc"])[0])
    disc = discover(list(inputs), outdir, ds)
    for p in disc.problems:
        if p.severity == "warning" and quiet:
            continue
        print(p.format(), file=err)
    bs = BatchSettings(jobs=_g(args, "jobs"), executor=executor, scheduler=scheduler,
                       force=bool(_g(args, "force")), incremental=bool(_g(args, "incremental")))
    fp = settings_fingerprint(settings)
    manifest = Manifest(outdir)
    if manifest.problem and not quiet:
        print(f"repost: warning: {manifest.problem}", file=err)
    progress = Progress(err, quiet=quiet, verbose=verbose)
    if post is None:
        from .runner import default_post
        post = default_post()
    if _g(args, "predict", True):
        post = Predicting(post)
    try:
        res = run_batch(disc.jobs, settings, post, batch=bs, progress=progress,
                        manifest=manifest, fingerprint=fp, dask_client=dask_client)
    except ReposError as e:          # e.g. the Dask scheduler cannot be reached
        print(e.format(), file=err)
        return EXIT_USAGE if e.code == Code.INVALID_SETTINGS_VALUE else EXIT_FAILED
    outcomes = [_problem_outcome(p) for p in disc.errors] + res.outcomes
    code = res.exit_code
    if code == EXIT_OK and disc.errors:
        code = EXIT_FAILED
    if res.interrupted:
        done = sum(1 for o in res.outcomes if o.status == "ok")
        print(f"repost: interrupted: {done} of {len(res.outcomes)} files finished; "
              "their outputs are kept, unfinished files have no output", file=err)
    if not quiet:
        print_table(outcomes, out, elapsed_s=res.elapsed_s)
    if report:
        data = report_data(outcomes, settings=settings, fingerprint=fp,
                           problems=[p for p in disc.problems if p.severity == "warning"],
                           elapsed_s=res.elapsed_s, interrupted=res.interrupted, exit_code=code)
        plots = None
        if report.lower().endswith(("html", "htm")):
            from .plots import collect_plots
            from .progress import stage
            with stage(err, f"writing report {report} (plots of the changed programs)...",
                       quiet=quiet):
                plots = collect_plots(outcomes, settings)
        try:
            write_report(report, data, plots)
        except ReposError as e:
            print(e.format(), file=err)
            code = code or EXIT_FAILED
    out.flush()
    return code
