"""``post_file(in_path, out_path, settings) -> PostResult``: the whole single-file post.

read (``postproc.parse.read_program``, streamed) -> ``postproc.runs.group_runs``
-> [``postproc.regen.process`` when ``settings.regen.points != "original"``; with
``jobs > 1`` batches of pieces of runs go to worker processes, :func:`parallel_regen`]
-> dialect emit -> temporary file in the target folder -> ``os.replace`` onto the
target.  An output that fails verification is never written (RP701);
``out_path == "-"`` prints the verified program to stdout.

Verification runs *while writing* (:class:`_Lockstep`): each chunk of output
lines is written to the temporary file and read back by the G-code reader (in
a child process when ``parallel_verify``: :class:`_RemoteOutput`), and compared
in lockstep (:func:`postproc.verify.verify_records`) with the input blocks of
the post's single read, teed after grouping (a run's records are its arrays,
not one per block; grouping is lossless for the verifier: tests/test_pipeline_tee.py).
Memory is bounded by the longest run plus a few chunks, whatever the file length
(docs/performance.md).

Verification tolerances follow from the output resolution ``h`` (half an X/Y/Z
step, in mm): positions ``h``; feed half an F step; path distance ``10 h``
for ``--points original`` (rounded arc centres shift sampled arcs by a few
``h``) and ``tolerance + fit tolerance + 2 h`` after regeneration.
"""

from __future__ import annotations

import os
from collections import deque
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Iterable, Iterator


from .emit.output import AtomicOutput, resolve_target
from .errors import Code, ReposError
from .model import Item, Kind, Run
from .parse.detect import check_input
from .regen.parallel import parallel_regen  # noqa: F401  (moved; importable here)
from .settings_post import PostSettings  # noqa: F401 - declared there, used and re-exported here


@dataclass(frozen=True)
class PostResult:
    in_path: str
    out_path: str
    dialect: str
    lines_in: int
    lines_out: int
    points_in: int
    points_out: int
    runs: int
    max_deviation_mm: float | None
    verified: bool
    report: object = None                    # VerifyReport when verified
    warnings: tuple[str, ...] = ()
    executed: object | None = None           # postproc.budget.check.ExecutedBound
    budget: object | None = None             # postproc.budget.split.Budget (--tolerance split)
    seconds: float = 0.0
    notes: tuple[str, ...] = ()              # e.g. the 5-axis branch's counts
    predicted: object | None = None          # postproc.sim.predicted.Prediction (settings.predict)

    def summary(self) -> str:
        dev = "not verified" if self.max_deviation_mm is None else \
            f"max deviation {self.max_deviation_mm:.6f} mm"
        notes = "".join(f", {n}" for n in self.notes)
        return (f"{self.in_path} -> {self.out_path} ({self.dialect}): lines {self.lines_in} -> "
                f"{self.lines_out}, points {self.points_in} -> {self.points_out}, "
                f"{self.runs} runs{notes}, {dev}, {self.seconds:.2f} s"
                + ("" if self.executed is None else f"; {self.executed.summary()}"))


class _Count:
    """Pass-through counter of blocks, motion points and runs."""

    def __init__(self) -> None:
        self.blocks = self.points = self.runs = 0

    def items_out(self, items: Iterable[Item]) -> Iterator[Item]:
        for it in items:
            if isinstance(it, Run):
                self.runs += 1
                self.points += len(it)
            elif it.kind is not Kind.OTHER:
                self.points += 1
            yield it


def fork(items: Iterable[Item]) -> tuple[Iterator[Item], Iterator[Item]]:
    """Two iterators over one stream, each item dropped as soon as both have taken it.

    ``itertools.tee`` keeps items in cells of 57, which for a stream of whole runs
    can be the whole program (measured: RSS grew with the file length)."""
    src = iter(items)
    queues: tuple[deque, deque] = (deque(), deque())

    def side(mine: deque, other: deque) -> Iterator[Item]:
        while True:
            if mine:
                yield mine.popleft()
                continue
            for it in src:
                other.append(it)
                yield it
                break
            else:
                return

    return side(queues[0], queues[1]), side(queues[1], queues[0])


def _same_file(a: Path, b: Path) -> bool:
    try:
        return a.resolve() == b.resolve() or (b.exists() and os.path.samefile(a, b))
    except OSError:
        return False


