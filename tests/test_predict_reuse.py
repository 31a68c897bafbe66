"""Issue 16: the prediction after a post reuses what the post already holds.

A post with ``PostSettings.predict`` times its input from the grouped items it keeps for
the verifier and its output in the verification child that reads it back
(``postproc.pipeline_verify``; in-process when ``parallel_verify`` is off, as in batch).
The figures must be exactly those of the old path, which re-read both files and ran the
motion model block by block: ``simulate(read_program(path, rs).items, profile)`` (the
input with the post's read settings, the output by the output dialect's read rules),
and the share at >= 95 % of F of the same simulations.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

import postproc.batch.predict as predict
from conftest import CORPUS
from postproc.dialects import get_dialect
from postproc.emit.settings import EmitSettings
from postproc.parse import ReadSettings, read_program
from postproc.pipeline import PostSettings, post_file
from postproc.regen.settings import RegenSettings
from postproc.sim import simulate
from postproc.sim.profiles import settings_machine
from postproc.sim.report import shares_at_95pct_feed

#: the README's quick-start program: corner-aware saves time on it (the shares are used)
SAMPLE = Path(__file__).resolve().parents[1] / "samples" / "s_lower_baseline_isochord_F15000.nc"
pytestmark = pytest.mark.skipif(not CORPUS.is_dir(), reason=f"corpus not found at {CORPUS}")

CASES = [   # (corpus file, dialect, --points)
    ("linuxcnc/arcspiral.ngc", "fanuc", "original"),
    ("linuxcnc/3dtest.ngc", "linuxcnc", "original"),
    ("fanuc/inventorhsm_fanuc_O0123.nc", "gnc62", "original"),
    ("linuxcnc/cds.ngc", "rs274", "original"),
    ("cl/nx_cutcom.clsf", "fanuc", "original"),
    ("cl/catia_PrepaFlans_Pointage.aptsource", "linuxcnc", "original"),
    ("gcode_cam/freecad_surface_Starlink_suport.nc", "gnc62", "original"),
    ("linuxcnc/arcspiral.ngc", "gnc62", "corner-aware"),
    (SAMPLE, "linuxcnc", "corner-aware"),
]


def _settings(dialect: str, points: str, **kw) -> PostSettings:
    emit = EmitSettings(capture="A3 D576 C2") if dialect == "gnc62" else EmitSettings()
    return PostSettings(dialect=dialect, emit=emit, regen=RegenSettings(points=points), **kw)


def _old(path: Path, rs: ReadSettings, profile) -> tuple[float, float]:
    """What the old prediction computed: the file re-read, simulated block by block."""
    sim = simulate(read_program(path, rs).items, profile)
    share = shares_at_95pct_feed(sim, sim.trajectory(max_samples=200_000, with_servo=False))[1]
    return float(sim.total_time_s), share


@pytest.mark.parametrize("parallel", [True, False], ids=["child", "in-process"])
@pytest.mark.parametrize("name,dialect,points", CASES)
def test_the_prediction_while_verifying_equals_the_old_one(tmp_path, name, dialect, points,
                                                           parallel):
    src, dst = CORPUS / name, tmp_path / "out.nc"
    settings = _settings(dialect, points, predict="explain", parallel_verify=parallel)
    result = post_file(src, dst, settings)
    d = get_dialect(dialect)
    profile = settings_machine(settings, d)
    before = _old(src, settings.read, profile)
    after = _old(dst, ReadSettings(format="gcode", input_dialect=d), profile)
    pred = result.predicted
    assert pred is not None and pred.times_s is not None
    assert (pred.before.time_s, pred.before.share_at_95pct_feed) == before
    assert (pred.after.time_s, pred.after.share_at_95pct_feed) == after
    # and the re-reading fallback (posts that do not verify) gives the same figures
    assert predict.predict_times(str(src), str(dst), settings) == (before[0], after[0])


def test_times_only_computes_no_share(tmp_path):
    src = CORPUS / "linuxcnc/arcspiral.ngc"
    result = post_file(src, tmp_path / "o.nc", _settings("fanuc", "original", predict="times"))
    assert result.predicted.before.share_at_95pct_feed is None
    assert result.predicted.after.share_at_95pct_feed is None
    assert result.predicted.times_s is not None


def test_a_post_without_predict_times_nothing(tmp_path):
    result = post_file(CORPUS / "linuxcnc/arcspiral.ngc", tmp_path / "o.nc",
                       _settings("fanuc", "original"))
    assert result.predicted is None


def test_over_the_size_limit_is_not_timed(tmp_path, monkeypatch):
    import postproc.sim.predicted as sp

    monkeypatch.setattr(sp, "PREDICT_MAX_BYTES", 1000)
    result = post_file(CORPUS / "linuxcnc/arcspiral.ngc", tmp_path / "o.nc",
                       _settings("fanuc", "original", predict="times"))
    assert result.predicted is None or result.predicted.times_s is None


@pytest.mark.parametrize("points", ["original", "corner-aware"])
def test_the_command_does_not_read_the_files_again(tmp_path, monkeypatch, capsys, points):
    """``repost IN -o OUT`` prints the prediction the post made: the files are not read
    again (the old path re-read and re-simulated both after the post)."""
    from postproc.cli import main

    calls = []
    monkeypatch.setattr(predict, "_simulate", lambda *a: calls.append(a) or 1 / 0)
    src = SAMPLE
    assert main([str(src), "--dialect", "linuxcnc", "--points", points,
                 "-o", str(tmp_path / "o.nc")]) == 0
    err = capsys.readouterr().err
    assert "predicted machining time" in err and "not computed" not in err
    assert "could not say why" not in err
    assert calls == []


def test_batch_predicts_while_verifying(tmp_path, monkeypatch):
    """``Predicting`` (the batch's wrapper) asks the post to time while it verifies and
    reports the same figures as re-reading the files."""
    calls = []
    real = predict.predict_times
    monkeypatch.setattr(predict, "predict_times", lambda *a, **k: calls.append(a) or real(*a, **k))
    src, dst = CORPUS / "linuxcnc/arcspiral.ngc", tmp_path / "o.nc"
    settings = _settings("fanuc", "original", parallel_verify=False)
    stats = predict.Predicting(post_file)(str(src), str(dst), settings)
    assert calls == []
    assert (stats["time_before_s"], stats["time_after_s"]) == tuple(
        round(t, 6) for t in real(str(src), str(dst), replace(settings)))
