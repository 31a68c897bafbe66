"""Safe output: a temporary file, then an exclusive link or an atomic rename.

What ``-o OUT`` names decides how the program gets there (:func:`resolve_target`):

* a regular file (or a new name): the program is written to a hidden
  temporary ``.OUT.repost-tmp-PID-XXXX.tmp`` in the target's folder, then
  ``os.link`` (fails if the target appeared meanwhile: the no-clobber check is
  atomic with the placement, so two posts to one new ``-o`` cannot both
  succeed) or, with ``--force``, ``os.replace`` (POSIX rename: atomic in one
  folder).  The target is either its old self or the complete new program.
* a symbolic link: resolved; its final target is written as above, the link
  stays a link.
* a character device or a FIFO the user named: written through (opened for
  writing, never created, never replaced), with ``--force`` only, after the
  whole program was written and verified in a private temporary folder.
  Other non-regular targets (folders, block devices, sockets) are refused.
* ``-``: standard output, written the same way as a device.

Temporaries of this process are recorded in :data:`_LIVE` (process state, not
a setting: a signal handler needs it) and removed on SIGINT, SIGTERM and SIGHUP
(:func:`install_signal_cleanup`); those of a killed run (SIGKILL, power loss)
are removed by the next run writing to that folder (:func:`clean_stale_temps`:
our name pattern and a dead PID, or a live PID older than a day: PID reuse).
"""

from __future__ import annotations

import contextlib
import errno
import io
import os
import re
import shutil
import signal
import stat
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Iterator

from ..errors import Code, ReposError

#: marks our temporary names: ``.NAME.repost-tmp-PID-TAIL``
TEMP_MARK = ".repost-tmp-"
#: ours: hidden, the mark, the writer's PID, a tail of letters/digits (batch index
#: or mkstemp's random part), an optional extension (also nested: batch + pipeline)
TEMP_RE = re.compile(r"^\..*\.repost-tmp-(\d+)-[A-Za-z0-9_]+(\..*)?$")
#: a temporary whose PID is alive but older than this is stale too (PID reuse)
STALE_LIVE_PID_S = 24 * 3600.0
#: longest target-name part kept in a temporary name (NAME_MAX is 255 bytes)
_NAME_KEEP = 100
_COPY_BYTES = 1 << 20

#: temporaries (files and private folders) of live writers: path -> owner PID
_LIVE: dict[str, int] = {}
#: folders this process has cleaned already (once each: a batch writes many files)
_CLEANED: set[tuple[int, str]] = set()


# -- temporaries ---------------------------------------------------------

def temp_prefix(target_name: str, pid: int | None = None) -> str:
    """``.NAME.repost-tmp-PID-`` (NAME shortened so the whole name fits NAME_MAX)."""
    name = target_name[:_NAME_KEEP]
    return f".{name}{TEMP_MARK}{pid or os.getpid()}-"


def register_temp(path: str | os.PathLike) -> None:
    """Remove ``path`` if this process is stopped by a catchable signal."""
    _LIVE[str(path)] = os.getpid()


def forget_temp(path: str | os.PathLike) -> None:
    _LIVE.pop(str(path), None)


def remove_live_temps() -> None:
    """Remove this process's registered temporaries (never those of a parent)."""
    me = os.getpid()
    for path, pid in list(_LIVE.items()):
        if pid != me:
            continue
        try:
            if os.path.isdir(path) and not os.path.islink(path):
                shutil.rmtree(path, ignore_errors=True)
            else:
                os.unlink(path)
        except OSError:
            pass
        _LIVE.pop(path, None)


class Terminated(KeyboardInterrupt):
    """SIGTERM or SIGHUP, raised like Ctrl-C so every cleanup runs; ``signum`` says which."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


CLEANUP_SIGNALS = tuple(getattr(signal, n) for n in ("SIGTERM", "SIGHUP") if hasattr(signal, n))


def _raise_terminated(signum, _frame) -> None:
    remove_live_temps()
    raise Terminated(signum)


def _exit_on_signal(signum, _frame) -> None:
    remove_live_temps()
    signal.signal(signum, signal.SIG_DFL)
    os.kill(os.getpid(), signum)           # die of the signal, as without the handler


def install_signal_cleanup(*, exit_process: bool = False) -> None:
    """SIGTERM / SIGHUP remove our temporaries: in the command (``exit_process=False``)
    by raising :class:`Terminated` (every ``finally`` runs, exit 128 + signal), in a
    worker process by removing them and dying of the signal (a pool's idle worker
    must not print a traceback).  SIGINT is Python's KeyboardInterrupt already."""
    handler = _exit_on_signal if exit_process else _raise_terminated
    for sig in CLEANUP_SIGNALS:
        try:
            signal.signal(sig, handler)
        except (ValueError, OSError):       # not the main thread
            pass


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except (ProcessLookupError, OverflowError):     # gone, or beyond any pid_t
        return False
    except PermissionError:                         # someone else's: alive
        return True
    return pid > 0


