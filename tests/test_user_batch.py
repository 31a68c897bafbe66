"""Batch mode as a CAM engineer runs it on a folder of programs (found by QA)."""

from __future__ import annotations

from pathlib import Path

from postproc.cli import main

SAMPLE = Path(__file__).resolve().parents[1] / "samples" / "s_lower_baseline_isochord_F15000.nc"


def test_report_into_a_missing_folder_is_refused_before_posting(tmp_path, capsys):
    """``--report /nonexist/r.json`` posted the whole batch, then failed RP504 at the end
    (exit 1, the summary lost for a long batch); it is a usage error found up front."""
    cam = tmp_path / "cam"
    cam.mkdir()
    (cam / "a.nc").write_text(SAMPLE.read_text())
    out = tmp_path / "out"
    rc = main([str(cam), "-o", str(out), "--dialect", "fanuc",
               "--report", str(tmp_path / "missing" / "r.json")])
    err = capsys.readouterr().err
    assert rc == 2, err
    assert "does not exist" in err
    assert not (out / "a.nc").exists()


def test_summary_never_prints_minus_zero_saving(tmp_path, capsys):
    """A pure re-post whose predicted times differ in the 6th digit printed ``-0.0%`` in the
    summary table (arcspiral.ngc, and the total of the corpus batch)."""
    from postproc.batch.outcome import FileOutcome
    from postproc.batch.summary import format_table

    stats = {"lines_in": 10, "lines_out": 10, "runs_refit": 0, "points_in": 8, "points_out": 8,
             "max_deviation_mm": 0.0, "time_before_s": 253.535, "time_after_s": 253.53501}
    o = FileOutcome(in_path="a.nc", out_path="o/a.nc", rel="a.nc", status="ok", stats=stats)
    text = format_table([o])
    assert "-0.0%" not in text and "0.0%" in text