def check_dump_dir(folder: str | None) -> None:
    """Create the ``--dump-curves`` folder now (RP504 if it cannot be: a file of
    that name, no permission), not in the middle of the post."""
    if not folder:
        return
    try:
        os.makedirs(folder, exist_ok=True)
        if not os.access(folder, os.W_OK | os.X_OK):
            raise PermissionError(13, "Permission denied")
    except OSError as exc:
        raise ReposError(Code.OUTPUT_NOT_WRITTEN, f"--dump-curves folder cannot be written "
                         f"({exc.strerror or exc})", file=str(folder)) from None


def load_machine(spec: str | None, overrides: tuple[str, ...], *, dialect="",
                 needed: bool = False):
    """The machine profile of a post: :func:`postproc.sim.profiles.resolve_machine`
    (the one default rule, ``Dialect.machine``); ``dialect`` is a Dialect or a
    registered name."""
    from .sim.profiles import resolve_machine

    if isinstance(dialect, str) and dialect:
        from .dialects import get_dialect

        try:
            dialect = get_dialect(dialect)
        except ReposError:
            dialect = None
    return resolve_machine(spec, overrides, dialect=dialect, needed=needed)


from .pipeline_verify import (_LineStream, _Lockstep, _RemoteOutput,  # noqa: F401,E402
                              _read, _verify_while_writing, read_posted, read_posted_lines,
                              verify_error, verify_settings_for)



def _prepare(src: Path, dst: Path | None, settings: PostSettings):
    """Everything checked and resolved before reading: the input, the target (RP503 /
    RP504 before any work), the dialect, the emit settings, the machine profile and
    the tolerance budget (``postproc.budget.post.plan``)."""
    from .budget.post import plan
    from .dialects import get_dialect
    from .verify import check_resolution

    check_input(src)
    if dst is not None:
        if not settings.force and _same_file(src, dst):
            raise ReposError(Code.OUTPUT_EXISTS, "the output is the input file", file=str(dst),
                             hint="choose another -o, or --force to replace the input")
        resolve_target(dst, settings.force)
    check_dump_dir(settings.regen.dump_curves_dir)
    dialect = get_dialect(settings.dialect, settings.dialect_config)
    emit = settings.emit
    if emit.capture is not None and dialect.supports_capture:
        from .dialects.checks import check_capture

        emit = replace(emit, capture=check_capture(dialect, emit.capture))
    if emit.units != "input":           # else when the first block has set the units
        check_resolution(dialect, settings.regen, (emit.units,), settings.dialect_config)
    profile = load_machine(settings.machine, settings.machine_set, dialect=dialect,
                           needed=settings.regen.points != "original")
    if emit.blend_tolerance_mm is None and dialect.blend and profile is not None:
        emit = replace(emit, blend_tolerance_mm=float(profile.corner_tolerance_mm))
    regen, emit, profile, budget = plan(src, settings, dialect, emit, profile)
    return replace(settings, regen=regen), dialect, emit, profile, budget


def _multiaxis(program, profile, settings: PostSettings, dialect):
    """The 5-axis branch (issue 13) when the machine of any ``--points`` (its default
    too, QA-6) has rotary axes: ``pipeline_multiaxis.prepare``; else None."""
    kin_profile = profile
    if kin_profile is None and program.info.format == "apt":
        kin_profile = load_machine(settings.machine, settings.machine_set, dialect=dialect,
                                   needed=True)
    if kin_profile is None or not kin_profile.kinematics.has_rotary:
        return None
    from . import pipeline_multiaxis

    return pipeline_multiaxis.prepare(program, kin_profile, dialect,
                                      tolerance_mm=settings.regen.tolerance_mm)


def _item_stream(program, settings: PostSettings, profile, multi, ls, counts_in: list[int]):
    """read -> group -> [the verifier's fork] -> [regenerate]: the items the dialect emits."""
    from .runs import group_runs

    items: Iterable[Item] = group_runs(program.items, counts=counts_in)
    if multi is not None:       # 5-axis: posted through kinematics, regeneration passes
        items, counts_in[:] = multi.items, multi.counts
    if ls is not None:          # the verifier's copy of the input, as grouped runs
        items, ls.input = fork(items)
    if settings.regen.points != "original" and multi is None:
        if settings.jobs > 1:
            items = parallel_regen(items, settings.regen, profile, settings.jobs)
        else:
            from .regen import process

            items = process(items, settings.regen, profile)
    return items


