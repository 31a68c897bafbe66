"""The post command as a CNC programmer uses it (found by QA): outputs that are devices."""

from __future__ import annotations

import os
import threading
from pathlib import Path

import pytest

from postproc.cli import main

SAMPLE = Path(__file__).resolve().parents[1] / "samples" / "s_lower_baseline_isochord_F15000.nc"


def test_post_to_dev_null_still_predicts(capsys):
    """``-o /dev/null --force`` (a dry run: "what would I save?") prints the same prediction
    as a post to a file or ``-o -``, not "not computed (program too large ...)" for a
    131-point program."""
    assert main([str(SAMPLE), "--dialect", "linuxcnc", "-o", os.devnull, "--force"]) == 0
    err = capsys.readouterr().err
    assert "too large" not in err
    assert "predicted machining time 2.439 s -> 2.439 s" in err


def test_post_to_a_fifo_still_predicts(tmp_path, capsys):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    got = []
    reader = threading.Thread(target=lambda: got.append(fifo.read_text()))
    reader.start()
    try:
        rc = main([str(SAMPLE), "--dialect", "linuxcnc", "-o", str(fifo), "--force"])
    finally:
        reader.join(timeout=60)
    assert rc == 0 and got and got[0].rstrip().endswith("M30")
    assert "predicted machining time 2.439 s" in capsys.readouterr().err
