"""One default machine rule (issue 15) and the report's temporaries (issue 18).

* ``analyze`` / ``compare`` post nothing and have no dialect: their profile comes from
  ``postproc.sim.profiles.resolve_machine`` like every other (``--machine``, else the
  dialect's ``machine``, else -- no dialect -- the profile ``default``), not from a
  default of their own (``sim.run.DEFAULT_MACHINE``).
* ``batch/report.py`` wrote ``NAME.repost-tmp-PID``, a name the stale-temp cleanup
  (``postproc.emit.output.TEMP_RE``) does not know: a run killed while writing the
  report left it there for good.
"""

from __future__ import annotations

import multiprocessing
import os

import pytest

import postproc.sim.profiles as profiles
from postproc.batch.outcome import FileOutcome
from postproc.batch.report import report_data, write_report
from postproc.cli import main
from postproc.emit.output import TEMP_RE

PROG = "G21 G90 G17\nG0 X0 Y0 Z5\nG1 Z-1 F300\nG1 X10 F1200\nG1 Y10\nG0 Z5\nM30\n"


@pytest.fixture
def calls(monkeypatch):
    seen = []
    real = profiles.resolve_machine

    def spy(spec, overrides=(), **kw):
        seen.append((spec, tuple(overrides), kw.get("dialect", "?")))
        return real(spec, overrides, **kw)

    monkeypatch.setattr(profiles, "resolve_machine", spy)
    return seen


@pytest.mark.parametrize("command", ["analyze", "compare"])
def test_commands_without_a_dialect_resolve_through_the_one_rule(tmp_path, capsys, calls,
                                                                 command):
    src = tmp_path / "a.nc"
    src.write_text(PROG)
    files = [str(src)] * (2 if command == "compare" else 1)
    assert main([command, *files, "--json"]) == 0
    assert calls == [(None, (), None)]             # no --machine, no dialect
    assert '"machine": "linuxcnc-2.9"' in capsys.readouterr().out
    assert profiles.resolve_machine(None, dialect=None, needed=True).name == profiles.DEFAULT


def test_overrides_and_an_explicit_machine_go_the_same_way(tmp_path, capsys, calls):
    src = tmp_path / "a.nc"
    src.write_text(PROG)
    assert main(["analyze", str(src), "--machine", "fanuc-aicc",
                 "--machine-set", "max_feed_mm_min=900", "--json"]) == 0
    assert calls == [("fanuc-aicc", ("max_feed_mm_min=900",), None)]
    assert '"machine": "fanuc-aicc"' in capsys.readouterr().out
    calls.clear()
    assert main(["analyze", str(src), "--machine-set", "max_feed_mm_min=900", "--json"]) == 0
    assert calls == [(None, ("max_feed_mm_min=900",), None)]
    assert '"machine": "linuxcnc-2.9"' in capsys.readouterr().out


def test_a_dialect_without_a_machine_still_gets_the_generic_profile():
    from postproc.dialects import get_dialect
    from postproc.sim.profile import MachineProfile

    d = get_dialect("rs274")
    assert not d.machine
    assert profiles.resolve_machine(None, dialect=d, needed=True) == MachineProfile()


DATA = report_data([FileOutcome("in/a.nc", "out/a.nc", "a.nc", "ok",
                                 stats={"time_before_s": 2.0, "time_after_s": 1.0})])


def _killed_while_writing(path: str) -> None:
    """A report writer killed after its temporary is written, before the rename."""
    os.replace = lambda *a: os._exit(9)      # this child only
    write_report(path, DATA)


@pytest.mark.parametrize("name", ["report.json", "report.html"])
def test_a_report_temporary_left_by_a_killed_run_is_cleaned_by_the_next(tmp_path, name):
    path = str(tmp_path / name)
    ctx = multiprocessing.get_context("fork")
    p = ctx.Process(target=_killed_while_writing, args=(path,))
    p.start()
    p.join(30)
    assert p.exitcode == 9
    pages = tmp_path / (name + ".files")          # HTML: the pages are written first

    def temporaries():
        return [n for d in (tmp_path, pages) if d.is_dir() for n in os.listdir(d)
                if n != name and n != pages.name and not n.startswith("0")]

    left = temporaries()
    assert left, "the killed writer left its temporary"
    assert all(TEMP_RE.match(n) for n in left), left       # the cleanup's pattern
    write_report(path, DATA)                              # the next run
    assert temporaries() == []
    assert os.path.isfile(path)