def post_file(in_path: str | Path, out_path: str | Path, settings: PostSettings) -> PostResult:
    """Post one file (module docstring); raises :class:`ReposError` on any failure."""
    from .budget.split import points_kept

    t0 = time.perf_counter()
    src = Path(in_path)
    dst = Path(out_path) if str(out_path) != "-" else None
    settings, dialect, emit, profile, budget = _prepare(src, dst, settings)
    try:
        return _post_planned(src, dst, out_path, settings, dialect, emit, profile, budget, t0)
    except ReposError as err:
        if err.code != Code.TOLERANCE_EXCEEDED or budget is None or budget.keep_points:
            raise
        kept = points_kept(budget, err.message)
    # the split was judged on the program's first runs; the whole program's regenerated
    # points left T: posted again with the points as programmed (QA-11)
    settings = replace(settings, regen=replace(settings.regen, points="original"))
    return _post_planned(src, dst, out_path, settings, dialect, emit, profile, kept, t0)


def _post_planned(src: Path, dst: Path | None, out_path, settings: PostSettings, dialect, emit,
                  profile, budget, t0: float) -> PostResult:
    """Read, group, regenerate, emit, verify and write one post whose budget is planned."""
    from .budget.post import certify
    from .emit.writer import Emission
    from .verify import check_resolution

    program = _read(src, settings.read)
    multi = _multiaxis(program, profile, settings, dialect)
    executed = None
    with AtomicOutput(dst or "-", newline=dialect.newline, force=settings.force) as out:
        ls = _Lockstep(out) if settings.verify and multi is None else None
        counts_in = [0, 0]          # blocks, motion blocks (counted by group_runs)
        cout = _Count()
        items = _item_stream(program, settings, profile, multi, ls, counts_in)
        # the dialect's own emit (a plugin may override it); plain lines are wrapped
        writer = Emission.of(dialect.emit(program.info, cout.items_out(items), emit),
                             units="inch" if emit.units == "inch" else "mm")
        chunks = writer.chunks()
        report = None
        if multi is not None:
            from . import pipeline_multiaxis

            report = pipeline_multiaxis.write(
                multi, chunks, out, dialect, verify=settings.verify,
                tolerance_mm=settings.regen.tolerance_mm, names=(str(src), str(dst or "<stdout>")))
        elif ls is None:
            out.write_chunks(chunks)
            out.close_temp()
        else:
            report = _verify_while_writing(ls, chunks, src, dst, out, writer, dialect, emit,
                                           settings, program)
            if not report.ok:
                raise verify_error(report, src, "nothing was written; --no-verify skips "
                                                "the check")
            if budget is not None or settings.regen.points != "original":
                executed = certify(src, out.temp_path, settings, emit, profile, report, budget,
                                   slack_mm=_slack_mm(dialect, writer))
        check_resolution(dialect, settings.regen, tuple(getattr(writer, "units_seen", ())),
                         settings.dialect_config)
        out.commit()
    return PostResult(in_path=str(src), out_path=str(out_path), dialect=dialect.name,
                      lines_in=counts_in[0], lines_out=writer.lines_out, points_in=counts_in[1],
                      points_out=writer.points_out, runs=cout.runs,
                      max_deviation_mm=None if report is None else report.max_distance_mm,
                      verified=report is not None, report=report,
                      warnings=tuple(dict.fromkeys(
                          tuple(writer.warnings) + tuple(program.warnings)
                          + ((budget.warning,) if budget and budget.warning else ())
                          + ((executed.warning,) if executed and executed.warning else ()))),
                      executed=executed, budget=budget,
                      seconds=time.perf_counter() - t0,
                      predicted=None if ls is None else ls.predicted,
                      notes=multi.notes(settings.regen.points) if multi is not None else ())


def _slack_mm(dialect, writer) -> float:
    """Rounding of any posted point: the half-diagonal of the coarsest unit written."""
    units = tuple(getattr(writer, "units_seen", ())) or ("mm",)
    return 3 ** 0.5 * max(dialect.resolution_mm(u) for u in units)
