"""Run a batch: every job through a per-file post function, in worker processes.

``run_batch(jobs, settings, post=post_file, batch=BatchSettings(...))``

* Each job is posted to a temporary file in the output's folder
  (``.NAME.repost-tmp-PID-N.EXT``), fsync'ed, then linked (no ``--force``) or
  renamed (``--force``) onto the output path, so an output appears whole or
  not at all -- also when a worker is killed or the disk fills up.  Temporary
  files of a batch that was killed are removed by the next batch writing to
  the same folder (their PID is no longer alive).
* One bad file never stops the others: a :class:`ReposError` becomes a failed
  outcome with its located error; an OS error (ENOSPC, EACCES) becomes RP504;
  anything else (a bug) becomes RP610 naming the exception.  A worker process
  that dies (signal, out of memory) is retried once alone; dying again fails
  that file with RP610.
* Several files always run in worker processes (``--jobs 1``: one worker), so
  a file that crashes or exhausts its process cannot take the batch down.
* Ctrl-C: workers ignore SIGINT; the parent terminates them, removes their
  temporary files, marks unfinished files ``interrupted`` and returns -- the
  finished outputs stay.  :attr:`BatchResult.exit_code` is then 130.
"""

from __future__ import annotations

import errno
import os
import signal
import time
from collections import deque
from dataclasses import dataclass, field
from typing import Any, Callable, Iterable, Iterator

from ..emit.output import clean_stale_temps, forget_temp, install_signal_cleanup, \
    place, register_temp, resolve_target, temp_prefix
from ..errors import about_input, Code, ReposError
from .discover import Job
from .outcome import FAILED, INTERRUPTED, OK, SKIPPED, FileOutcome, error_dict, failed, \
    stats_from_result, warnings_from_result

PostFn = Callable[[str, str, Any], Any]

EXECUTORS = ("local", "dask")


@dataclass(frozen=True)
class BatchSettings:
    """How a batch runs (not what it produces: that is the post settings)."""

    jobs: int | None = None             # worker processes; None: os.cpu_count()
    executor: str = "local"             # local | dask
    scheduler: str | None = None        # dask scheduler address (tcp://host:8786)
    force: bool = False                 # replace existing outputs
    incremental: bool = False           # skip up-to-date outputs (postproc.batch.incremental)

    def workers(self) -> int:
        return max(1, self.jobs if self.jobs else (os.cpu_count() or 1))


@dataclass
class BatchResult:
    outcomes: list[FileOutcome] = field(default_factory=list)
    interrupted: bool = False
    elapsed_s: float = 0.0

    def count(self, status: str) -> int:
        return sum(1 for o in self.outcomes if o.status == status)

    @property
    def exit_code(self) -> int:
        if self.interrupted:
            return 130
        return 1 if any(o.status == FAILED for o in self.outcomes) else 0


# -- one file (runs in the worker) ----------------------------------------

def temp_path(out_path: str, index: int, pid: int | None = None) -> str:
    """``.NAME.repost-tmp-PID-N.EXT`` next to the output (``postproc.emit.output``'s
    pattern, so :func:`clean_stale_temps` knows it)."""
    d, name = os.path.split(out_path)
    stem, ext = os.path.splitext(name)
    return os.path.join(d, f"{temp_prefix(stem, pid)}{index}{ext}")


def _same_file(a: str, b: str) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return os.path.abspath(a) == os.path.abspath(b)


def _commit(tmp: str, out: str, force: bool) -> None:
    """Make ``tmp`` the output atomically (fsync first; an exclusive link without
    force, so an output that appeared meanwhile is never clobber;
    ``postproc.emit.output.place``)."""
    fd = os.open(tmp, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)
    place(tmp, resolve_target(out, force), force)
    try:
        os.unlink(tmp)                 # written through a device: the temporary stays
    except FileNotFoundError:
        pass


def _public(err: ReposError, job: Job) -> ReposError:
    """Name the output, not its temporary file, in an error about the output."""
    if ".repost-tmp-" not in os.path.basename(err.file):
        return err
    loc = err.location
    return ReposError(err.code, err.message, file=f"{job.out_path} (output)", line=loc.line,
                      col=loc.col, source_line=loc.source_line, hint=err.hint)


