"""The console script tunes the garbage collector (docs/performance.md); ``main``
called as a library function never does."""

from __future__ import annotations

import gc
import sys

from postproc import cli


def test_console_main_tunes_gc_and_main_does_not(monkeypatch, capsys):
    saved = gc.get_threshold()
    try:
        gc.set_threshold(700, 10, 10)
        assert cli.main(["--version"]) == 0
        assert gc.get_threshold() == (700, 10, 10)
        monkeypatch.setattr(sys, "argv", ["repost", "--version"])
        assert cli.console_main() == 0
        assert gc.get_threshold() == (cli.GC_GEN0_THRESHOLD, 10, 10)
        assert capsys.readouterr().out.startswith("repost ")
    finally:
        gc.set_threshold(*saved)