def clean_stale_temps(folders: Iterable[str | os.PathLike], *, now: float | None = None
                      ) -> list[str]:
    """Remove temporaries of dead runs (name :data:`TEMP_RE`, PID gone or
    reused) from ``folders``; returns the removed paths."""
    removed = []
    now = time.time() if now is None else now
    for d in {os.fspath(f) for f in folders}:
        try:
            names = os.listdir(d or ".")
        except OSError:
            continue
        for n in names:
            m = TEMP_RE.match(n)
            if not m:
                continue
            pid, path = int(m.group(1)), os.path.join(d, n)
            try:
                st = os.lstat(path)
            except OSError:
                continue
            if not (stat.S_ISREG(st.st_mode) or stat.S_ISDIR(st.st_mode)):
                continue
            if pid == os.getpid() and path in _LIVE:
                continue
            if _pid_alive(pid) and now - st.st_mtime < STALE_LIVE_PID_S:
                continue
            try:
                if stat.S_ISDIR(st.st_mode):
                    shutil.rmtree(path)
                else:
                    os.unlink(path)
                removed.append(path)
            except OSError:
                pass
    return removed


# -- the target ------------------------------------------------------------

@dataclass(frozen=True)
class OutputTarget:
    """Where the program goes: ``kind`` is ``file`` (placed atomically at ``path``,
    symbolic links resolved), ``through`` (a character device or FIFO written
    through) or ``stdout``; ``shown`` is the name the user gave."""

    kind: str
    path: str
    shown: str

    @property
    def exists(self) -> bool:
        return self.kind != "file" or os.path.lexists(self.path)


def _fail(code: int, shown: str, message: str, hint: str | None = None) -> ReposError:
    return ReposError(code, message, file=shown, hint=hint)


def resolve_target(path: str | os.PathLike, force: bool) -> OutputTarget:
    """Classify ``-o path`` (module docstring); raises RP503 (exists, no
    ``--force``) or RP504 (cannot be an output)."""
    shown = os.fspath(path)
    if shown == "-":
        return OutputTarget("stdout", "-", "<stdout>")
    try:
        real = os.path.realpath(shown)
        st = os.stat(shown)               # follows links (also /dev/stdout's)
    except FileNotFoundError:
        return OutputTarget("file", real, shown)      # new (or a dangling link's target)
    except OSError as exc:
        raise _fail(Code.OUTPUT_NOT_WRITTEN, shown,
                    f"output cannot be written: {exc.strerror}") from None
    if stat.S_ISREG(st.st_mode):
        if not force:
            raise _fail(Code.OUTPUT_EXISTS, shown, "the output file already exists",
                        "use --force to overwrite it")
        return OutputTarget("file", real, shown)
    if stat.S_ISCHR(st.st_mode) or stat.S_ISFIFO(st.st_mode):
        if not force:
            raise _fail(Code.OUTPUT_EXISTS, shown, "the output exists and is a device or FIFO",
                        "use --force to write the program into it")
        return OutputTarget("through", shown, shown)
    what = "a folder" if stat.S_ISDIR(st.st_mode) else \
        "not a regular file, character device or FIFO"
    raise _fail(Code.OUTPUT_NOT_WRITTEN, shown, f"output cannot be written: it is {what}")


def _umask_mode() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def _fsync_dir(folder: str) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


_NO_LINK = {errno.EPERM, errno.EXDEV, errno.ENOTSUP, errno.EOPNOTSUPP, errno.EMLINK,
            errno.ENOSYS}