def run_job(post: PostFn, job: Job, tmp: str, settings: Any, force: bool) -> FileOutcome:
    """Post one file to ``tmp`` and move it onto ``job.out_path``; never raises
    except on KeyboardInterrupt (the temporary file is removed first)."""
    t0 = time.perf_counter()
    register_temp(tmp)
    try:
        if os.path.lexists(job.out_path) and _same_file(job.in_path, job.out_path):
            raise ReposError(Code.OUTPUT_EXISTS, "output is the input file", file=job.out_path,
                             hint="choose another output folder")
        if not force and os.path.lexists(job.out_path):
            raise ReposError(Code.OUTPUT_EXISTS, f"output {job.out_path} already exists", file=job.out_path,
                             hint="use --force to replace it")
        os.makedirs(os.path.dirname(job.out_path) or ".", exist_ok=True)
        result = post(job.in_path, tmp, settings)
        if not os.path.exists(tmp):
            raise ReposError(Code.OUTPUT_NOT_WRITTEN, "the post step wrote no output", file=job.out_path)
        _commit(tmp, job.out_path, force)
        stats = stats_from_result(result)
        if getattr(getattr(settings, "regen", None), "points", None) == "original":
            stats["runs_refit"] = 0          # a pure re-post refits nothing
        return FileOutcome(job.in_path, job.out_path, job.rel, OK, stats=stats,
                           elapsed_s=time.perf_counter() - t0, size_bytes=job.size_bytes,
                           warnings=warnings_from_result(result))
    except ReposError as err:
        err = about_input(err, job.in_path, (tmp, job.out_path))
        return failed(job, _public(err.located(file=job.in_path), job), time.perf_counter() - t0)
    except OSError as exc:
        where = exc.filename if isinstance(exc.filename, str) else job.out_path
        err = ReposError(Code.OUTPUT_NOT_WRITTEN, f"output could not be written: {exc.strerror or exc}",
                         file=where, hint="disk full?" if exc.errno == errno.ENOSPC else None)
        return failed(job, err, time.perf_counter() - t0)
    except MemoryError:
        return failed(job, ReposError(Code.BATCH_WORKER_FAILED, "out of memory while posting this file",
                                      file=job.in_path), time.perf_counter() - t0)
    except Exception as exc:  # noqa: BLE001 - a bug must not stop the other files
        err = ReposError(Code.BATCH_WORKER_FAILED, f"internal error {type(exc).__name__}: {exc}", file=job.in_path,
                         hint="this is a repost bug; please report it with the input file")
        return failed(job, err, time.perf_counter() - t0)
    finally:
        forget_temp(tmp)
        try:
            os.unlink(tmp)
        except OSError:
            pass


# -- executors ----------------------------------------------------------

Task = tuple[int, Job, str]             # (index, job, temporary path)


def _worker_init() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)   # the parent handles Ctrl-C
    install_signal_cleanup(exit_process=True)      # SIGTERM (stopped): temporaries go


def _serial(post: PostFn, tasks: list[Task], settings: Any, force: bool
            ) -> Iterator[tuple[int, FileOutcome]]:
    for i, job, tmp in tasks:
        yield i, run_job(post, job, tmp, settings, force)


class _Pool:
    """A process pool that survives dying workers and stops on Ctrl-C."""

    def __init__(self, n: int):
        self.n = n
        self.pool = None

    def _new(self):
        from concurrent.futures import ProcessPoolExecutor
        self.pool = ProcessPoolExecutor(max_workers=self.n, initializer=_worker_init)

    def run(self, post: PostFn, tasks: list[Task], settings: Any, force: bool,
            tick: Callable[[list[Job]], None] | None = None) -> Iterator[tuple[int, FileOutcome]]:
        from concurrent.futures import FIRST_COMPLETED, wait
        from concurrent.futures.process import BrokenProcessPool

        # largest files first (LPT scheduling): a big file started last would
        # otherwise leave the other workers idle at the end
        queue: deque[Task] = deque(sorted(tasks, key=lambda t: -t[1].size_bytes))
        suspects: deque[Task] = deque()     # ran when a worker died: retried alone
        existed = {t[0]: os.path.lexists(t[1].out_path) for t in tasks}
        ours: set[int] = set()    # committed before its result was lost: replace on retry
        self._new()
        running: dict[Any, Task] = {}
        try:
            while queue or suspects or running:
                limit = 1 if suspects else self.n
                src = suspects if suspects else queue
                while src and len(running) < limit:
                    t = src.popleft()
                    running[self.pool.submit(run_job, post, t[1], t[2], settings,
                                             force or t[0] in ours)] = t
                done, _ = wait(list(running), timeout=0.5, return_when=FIRST_COMPLETED)
                if not done:
                    if tick is not None:         # redraw the progress (elapsed, ETA, workers)
                        tick([t[1] for t in running.values()])
                    continue
                broken: list[Task] = []
                for fut in done:
                    t = running.pop(fut)
                    try:
                        yield t[0], fut.result()
                    except BrokenProcessPool:
                        broken.append(t)
                if broken:
                    broken += list(running.values())
                    running.clear()
                    self.pool.shutdown(wait=True, cancel_futures=True)
                    for t in broken:
                        if limit == 1:      # it died alone: this file kills workers
                            yield t[0], failed(t[1], ReposError(
                                Code.BATCH_WORKER_FAILED, "the worker process died while posting this file "
                                "(killed by a signal or out of memory)", file=t[1].in_path))
                        else:
                            if not existed[t[0]] and os.path.lexists(t[1].out_path):
                                ours.add(t[0])
                            suspects.append(t)
                    self._new()
        except BaseException:       # Ctrl-C (or the consumer stopped): stop workers now
            self.close(kill=True)
            raise
        finally:
            self.close()

    def close(self, *, kill: bool = False) -> None:
        if self.pool is None:
            return
        if kill:
            for p in list(getattr(self.pool, "_processes", {}).values()):
                try:
                    p.terminate()
                except Exception:  # noqa: BLE001 - already gone
                    pass
        self.pool.shutdown(wait=True, cancel_futures=True)
        self.pool = None


