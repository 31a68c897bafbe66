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



def test_plot_title_fits_the_figure(tmp_path, monkeypatch):
    """``repost compare A B --plot`` with CAM file names: "repost compare: A = camotics_example_
    bear_3d_raster.nc vs B = ... on linuxcnc-2.9" ran off the right edge of the PNG."""
    pytest.importorskip("matplotlib")
    import shutil
    from pathlib import Path

    import postproc.sim.plot as plot
    from postproc.cli import main

    sample = Path(__file__).resolve().parents[1] / "samples" / "s_lower_baseline_isochord_F15000.nc"
    a = tmp_path / "camotics_example_bear_3d_raster_finishing_pass.nc"
    b = tmp_path / "camotics_example_bear_3d_raster_finishing_pass.linuxcnc.corner-aware.out"
    shutil.copy(sample, a)
    shutil.copy(sample, b)
    seen = []
    real_save = plot.save

    def spy(fig, out):
        fig.canvas.draw()
        seen.append((fig._suptitle.get_window_extent(), fig.bbox.width))
        return real_save(fig, out)

    monkeypatch.setattr(plot, "save", spy)
    assert main(["compare", str(a), str(b), "--plot", str(tmp_path / "c.png")]) == 0
    (box, width), = seen
    assert box.x0 >= 0 and box.x1 <= width, (box, width)