def _place_file(tmp: str, real: str, shown: str, force: bool) -> None:
    """Put ``tmp`` (in ``real``'s folder) at ``real``: replace with ``force``,
    else link (exclusive), falling back to an exclusive placeholder + rename
    on file systems without hard links."""
    try:
        mode = os.stat(real).st_mode & 0o7777 if force else _umask_mode()
    except FileNotFoundError:
        mode = _umask_mode()
    os.chmod(tmp, mode)
    if force:
        os.replace(tmp, real)
    else:
        try:
            os.link(tmp, real)
        except FileExistsError:
            raise _fail(Code.OUTPUT_EXISTS, shown,
                        "the output file already exists (it appeared while "
                        "posting)", "use --force to overwrite it") from None
        except OSError as exc:
            if exc.errno not in _NO_LINK:
                raise
            try:                          # claim the name first: still no clobber
                os.close(os.open(real, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600))
            except FileExistsError:
                raise _fail(Code.OUTPUT_EXISTS, shown,
                            "the output file already exists (it appeared "
                            "while posting)", "use --force to overwrite it") from None
            os.replace(tmp, real)
        else:
            os.unlink(tmp)
    _fsync_dir(os.path.dirname(real) or ".")


def _copy_into(tmp: str, fd: int) -> None:
    with open(tmp, "rb") as src:
        while True:
            data = src.read(_COPY_BYTES)
            if not data:
                return
            view = memoryview(data)
            while view:
                view = view[os.write(fd, view):]


def _write_through(tmp: str, target: OutputTarget) -> None:
    """Copy ``tmp`` into the device / FIFO / standard output ``target``."""
    if target.kind == "stdout":
        out = sys.stdout
        out.flush()
        try:
            fd = out.fileno()
        except (AttributeError, io.UnsupportedOperation):    # replaced (tests, embedding)
            with open(tmp, encoding="ascii", newline="") as fh:
                shutil.copyfileobj(fh, out)
            out.flush()
            return
        _copy_into(tmp, fd)
        return
    flags = os.O_WRONLY | getattr(os, "O_NOCTTY", 0)
    fd = os.open(target.path, flags)      # never O_CREAT: a vanished device is an error
    try:
        st = os.fstat(fd)
        if not (stat.S_ISCHR(st.st_mode) or stat.S_ISFIFO(st.st_mode)):
            raise _fail(Code.OUTPUT_NOT_WRITTEN, target.shown,
                        "output changed type while posting (no longer "
                        "a device or FIFO); nothing was written")
        _copy_into(tmp, fd)
    finally:
        os.close(fd)


def place(tmp: str | os.PathLike, target: OutputTarget, force: bool) -> None:
    """Make the finished temporary ``tmp`` the output (module docstring); ``tmp``
    is gone afterwards (a write-through leaves it to its owner).  OS errors
    become RP504 naming the output."""
    tmp = os.fspath(tmp)
    try:
        if target.kind != "file":
            _write_through(tmp, target)
            return
        if os.path.dirname(os.path.realpath(tmp)) != os.path.dirname(target.path):
            fd, near = tempfile.mkstemp(prefix=temp_prefix(os.path.basename(target.path)),
                                        suffix=".tmp", dir=os.path.dirname(target.path))
            register_temp(near)
            try:
                _copy_into(tmp, fd)
                os.fsync(fd)
            finally:
                os.close(fd)
            try:
                _place_file(near, target.path, target.shown, force)
                os.unlink(tmp)
            finally:
                forget_temp(near)
                _unlink_quiet(near)
            return
        _place_file(tmp, target.path, target.shown, force)
    except BrokenPipeError:
        raise
    except OSError as exc:
        where = "standard output" if target.kind == "stdout" else "output"
        raise _fail(Code.OUTPUT_NOT_WRITTEN, target.shown, f"{where} could not be written: "
                    f"{exc.strerror or exc}",
                    "disk full?" if exc.errno == errno.ENOSPC else None) from None


def _unlink_quiet(path: str) -> None:
    try:
        os.unlink(path)
    except OSError:
        pass


@contextlib.contextmanager
def private_dir(name: str = "repost") -> Iterator[str]:
    """A private temporary folder (our name pattern, removed on exit and on a
    catchable signal)."""
    folder = tempfile.mkdtemp(prefix=temp_prefix(name))
    register_temp(folder)
    try:
        yield folder
    finally:
        shutil.rmtree(folder, ignore_errors=True)
        forget_temp(folder)


