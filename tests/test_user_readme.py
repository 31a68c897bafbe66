"""The README's commands, typed one after the other as a newcomer does (found by QA)."""

from __future__ import annotations

import re
import shutil

from conftest import REPO
from postproc.cli import main


def test_readme_quick_start_commands_run_in_sequence(tmp_path, capsys, monkeypatch):
    """The quick start posts to ``out.nc``; the README's next command (the F5000 sample,
    "nothing to gain") wrote to the same ``out.nc`` without ``--force``: RP503, exit 1."""
    text = (REPO / "README.md").read_text()
    first = next(ln for ln in text.splitlines() if ln.startswith("pip install . && repost "))
    first = first.split("&& repost ", 1)[1].split()
    second = re.search(r"`repost (samples/s_lower_baseline_isochord_F5000\.nc [^`]*)`", text)
    assert second, "the README's F5000 command"
    shutil.copytree(REPO / "samples", tmp_path / "samples")
    monkeypatch.chdir(tmp_path)
    assert main(first) == 0
    capsys.readouterr()
    assert main(second.group(1).split()) == 0, capsys.readouterr().err
    assert "nothing to gain at this feed" in capsys.readouterr().err
