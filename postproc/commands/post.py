"""``repost IN --dialect NAME -o OUT``: post one program (the default command).

Several inputs, a folder or a glob with ``-o OUTDIR`` run the batch mode
(``postproc.batch``).  Exit status: 0 ok, 1 the input could not be posted (a
located error is printed), 2 command-line usage error.  A short summary goes
to stderr (lines, points, runs, max deviation); see docs/cli.md.

``--jobs N`` (defined with the batch options): in batch mode it runs N files at
once; for a single file it spreads groups of pieces of runs over N worker processes for
regeneration (``postproc.pipeline.parallel_regen``; order preserved).  With
``--points original`` there is nothing to regenerate and it has no effect.
"""

from __future__ import annotations

import argparse
import os
import sys
from ..errors import Code

HELP = "post a program into a controller dialect (the default command)"

POINTS = ("original", "iso-chord", "corner-aware")


def _positive(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not v > 0 or v != v or v == float("inf"):
        raise argparse.ArgumentTypeError(f"must be a positive number, not {text}")
    return v


def _program_number(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if v < 1:
        raise argparse.ArgumentTypeError("program numbers start at 1 (O0 is never written)")
    return v


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from ..parse.formats import format_names

    parser.add_argument("inputs", nargs="+", metavar="IN", help="input program(s)")
    parser.add_argument("-o", "--output", metavar="OUT", default=None,
                        help="output file, '-' for stdout (a folder in batch mode)")
    parser.add_argument("--dialect", default="rs274", metavar="NAME",
                        help="output dialect (see `repost dialects`; default rs274)")
    parser.add_argument("--dialect-config", metavar="FILE", default=None,
                        help="TOML file overriding dialect settings (docs/dialects.md)")
    parser.add_argument("--force", action="store_true",
                        help="overwrite an existing output (or the input)")
    parser.add_argument("--no-verify", action="store_true",
                        help="skip the self-verification of the output")
    g = parser.add_argument_group("input")
    g.add_argument("--input-format", choices=("auto", *format_names()), default="auto",
                   help="input format (default: detected by content)")
    g.add_argument("--input-dialect", default="auto", metavar="NAME",
                   help="input dialect: auto, rs274, fanuc, gnc62, linuxcnc (G-code); apt, nx (CL)")
    g.add_argument("--apt-msys", choices=("auto", "apply", "keep"), default="auto",
                   help="APT MSYS/: auto (default: apply, but keep a Z-flipping frame of a file "
                        "whose tool vectors are all (0,0,1)), apply the transform to the program "
                        "frame, or keep CL coordinates as written (post NX CLSF in its MCS)")
    g = parser.add_argument_group("CL points")
    g.add_argument("--points", choices=POINTS, default="original",
                   help="original keeps every CL point (pure re-post)")
    g.add_argument("--tolerance", type=_positive, default=0.01, metavar="MM",
                   help="bound on the executed path's distance from the input: CL deviation + "
                        "controller blending (default 0.01 mm; docs/method.md section 7)")
    g.add_argument("--cl-tolerance", type=_positive, default=None, metavar="MM",
                   help="chord tolerance of the regenerated CL points alone (the old "
                        "--tolerance; the blend tolerance is then not budgeted)")
    g.add_argument("--fit-tolerance", type=_positive, default=0.001, metavar="MM",
                   help="refit tolerance (default 0.001 mm)")
    g.add_argument("--corner-angle", type=_positive, default=None, metavar="DEG",
                   help="corner detection angle (default: the regeneration stage's)")
    g.add_argument("--weight", type=float, default=0.5, help="objective weight w (default 0.5)")
    g.add_argument("--objective", default="auto", help="corner-aware objective (default auto)")
    g.add_argument("--judge", choices=("context", "alone"), default="context",
                   help="objective auto judges each piece between its neighbouring moves "
                        "(context, default) or rest to rest (alone: faster to compute)")
    g.add_argument("--no-fast-path", dest="fast_path", action="store_false", default=True,
                   help="refit every piece, also those predicted within 0.5%% of the "
                        "straight-line bound (slower to post)")
    g.add_argument("--max-segment", type=_positive, default=None, metavar="MM",
                   help="longest regenerated segment")
    g.add_argument("--dump-curves", metavar="DIR", default=None,
                   help="write the refit curves to DIR")
    g = parser.add_argument_group("machine")
    g.add_argument("--machine", metavar="NAME|FILE", default=None,
                   help="machine profile (built-in name or TOML file)")
    g.add_argument("--machine-set", action="append", default=[], metavar="KEY=VALUE",
                   help="override one machine profile value (repeatable)")
    g = parser.add_argument_group("output")
    g.add_argument("--units", choices=("input", "mm", "inch"), default="input",
                   help="output units (default: keep the input's)")
    g.add_argument("--program-number", type=_program_number, default=None, metavar="N",
                   help="program number (dialects with an O line; overrides the input's)")
    g.add_argument("--block-numbers", dest="block_numbers", action="store_true", default=None,
                   help="write N numbers")
    g.add_argument("--no-block-numbers", dest="block_numbers", action="store_false",
                   help="do not write N numbers")
    g.add_argument("--smoothing", action="store_true",
                   help="switch the dialect's smoothing mode on around cutting (per tool)")
    g.add_argument("--capture", metavar="WORDS", default=None,
                   help='data-capture words, e.g. "A3 D576 C2" (gnc62: G237 ... / G238)')
    g.add_argument("--capture-scope", choices=("program", "tool", "run"), default="program",
                   help="one capture per program, per tool or per cutting run")
    g.add_argument("--blend-tolerance", type=_positive, default=None, metavar="MM",
                   help="path blending tolerance (linuxcnc G64 P; default: machine profile)")
    try:
        from ..batch.command import add_batch_arguments
    except ImportError:  # pragma: no cover - batch package absent
        return
    add_batch_arguments(parser)


def build_settings(args: argparse.Namespace):
    """:class:`~postproc.pipeline.PostSettings` from the parsed options."""
    from ..emit.settings import EmitSettings
    from ..parse.settings import ReadSettings
    from ..pipeline import PostSettings
    from ..regen.cache import default_cache_dir
    from ..regen.settings import RegenSettings

    machine_set = tuple(getattr(args, "machine_overrides", None) or ()) + tuple(args.machine_set)
    config = args.dialect_config
    overrides = getattr(args, "dialect_overrides", None)
    if overrides and not config:
        config = dict(overrides)
    return PostSettings(
        dialect=args.dialect,
        dialect_config=config,
        read=ReadSettings(format=args.input_format, input_dialect=args.input_dialect,
                          apt_msys=args.apt_msys,
                          arc_chord_tol_mm=args.cl_tolerance or args.tolerance),
        emit=EmitSettings(program_number=args.program_number, block_numbers=args.block_numbers,
                          units=args.units, smoothing=args.smoothing, capture=args.capture,
                          capture_scope=args.capture_scope,
                          blend_tolerance_mm=args.blend_tolerance),
        regen=RegenSettings(points=args.points,
                            tolerance_mm=args.cl_tolerance or args.tolerance,
                            fit_tolerance_mm=args.fit_tolerance,
                            corner_angle_deg=args.corner_angle, objective=args.objective,
                            weight=args.weight, max_segment_mm=args.max_segment,
                            dump_curves_dir=args.dump_curves,
                            judge=getattr(args, "judge", "context"),
                            fast_path=getattr(args, "fast_path", True),
                            cache_dir=default_cache_dir()),
        verify=not args.no_verify,
        force=args.force,
        machine=args.machine,
        machine_set=tuple(str(s) for s in machine_set),
        jobs=max(1, int(getattr(args, "jobs", None) or 1)),
        tolerance_mm=None if getattr(args, "cl_tolerance", None) else args.tolerance,
    )


def check_usage(args: argparse.Namespace, batch: bool) -> str | None:
    """What makes this command line unusable (an unknown dialect, capture words the
    dialect does not have, a report without batch mode), as the message of a usage
    error (exit 2), or None."""
    from ..dialects import get_dialect
    from ..errors import ReposError

    try:
        dialect = get_dialect(args.dialect, args.dialect_config)
    except ReposError as err:
        if err.code != Code.UNKNOWN_DIALECT:
            raise
        return f"{err.message}" + (f" ({err.hint})" if err.hint else "")
    if args.capture is not None and dialect.supports_capture:
        from ..dialects.checks import check_capture

        try:
            check_capture(dialect, args.capture)
        except ReposError as err:
            return f"{err.message}" + (f"\n  hint: {err.hint}" if err.hint else "")
    if getattr(args, "report", None) and not batch:
        return ("--report is a batch summary (several inputs, a folder, or -o OUTDIR/); "
                f"for one file: repost {args.inputs[0]} -o OUTDIR/ --report REPORT.json")
    if args.inputs.count("-") and len(args.inputs) > 1:
        return "- (standard input) must be the only input"
    return None


def _spool_stdin(folder: str) -> str:
    """Standard input copied to ``folder``/stdin.nc (the post and the prediction
    read the input more than once)."""
    import shutil

    path = f"{folder}/stdin.nc"
    with open(path, "wb") as fh:
        shutil.copyfileobj(getattr(sys.stdin, "buffer", sys.stdin), fh)
    return path


def _post_one(args: argparse.Namespace, settings):
    """Post ``args.inputs[0]`` (``-``: standard input) to ``args.output`` (``-``:
    standard output); returns ``(result, lines)``, ``lines`` the prediction to print
    (:func:`_prediction`).  With ``-o -`` (or a device or FIFO) the program is posted to a
    private temporary file first, so the prediction can read it (printed on stderr, after
    the program)."""
    from dataclasses import replace

    from ..emit.output import place, private_dir, resolve_target
    from ..errors import ReposError, about_input
    from ..pipeline import post_file

    predict = getattr(args, "predict", True) and not getattr(args, "quiet", False)
    with private_dir() as tmp:
        src = _spool_stdin(tmp) if args.inputs[0] == "-" else args.inputs[0]
        out = f"{tmp}/stdout.nc" if _streamed(args.output) and predict else args.output
        try:
            if out != args.output and args.output != "-":
                resolve_target(args.output, getattr(args, "force", False))  # RP503 unforced
            result = post_file(src, out, settings)
            if out != args.output:
                place(out, resolve_target(args.output, True), True)
        except ReposError as err:
            private = {src: "<stdin>"} if src != args.inputs[0] else {}
            if out != args.output:
                private[out] = "<stdout>"
            err = about_input(err, src, (args.output, out))
            raise _public_names(err, private) from None
        lines = _prediction(src, out, settings, result) if predict else []
        shown = {"in_path": "<stdin>" if src != args.inputs[0] else result.in_path,
                 "out_path": args.output}
        return replace(result, **shown), lines


def _streamed(output: str) -> bool:
    """``-`` (stdout), a character device or a FIFO: an output that cannot be read back."""
    import stat

    if output == "-":
        return True
    try:
        mode = os.stat(output).st_mode
    except OSError:
        return False
    return stat.S_ISCHR(mode) or stat.S_ISFIFO(mode)


def _public_names(err, names: dict[str, str]):
    """``err`` with a private temporary's path replaced by what the user named."""
    from ..errors import ReposError

    shown = names.get(err.file)
    if shown is None or shown == err.file:
        return err
    loc = err.location
    return ReposError(err.code, err.message, file=shown, line=loc.line, col=loc.col,
                      source_line=loc.source_line, hint=err.hint)


def _prediction(src: str, out: str, settings, result) -> list[str]:
    """The lines after the summary: the motion model's predicted machining time of
    ``src`` and the posted ``out``, and why it saved what it saved."""
    if getattr(result, "notes", ()) and result.notes[0].startswith("5-axis"):
        return ["predicted machining time: not computed for a 5-axis post (the motion "
                "model has no rotary axes)"]
    from ..batch.predict import explain_saving, predict_times

    times = predict_times(src, out, settings)
    if times is None:
        return ["predicted machining time: not computed (program too large or not timeable; "
                "run 'repost compare IN OUT')"]
    before, after = times
    saving = 100.0 * (before - after) / before if before > 0 else 0.0
    saving = 0.0 if abs(saving) < 0.005 else saving
    return [f"predicted machining time {before:.3f} s -> {after:.3f} s ({saving:+.2f} % "
            "saved; motion model, docs/motion-model.md)",
            explain_saving(src, out, settings, result, saving)]


def run(args: argparse.Namespace) -> int:
    from ..errors import ReposError, escape_text

    try:
        settings = build_settings(args)
        from ..batch.command import is_batch, run_batch_command

        batch = is_batch(args.inputs, args.output) and "-" not in args.inputs
        usage = check_usage(args, batch)
        if usage is not None:
            print(f"repost: error: {usage}", file=sys.stderr)
            return 2
        if batch:
            from dataclasses import replace  # batch: files in parallel, not runs / reads

            return run_batch_command(args.inputs, args.output,
                                     replace(settings, jobs=1, parallel_verify=False), args)
        if args.output is None:
            print("repost: error: -o OUT is required (use -o - for stdout)", file=sys.stderr)
            return 2
        result, prediction = _post_one(args, settings)
    except ReposError as err:
        print(err.format(), file=sys.stderr)
        return 1
    if not getattr(args, "quiet", False):
        for w in result.warnings:
            print(f"repost: warning: {escape_text(str(w))}", file=sys.stderr)
        print(f"repost: {escape_text(result.summary())}", file=sys.stderr)
        for line in prediction:
            print(f"repost: {line}", file=sys.stderr)
    return 0
