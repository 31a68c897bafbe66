"""``repost verify IN OUT`` on what repost itself wrote (found by QA).

A CNC programmer re-checks a post with ``repost verify IN OUT`` (README: "prove OUT
does what IN does"); a fresh, self-verified post must pass it.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from postproc.cli import main

SAMPLE = Path(__file__).resolve().parents[1] / "samples" / "s_lower_baseline_isochord_F15000.nc"


@pytest.fixture(scope="module")
def posted(tmp_path_factory):
    """The README's quick-start post: corner-aware LinuxCNC, which writes ``G64 P...``."""
    out = tmp_path_factory.mktemp("qs") / "out.nc"
    assert main([str(SAMPLE), "--dialect", "linuxcnc", "--points", "corner-aware",
                 "-o", str(out), "--no-predict"]) == 0
    assert out.read_text().startswith("G64 P")
    return out


def test_verify_accepts_the_blend_block_the_post_wrote(posted, capsys):
    assert main(["verify", str(SAMPLE), str(posted)]) == 0, capsys.readouterr()
    assert "verified: programs match" in capsys.readouterr().out


def test_verify_still_refuses_a_blend_block_above_the_tolerance(posted, tmp_path, capsys):
    """A G64 P larger than the path limit was not written by a post: still a difference."""
    text = posted.read_text().splitlines(keepends=True)
    bad = tmp_path / "bad.nc"
    bad.write_text("G64 P0.5\n" + "".join(text[1:]))
    assert main(["verify", str(SAMPLE), str(bad)]) == 1
    assert "G64 P0.5" in capsys.readouterr().out


def test_verify_still_refuses_a_blend_block_where_the_input_has_another(tmp_path, capsys):
    """An input that sets its own G64 keeps it; an OUT with a different one is caught."""
    src = tmp_path / "in.ngc"
    src.write_text("G21 G90\nG64 P0.002\nG0 X0 Y0 Z1\nG1 Z0 F500\nG1 X5\nM2\n")
    out = tmp_path / "out.ngc"
    out.write_text("G21 G90\nG64 P0.003\nG0 X0 Y0 Z1\nG1 Z0 F500\nG1 X5\nM2\n")
    assert main(["verify", str(src), str(out)]) == 1