def default_post() -> PostFn:
    from ..pipeline import post_file  # the single-file pipeline
    return post_file


def run_batch(jobs: list[Job], settings: Any, post: PostFn | None = None, *,
              batch: BatchSettings = BatchSettings(), progress=None, manifest=None,
              fingerprint: str | None = None, dask_client=None) -> BatchResult:
    """Post every job; returns their outcomes in job order.

    ``post(in_path, out_path, settings)`` is the per-file function (default
    :func:`postproc.pipeline.post_file`); it must be picklable (a module-level
    function) for worker processes.  ``progress`` gets ``start(jobs)``,
    ``done(outcome)`` and ``close()``.  ``manifest`` (an
    :class:`postproc.batch.incremental.Manifest`) decides skips under
    ``batch.incremental`` and records every finished output.
    """
    post = post or default_post()
    t0 = time.perf_counter()
    result = BatchResult()
    clean_stale_temps(os.path.dirname(j.out_path) or "." for j in jobs)
    slots, tasks, owned = _plan(jobs, batch, manifest, fingerprint)
    if progress is not None:
        progress.start(jobs)
        for o in slots:
            if o is not None:
                progress.done(o)

    def record(i: int, o: FileOutcome) -> None:
        slots[i] = o
        if manifest is not None and o.status == OK:
            manifest.record(jobs[i], o, fingerprint)
        if progress is not None:
            progress.done(o)

    existed = {t[0]: os.path.lexists(t[1].out_path) for t in tasks}
    groups = (([t for t in tasks if t[0] not in owned], batch.force),
              ([t for t in tasks if t[0] in owned], True))
    running: list = [None]             # the worker pool in use (stopped on Ctrl-C)
    try:
        _execute(groups, post, settings, batch, progress, dask_client, record, running)
    except KeyboardInterrupt:
        result.interrupted = True
        if running[0] is not None:
            running[0].close(kill=True)
        _after_interrupt(jobs, tasks, slots, existed, record)
    finally:
        if manifest is not None:
            manifest.save()
        if progress is not None:
            progress.close()
    for i, job in enumerate(jobs):
        if slots[i] is None:
            slots[i] = FileOutcome(job.in_path, None, job.rel, INTERRUPTED,
                                   size_bytes=job.size_bytes, reason="interrupted")
    result.outcomes = [o for o in slots if o is not None]
    result.elapsed_s = time.perf_counter() - t0
    return result


def _plan(jobs: list[Job], batch: BatchSettings, manifest, fingerprint):
    """``(slots, tasks, owned)``: outcomes decided up front (``--incremental``: up to
    date), the tasks to run with their temporary paths, and the jobs whose existing
    output repost wrote (replacing it needs no ``--force``)."""
    slots: list[FileOutcome | None] = [None] * len(jobs)
    tasks: list[Task] = []
    owned: set[int] = set()
    for i, job in enumerate(jobs):
        if manifest is not None and batch.incremental:
            why = manifest.up_to_date(job, fingerprint)
            if why is True:
                slots[i] = FileOutcome(job.in_path, job.out_path, job.rel, SKIPPED,
                                       stats=manifest.stats(job), size_bytes=job.size_bytes,
                                       reason="up to date")
                continue
            if manifest.owns(job):
                owned.add(i)
        tasks.append((i, job, temp_path(job.out_path, i)))
    return slots, tasks, owned


def _execute(groups, post, settings, batch: BatchSettings, progress, dask_client, record,
             running: list) -> None:
    """Run each ``(tasks, force)`` group on dask, in process (one file) or on a local
    pool (``running[0]`` while it runs), recording every outcome as it arrives."""
    for group, force in groups:
        if not group:
            continue
        if batch.executor == "dask":
            from .dask_exec import run_dask
            it = run_dask(post, group, settings, force, run_job=run_job,
                          scheduler=batch.scheduler, client=dask_client)
        elif len(group) == 1:       # one file: no worker process needed
            it = _serial(post, group, settings, force)
        else:
            running[0] = _Pool(min(batch.workers(), len(group)))
            it = running[0].run(post, group, settings, force,
                                tick=getattr(progress, "tick", None))
        for i, o in it:
            record(i, o)
        running[0] = None


def _after_interrupt(jobs, tasks, slots, existed, record) -> None:
    """Ctrl-C: remove our temporaries; an output committed (whole) just before its
    worker was stopped is kept and said so; then the workers' own temporaries."""
    for i, job, tmp in tasks:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if slots[i] is None and not existed[i] and os.path.lexists(job.out_path):
            record(i, FileOutcome(job.in_path, job.out_path, job.rel, OK,
                                  size_bytes=job.size_bytes, reason="finished while stopping"))
    clean_stale_temps(os.path.dirname(j.out_path) or "." for j in jobs)


__all__ = ["BatchResult", "BatchSettings", "EXECUTORS", "run_batch", "run_job",
           "clean_stale_temps", "temp_path", "error_dict"]
