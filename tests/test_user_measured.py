"""``repost measured`` on short captures (found by QA)."""

from __future__ import annotations

import json

import pytest

from postproc.cli import main


@pytest.mark.parametrize("rows,moving_s", [
    ("0,0,0\n0.001,1,0.5\n0.002,2,1.5\n", 0.002),               # moving all the time
    ("0,0,0\n0.001,0,0\n0.002,1,0.5\n0.003,2,1.5\n0.004,2,2\n0.005,2,2\n", 0.002),  # still at both ends
])
def test_moving_time_is_the_intervals_that_move_never_above_the_total(rows, moving_s, tmp_path,
                                                                      capsys):
    """n samples are n - 1 intervals: a capture moving all the time printed
    "machining time 0.002 s (moving 0.003 s)"."""
    f = tmp_path / "cap.csv"
    f.write_text("time_s,x_set_mm,x_fb_mm\n" + rows)
    assert main(["measured", str(f), "--json"]) == 0
    m = json.loads(capsys.readouterr().out)
    assert m["moving_time_s"] <= m["total_time_s"]
    assert m["moving_time_s"] == pytest.approx(moving_s, abs=1e-9)
