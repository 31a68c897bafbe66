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
from dataclasses import replace

from ..errors import Code

HELP = "post a program into a controller dialect (the default command)"

def _own_options() -> dict:
    """The options of the post command that no settings dataclass carries (declared here,
    once; built when the parser is, so ``repost --help`` does not import the schema)."""
    from ..settings import Setting

    return {
        "output": Setting(None, "output file, '-' for stdout (a folder in batch mode)",
                          flag="--output", short="-o", metavar="OUT", name="output", type=str),
        "cl_tolerance": Setting(
            None, "chord tolerance of the regenerated CL points alone (the old --tolerance; "
            "the blend tolerance is then not budgeted)", flag="--cl-tolerance", metavar="MM",
            gt=0, name="cl_tolerance", type=float | None),
    }


#: (argument group, settings class, the settings it offers as options), in --help order
_GROUPS = (
    (None, "PostSettings", ("dialect", "dialect_config", "force", "verify")),
    ("input", "ReadSettings", ("format", "input_dialect", "apt_msys")),
    ("CL points", "RegenSettings", ("points", "tolerance_mm", "cl_tolerance",
                                    "fit_tolerance_mm", "corner_angle_deg", "weight",
                                    "objective", "judge", "fast_path", "max_segment_mm",
                                    "dump_curves_dir")),
    ("machine", "PostSettings", ("machine", "machine_set")),
    ("output", "EmitSettings", ("units", "program_number", "block_numbers", "smoothing",
                                "capture", "capture_scope", "blend_tolerance_mm")),
)


def _classes() -> dict[str, type]:
    from ..emit.settings import EmitSettings
    from ..parse.settings import ReadSettings
    from ..settings_post import PostSettings
    from ..regen.settings import RegenSettings

    return {"PostSettings": PostSettings, "ReadSettings": ReadSettings,
            "RegenSettings": RegenSettings, "EmitSettings": EmitSettings}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The post options, each derived from its declaration (``postproc.settings``)."""
    from ..settings import declared
    from .parser import add_settings

    classes, own = _classes(), _own_options()
    parser.add_argument("inputs", nargs="+", metavar="IN", help="input program(s)")
    add_settings(parser, own, ("output",))
    for title, cls, names in _GROUPS:
        group = parser.add_argument_group(title) if title else None
        add_settings(parser, {**declared(classes[cls]), **own}, names, group)
    try:
        from ..batch.command import add_batch_arguments
    except ImportError:  # pragma: no cover - batch package absent
        return
    add_batch_arguments(parser)


def _values(cls: type, args: argparse.Namespace, **changes):
    """An instance of settings ``cls`` from the options it declares (the rest: defaults)."""
    from ..settings import declared

    kw = {n: getattr(args, s.option_dest) for n, s in declared(cls).items()
          if s.flag and hasattr(args, s.option_dest)}
    return cls(**{**kw, **changes})


def build_settings(args: argparse.Namespace):
    """:class:`~postproc.pipeline.PostSettings` from the parsed options."""
    from ..regen.cache import default_cache_dir

    classes = _classes()
    chord_mm = args.cl_tolerance or args.tolerance
    config = args.dialect_config
    overrides = getattr(args, "dialect_overrides", None)
    if overrides and not config:
        config = dict(overrides)
    return _values(
        classes["PostSettings"], args,
        dialect_config=config,
        read=_values(classes["ReadSettings"], args, arc_chord_tol_mm=chord_mm),
        emit=_values(classes["EmitSettings"], args),
        regen=_values(classes["RegenSettings"], args, tolerance_mm=chord_mm,
                      cache_dir=default_cache_dir()),
        machine_set=tuple(args.machine_set),
        jobs=max(1, int(getattr(args, "jobs", None) or 1)),
        tolerance_mm=None if args.cl_tolerance else args.tolerance,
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
    if getattr(args, "machine", None):
        from ..sim.profiles import load_profile

        try:
            load_profile(args.machine, ())
        except ReposError as err:
            if err.code != Code.UNKNOWN_MACHINE_PROFILE:
                raise                      # a profile file's own errors are located (exit 1)
            return f"{err.message}" + (f" ({err.hint})" if err.hint else "")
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

    from ..emit.output import place, private_dir, resolve_target
    from ..errors import ReposError, about_input
    from ..batch.predict import predict_mode, with_predict
    from ..pipeline import post_file

    predict = getattr(args, "predict", True) and not getattr(args, "quiet", False)
    with private_dir() as tmp:
        src = _spool_stdin(tmp) if args.inputs[0] == "-" else args.inputs[0]
        out = f"{tmp}/stdout.nc" if _streamed(args.output) and predict else args.output
        try:   # with predict, the post times input and output while it verifies
            if out != args.output and args.output != "-":
                resolve_target(args.output, getattr(args, "force", False))  # RP503 unforced
            result = post_file(src, out, with_predict(settings, predict_mode(settings, True))
                               if predict else settings)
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
    from ..batch.predict import explain_saving, post_times

    times = post_times(result, src, out, settings)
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
            # batch: files in parallel, not runs / reads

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
