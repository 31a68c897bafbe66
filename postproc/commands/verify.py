"""``repost verify IN OUT``: prove that OUT does what IN does.

Reads both programs (streamed) and runs :func:`postproc.verify.verify_programs`:
non-motion events, rapids, canned cycles, feeds along the path and the
symmetric Hausdorff distance of the feed paths.  Prints each check and exits
0 when all pass, 1 when one fails (or a file cannot be read), 2 on usage errors.

The default tolerances are what ``repost`` guarantees for its own output in
OUT's dialect (:func:`default_settings`): path ``E + fit tolerance + min(2 h, E/2)``
with the post's defaults (the bound of ``--points corner-aware``; an original-points
post stays within it), positions ``h``, feeds half an F step, where ``h`` is half
an output step of OUT's dialect in its coarser unit system.  A failure prints the
largest distance found and where (a line of each file), then RP701 located at the
first differing block of IN.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

HELP = "check that a posted program matches its input (events, rapids, feeds, path)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from ..parse.formats import format_names

    parser.add_argument("input", metavar="IN", help="the original program")
    parser.add_argument("output", metavar="OUT", help="the posted program")
    parser.add_argument("--tolerance", type=float, default=None, metavar="MM",
                        help="largest allowed path distance (default: what repost guarantees "
                             "for OUT's dialect, 0.011 mm + rounding)")
    parser.add_argument("--position-tolerance", type=float, default=None, metavar="MM",
                        help="rapid end points and event positions (default: 0.001 mm or "
                             "OUT's rounding, the larger)")
    parser.add_argument("--feed-tolerance", type=float, default=None, metavar="MM_MIN",
                        help="feed rates (default: 0.01 mm/min or half OUT's F step)")
    parser.add_argument("--ignore", action="append", default=[], metavar="KIND",
                        help="leave an event kind out of the comparison (repeatable), "
                             "e.g. comment, smoothing")
    parser.add_argument("--ignore-code", action="append", default=[], metavar="CODE",
                        help="leave G/M code events out (repeatable), e.g. G64")
    parser.add_argument("--machine", default=None, metavar="NAME|FILE",
                        help="machine profile: with [kinematics] rotary axes, a 5-axis CL input "
                             "is checked through them (docs/kinematics.md)")
    parser.add_argument("--machine-set", action="append", default=[], metavar="KEY=VALUE",
                        help="override a machine profile key (kinematics.KEY too)")
    parser.add_argument("--capture-codes", default="G237,G238", metavar="CODES",
                        help="capture blocks of OUT left out before reading it "
                             "(default G237,G238, GNC62; '' for none)")
    for side in ("input", "output"):
        parser.add_argument(f"--{side}-format", choices=("auto", *format_names()),
                            default="auto", help=f"format of {side.upper()[:3]}")
        parser.add_argument(f"--{side}-dialect", default="auto", metavar="NAME",
                            help=f"G-code dialect of {side.upper()[:3]}")


def default_settings(dialect) -> dict:
    """The tolerances ``repost`` itself verifies a default post into ``dialect`` with, in
    the coarser of mm and inch output (``postproc.pipeline.verify_settings_for``)."""
    from ..regen.settings import RegenSettings
    from ..verify import path_limit_mm

    regen = RegenSettings(points="corner-aware")
    dist = max(path_limit_mm(dialect, regen, u) for u in ("mm", "inch"))
    pos = max(dialect.resolution_mm(u) for u in ("mm", "inch")) * 1.001 + 1e-9
    feed = max(10.0 ** -dialect.number_format("F", u).decimals * (25.4 if u == "inch" else 1.0)
               for u in ("mm", "inch")) / 2 * 1.001 + 1e-9
    return {"max_distance_mm": dist, "position_tolerance_mm": max(pos, 0.001),
            "feed_tolerance_mm_min": max(feed, 0.01)}


def _source_rules(a, args) -> dict:
    """What a post of a non-G-code input (APT/CL, curve file) writes on its own, as the
    post's own check treats it (``postproc.pipeline.verify_settings_for``): the preamble's
    modal codes and the G98/G99 of APT cycles are not differences."""
    from ..parse.formats import gcode_text

    kinds = ["program_number", *args.ignore]
    codes = list(args.ignore_code)
    if not gcode_text(a.info.format):
        kinds += ["units", "distance", "plane", "feed_mode"]
        codes += ["G98", "G99"]
    return {"ignore_kinds": tuple(kinds), "ignore_codes": tuple(codes)}


def _end_code(path, fmt: str, dialect: str) -> str | None:
    """The code of the last program end of ``path`` (None: it has none)."""
    from ..parse import read_program
    from ..parse.settings import ReadSettings

    code = None
    for item in read_program(path, ReadSettings(format=fmt, input_dialect=dialect)).items:
        for e in getattr(item, "events", ()):
            if e.kind == "program_end":
                code = e.code
    return code


def _added_end(args) -> str:
    """The end code a post adds to an input without one, canonical ('' when IN ends
    itself or OUT has none).  Both files are read once more for it (their items are
    streams the comparison consumes)."""
    from ..parse.gcode_codes import canon

    if _end_code(args.input, args.input_format, args.input_dialect) is not None:
        return ""
    code = _end_code(args.output, args.output_format, args.output_dialect)
    return "" if not code else " ".join(canon(w) for w in code.split())


def _blend_groups(path, fmt: str, dialect: str, codes: frozenset) -> list:
    """The event-group keys of the lone blend blocks (``codes``, e.g. ``G64``) before the
    first move of ``path``."""
    from ..parse import read_program
    from ..parse.settings import ReadSettings
    from ..verify.records import event_key

    out = []
    for item in read_program(path, ReadSettings(format=fmt, input_dialect=dialect)).items:
        if getattr(item, "is_motion", False):
            break
        events = getattr(item, "events", ())
        if len(events) == 1 and events[0].kind == "gcode" and events[0].code.upper() in codes:
            out.append((event_key(events[0], frozenset(), frozenset()),))
    return out


def _added_blend(args, limit_mm: float) -> tuple:
    """The blend block a post writes (LinuxCNC ``G64 P``, ``Writer._blend``), as the post's
    own check expects it (``verify_settings_for``'s ``added_groups``): OUT's first lone
    blend block before its first move, when IN has no block equal to it there and its
    tolerance words are within the path limit (a post never writes a larger one)."""
    import re

    from ..dialects import available, get_dialect

    codes = frozenset(get_dialect(n).blend.split()[0].upper() for n, _ in available()
                      if get_dialect(n).blend)
    if not codes:
        return ()
    theirs = _blend_groups(args.output, args.output_format, args.output_dialect, codes)
    if not theirs or theirs[0] in _blend_groups(args.input, args.input_format,
                                                 args.input_dialect, codes):
        return ()
    words = [float(v) for v in re.findall(r"[PQ]\s*([-+]?(?:\d+\.?\d*|\.\d+))", theirs[0][0][1])]
    return (theirs[0],) if all(0 <= v <= limit_mm for v in words) else ()


def _dialect_of(name):
    from ..dialects import get_dialect
    from ..errors import ReposError

    try:
        return get_dialect(name if isinstance(name, str) else name.name)
    except (ReposError, AttributeError):
        return get_dialect("rs274")


def run(args: argparse.Namespace) -> int:
    from ..errors import ReposError
    from ..parse import read_program
    from ..parse.settings import ReadSettings
    from ..pipeline import verify_error
    from ..verify import VerifySettings, verify_programs

    for name, v in (("--tolerance", args.tolerance), ("--position-tolerance",
                    args.position_tolerance), ("--feed-tolerance", args.feed_tolerance)):
        if v is not None and not v > 0:
            print(f"repost verify: error: {name} must be positive", file=sys.stderr)
            return 2
    # tilted APT CIRCLE/ arcs are linearised by the reader within E (docs/input-apt.md);
    # E defaults to the post's (RegenSettings.tolerance_mm, declared once)
    from ..regen.settings import RegenSettings

    chord_mm = RegenSettings.tolerance_mm if args.tolerance is None else args.tolerance
    try:
        if args.machine is not None:       # 5-axis: forward kinematics of OUT vs the CL points
            from ..pipeline_multiaxis import verify_files

            report = verify_files(args.input, args.output, machine=args.machine,
                                  machine_set=args.machine_set, output_dialect=args.output_dialect,
                                  tolerance_mm=chord_mm,
                                  read_settings=ReadSettings(format=args.input_format,
                                                             input_dialect=args.input_dialect,
                                                             arc_chord_tol_mm=chord_mm))
            if report is not None:
                print(f"verify {args.input} -> {args.output} (5-axis, {args.machine})")
                print(report.format())
                return 0 if report.ok else 1
        a = read_program(args.input, ReadSettings(format=args.input_format,
                                                  input_dialect=args.input_dialect,
                                                  arc_chord_tol_mm=chord_mm))
        codes = {c.strip() for c in args.capture_codes.split(",") if c.strip()}
        if codes and args.output_format in ("auto", "gcode"):
            from ..pipeline import read_posted

            b = read_posted(Path(args.output), args.output_dialect, codes)
        else:
            b = read_program(args.output, ReadSettings(format=args.output_format,
                                                       input_dialect=args.output_dialect))
        limits = default_settings(_dialect_of(b.info.dialect))
        for key, v in (("max_distance_mm", args.tolerance),
                       ("position_tolerance_mm", args.position_tolerance),
                       ("feed_tolerance_mm_min", args.feed_tolerance)):
            if v is not None:
                limits[key] = v
        settings = VerifySettings(**limits, **_source_rules(a, args),
                                  added_end_code=_added_end(args),
                                  added_groups=_added_blend(args, limits["max_distance_mm"]))
        report = verify_programs(a, b, settings)
    except ReposError as err:
        print(err.format(), file=sys.stderr)
        return 1
    print(f"verify {args.input} -> {args.output}")
    print(report.format())
    if not report.ok:
        lb = report.failures()[0].lines[1]
        print(verify_error(report, args.input, f"first difference in {args.output} at line "
                                               f"{lb}" if lb else f"compare with {args.output}"
                           ).format(), file=sys.stderr)
    return 0 if report.ok else 1
