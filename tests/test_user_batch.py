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