# -- the writer ------------------------------------------------------------

class AtomicOutput:
    """Context manager: ``with AtomicOutput(path) as out: out.write_lines(...); out.commit()``.

    ``path`` is resolved by :func:`resolve_target` (``"-"``: standard output).
    Leaving the block without :meth:`commit` (or by an exception) deletes the
    temporary file.  :attr:`temp_path` can be re-read (verification) before
    committing.
    """

    def __init__(self, path: str | Path, newline: str = "\n", *, chunk_lines: int = 8192,
                 force: bool = False) -> None:
        self.path = Path(path)
        self.name = os.fspath(path)
        self.newline = newline
        self.chunk_lines = chunk_lines
        self.force = force
        self.target: OutputTarget | None = None
        self.temp_path: Path | None = None
        self._private: str | None = None   # a private folder for write-through targets
        self._fh = None
        self.lines_written = 0
        self.committed = False

    def __enter__(self) -> "AtomicOutput":
        self.target = resolve_target(self.name, self.force)
        if self.target.kind == "file":
            folder = os.path.dirname(self.target.path) or "."
            base = os.path.basename(self.target.path)
        else:
            folder = self._private = tempfile.mkdtemp(prefix=temp_prefix("repost"))
            register_temp(folder)
            base = "stdout" if self.target.kind == "stdout" else "through"
        key = (os.getpid(), os.path.realpath(folder))
        if key not in _CLEANED:
            _CLEANED.add(key)
            clean_stale_temps([folder])
        try:
            fd, name = tempfile.mkstemp(prefix=temp_prefix(base), suffix=".tmp", dir=folder)
        except OSError as exc:
            self._drop_private()
            raise _fail(Code.OUTPUT_NOT_WRITTEN, self.target.shown,
                        f"cannot create a file in {folder}: {exc.strerror}") from None
        register_temp(name)
        self.temp_path = Path(name)
        self._fh = os.fdopen(fd, "w", encoding="ascii", errors="replace", newline="")
        return self

    def write_lines(self, lines: Iterable[str]) -> int:
        """Write every line with the line end; returns the count written."""
        return self.write_chunks(_batched(lines, self.chunk_lines))

    def write_chunks(self, chunks: Iterable[list[str]]) -> int:
        """Write lists of lines (``Writer.chunks``) with line ends; returns the count."""
        nl = self.newline
        n = 0
        fh = self._fh
        try:
            for chunk in chunks:
                if chunk:
                    fh.write(nl.join(chunk) + nl)
                    n += len(chunk)
        except OSError as exc:
            raise _fail(Code.OUTPUT_NOT_WRITTEN, self.target.shown, f"output could not be written: "
                        f"{exc.strerror}", "disk full?" if exc.errno == errno.ENOSPC
                        else None) from None
        self.lines_written += n
        return n

    def close_temp(self) -> None:
        """Flush and close the temporary file (so it can be re-read)."""
        if self._fh is not None and not self._fh.closed:
            try:
                self._fh.flush()
                os.fsync(self._fh.fileno())
            except OSError as exc:
                raise _fail(Code.OUTPUT_NOT_WRITTEN, self.target.shown,
                            f"output could not be written: "
                            f"{exc.strerror}", "disk full?" if exc.errno == errno.ENOSPC
                            else None) from None
            finally:
                self._fh.close()

    def commit(self) -> None:
        self.close_temp()
        place(self.temp_path, self.target, self.force)
        self.committed = True

    def _drop_private(self) -> None:
        if self._private is not None:
            shutil.rmtree(self._private, ignore_errors=True)
            forget_temp(self._private)
            self._private = None

    def __exit__(self, exc_type, exc, tb) -> None:
        if self._fh is not None and not self._fh.closed:
            try:
                self._fh.close()
            except OSError:
                pass
        if self.temp_path is not None:
            forget_temp(self.temp_path)
            if not self.committed or self.target.kind != "file":
                _unlink_quiet(str(self.temp_path))
        self._drop_private()


def _batched(lines: Iterable[str], n: int) -> Iterator[list[str]]:
    """Consecutive lists of at most ``n`` lines."""
    buf: list[str] = []
    for line in lines:
        buf.append(line)
        if len(buf) >= n:
            yield buf
            buf = []
    if buf:
        yield buf
