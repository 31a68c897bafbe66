"""Issue 17: ``--tolerance T`` bounds the executed path, ``--cl-tolerance E`` the CL points.

A 40-point arc of R 20 at F15000 (chord error 0.004 mm, like a CAM polyline): the
linuxcnc dialect writes the blend tolerance the split chose, the summary prints
CL deviation, controller tolerance and executed-path bound, and the bound is
checked (RP702 when it cannot be met: nothing is written).
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

from postproc.cli import main

MACHINE = ["--machine", "linuxcnc-2.9", "--machine-set", "max_accel_mm_s2=2000",
           "--machine-set", "corner_accel_mm_s2=2000", "--points", "corner-aware"]


def _arc_program() -> str:
    r, n = 20.0, 40
    step = 2.0 * math.acos(1.0 - 0.004 / r)
    pts = [(r * math.sin(k * step), r - r * math.cos(k * step)) for k in range(n + 1)]
    lines = ["G21 G90 G17 G94", "G0 X0 Y0 Z0", f"G1 X{pts[1][0]:.4f} Y{pts[1][1]:.4f} F15000"]
    lines += [f"X{x:.4f} Y{y:.4f}" for x, y in pts[2:]]
    return "\n".join(lines + ["M2"]) + "\n"


@pytest.fixture()
def src(tmp_path):
    p = tmp_path / "arc.ngc"
    p.write_text(_arc_program())
    return p


def _summary(err: str) -> dict:
    m = re.search(r"CL deviation ([0-9.]+) mm(?: \(certified bound; measured ([0-9.]+) mm\))?, "
                  r"(.*?), executed-path bound ([0-9.]+) mm", err)
    assert m, err
    return {"cl": float(m.group(1)), "measured": m.group(2) and float(m.group(2)),
            "ctl": m.group(3), "bound": float(m.group(4))}


def test_tolerance_bounds_the_executed_path_and_writes_the_split(src, tmp_path, capsys):
    out = tmp_path / "out.ngc"
    assert main([str(src), "-o", str(out), "--dialect", "linuxcnc", *MACHINE,
                 "--tolerance", "0.01"]) == 0
    s = _summary(capsys.readouterr().err)
    assert s["bound"] <= 0.01
    p = float(re.search(r"^G64 P([0-9.]+)", out.read_text(), re.M).group(1))
    assert f"P {p:g} mm" in s["ctl"] and 0 < p <= 0.01


def test_cl_tolerance_keeps_the_old_meaning(src, tmp_path, capsys):
    out = tmp_path / "out.ngc"
    assert main([str(src), "-o", str(out), "--dialect", "linuxcnc", *MACHINE,
                 "--cl-tolerance", "0.01"]) == 0
    s = _summary(capsys.readouterr().err)
    assert "G64 P0.005" in out.read_text()             # the profile's, not budgeted
    assert s["cl"] <= 0.01 + 0.001 + 2e-4 and "<=" not in s["ctl"]


def test_dialect_without_blend_word_spends_t_minus_p(src, tmp_path, capsys):
    out = tmp_path / "out.nc"
    assert main([str(src), "-o", str(out), "--dialect", "fanuc", "--machine", "fanuc-aicc",
                 "--points", "corner-aware", "--tolerance", "0.01"]) == 0
    s = _summary(capsys.readouterr().err)
    assert s["ctl"].startswith("no controller tolerance written")
    assert s["bound"] <= 0.01 + 1e-9 and "G64" not in out.read_text()


def test_unreachable_bound_is_rp702_and_writes_nothing(src, tmp_path, capsys):
    out = tmp_path / "out.ngc"
    rc = main([str(src), "-o", str(out), "--dialect", "linuxcnc", *MACHINE,
               "--tolerance", "0.002", "--blend-tolerance", "0.03"])
    assert rc == 1 and "RP702" in capsys.readouterr().err and not out.exists()


def test_controller_tolerance_taking_all_of_t_is_said_once_and_explained(tmp_path, capsys):
    """fanuc-aicc's own corner tolerance 0.01 mm takes all of --tolerance 0.01: one
    warning line says so and what to do; the saving's explanation agrees (not
    "limited by acceleration and jerk")."""
    src = Path(__file__).resolve().parents[1] / "samples" / "s_lower_baseline_isochord_F15000.nc"
    out = tmp_path / "out.nc"
    assert main([str(src), "-o", str(out), "--dialect", "fanuc", "--points", "corner-aware",
                 "--tolerance", "0.01"]) == 0
    err = capsys.readouterr().err
    warn = [ln for ln in err.splitlines() if ln.startswith("repost: warning: corner-aware kept")]
    assert len(warn) == 1, err
    assert "corner tolerance 0.01 mm (profile fanuc-aicc) takes all of --tolerance 0.01 mm" in warn[0]
    assert "--cl-tolerance 0.01" in warn[0] and "raise --tolerance" in warn[0]
    assert "acceleration and jerk" not in err and "corner-aware kept every CL point" in err


def test_summary_prints_the_measured_cl_deviation_beside_the_certified_bound(tmp_path, capsys):
    """The README sample printed CL deviation 0.011 with an executed bound 0.0099: the CL
    figure is the verifier's certified upper bound (refined only until it is below its limit
    E + fit), the posted path is in fact 0.00999 mm from the input.  The summary prints both."""
    sample = Path(__file__).resolve().parent.parent / "samples" / "s_lower_baseline_isochord_F15000.nc"
    out = tmp_path / "out.ngc"
    assert main([str(sample), "-o", str(out), "--dialect", "linuxcnc", "--points", "corner-aware",
                 "--force"]) == 0
    s = _summary(capsys.readouterr().err)
    assert s["measured"] is not None
    assert s["measured"] <= s["cl"] + 1e-6          # the bound bounds the measured value
    assert s["measured"] <= 0.01 + 1e-6             # what the points really deviate
    assert s["bound"] <= 0.01
