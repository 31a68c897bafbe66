"""Defects a CNC programmer meets in the executed-path budget (found by QA, issue 17 code).

Each test posts a small program exactly as a user would (``repost IN --dialect D
--points P -o OUT``) and checks the exit status and message.
"""

from __future__ import annotations

import pytest

from postproc.cli import main

#: a G1 run that reverses on itself (a 180 degree corner): common in CAM raster
#: and lettering programs (LinuxCNC's nc_files/3dtest.ngc has several)
REVERSAL = """\
G21 G90 G17
G0 X0 Y0 Z1
G1 Z0 F500
G1 X1 Y0
G1 X2 Y0
G1 X3 Y0
G1 X2 Y0
G1 X1 Y0
G1 X0 Y0
G0 Z5
M2
"""


@pytest.mark.parametrize("dialect", ["gnc62", "rs274"])
def test_reversal_in_a_run_posts_without_internal_error(dialect, tmp_path, capsys):
    src = tmp_path / "rev.nc"
    src.write_text(REVERSAL)
    out = tmp_path / "out.nc"
    rc = main([str(src), "--dialect", dialect, "--points", "iso-chord", "-o", str(out)])
    err = capsys.readouterr().err
    assert "RP901" not in err and "ZeroDivisionError" not in err
    assert rc == 0 and out.exists()


#: an inch program of short G1 moves with 6 decimals (as LinuxCNC's arcspiral.ngc and
#: cds.ngc are): Fanuc writes inch with 4 decimals, a rounding of up to 0.00127 mm
INCH = "G20 G90 G17\nG0 X0 Y0 Z0.1\nG1 Z-0.01 F20\n" + "".join(
    f"G1 X{0.02 * i:.6f} Y{0.000173 * i * i:.6f}\n" for i in range(1, 40)) + "G0 Z0.5\nM30\n"


def test_inch_program_iso_chord_on_fanuc_is_not_refused_for_its_own_rounding(tmp_path, capsys):
    src = tmp_path / "inch.nc"
    src.write_text(INCH)
    out = tmp_path / "out.nc"
    rc = main([str(src), "--dialect", "fanuc", "--points", "iso-chord", "-o", str(out)])
    err = capsys.readouterr().err
    assert "RP702" not in err, err
    assert rc == 0


#: a program that sets its own LinuxCNC blend tolerance (G64 P0.5, as 3D_Chips.ngc's
#: G64P.1 does) before a zigzag of short moves
OWN_G64 = "G21 G90 G17\nG64 P0.5\nG0 X0 Y0 Z1\nG1 Z0 F6000\n" + "".join(
    f"G1 X{i:.3f} Y{1.0 if i % 2 else 0.0:.3f}\n" for i in range(1, 60)) + "G0 Z5\nM2\n"


def test_program_own_g64_is_in_the_executed_path_bound(tmp_path, capsys):
    """repost writes G64 P0.001 on line 1 and keeps the program's G64 P0.5 on line 3 (nothing
    the programmer wrote is dropped), which the controller obeys from then on: the executed
    path may be 0.5 mm off (LinuxCNC 2.9's real planner: 0.207 mm).  The summary must not
    claim ``<= 0.01``: the bound counts the program's own tolerance (>= the planner's 0.207)
    and a warning names it; repost's own part (CL deviation + the P it writes) stays in T."""
    src = tmp_path / "own.ngc"
    src.write_text(OWN_G64)
    out = tmp_path / "out.ngc"
    rc = main([str(src), "--dialect", "linuxcnc", "--points", "corner-aware", "-o", str(out)])
    err = capsys.readouterr().err
    assert rc == 0, err
    assert "G64 P0.5" in out.read_text()                    # kept as written
    import re

    m = re.search(r"executed-path bound ([0-9.]+) mm([^(]*)\(", err)
    assert m, err
    assert float(m.group(1)) >= 0.2, err    # the real planner: 0.207 (the model is within 1 %)
    assert "<= 0.01" not in m.group(2), err                 # no false claim
    assert "own G64 P0.5" in err, err                       # the warning says why


def test_degenerate_corner_samples_its_corner_point():
    """Tangents that agree although the corner angle says otherwise (nx_nurbs_fixed_contour:
    RP901 ValueError from a NaN bisector) give the corner point, finite."""
    import math

    import numpy as np

    from postproc.budget.lcnc import _arc_samples

    v = np.array([1.0, 2.0, 3.0])
    u = np.array([1.0, 0.0, 0.0])
    for alpha in (1e-6, math.pi):
        pts = _arc_samples(v, u, u.copy() if alpha < 1 else -u, 0.01, alpha, 0.001)
        assert np.isfinite(pts).all()


@pytest.mark.parametrize("own", ["G64", "G64 P0"])
def test_program_own_g64_without_tolerance_is_in_the_executed_path_bound(own, tmp_path, capsys):
    """``G64`` alone and ``G64 P0`` mean "best possible speed, no matter how far from the
    programmed point" (LinuxCNC 2.9's real planner on this zigzag: 0.207 mm off, the same as
    with P0.5); arcspiral.ngc of the corpus has ``g20 g64``.  The summary must not claim
    ``executed-path bound ... <= 0.01``."""
    import re

    src = tmp_path / "own.ngc"
    src.write_text(OWN_G64.replace("G64 P0.5", own))
    out = tmp_path / "out.ngc"
    rc = main([str(src), "--dialect", "linuxcnc", "--points", "corner-aware", "-o", str(out)])
    err = capsys.readouterr().err
    if rc == 0:
        m = re.search(r"executed-path bound ([0-9.]+) mm([^(]*)\(", err)
        assert m and "<= 0.01" not in m.group(2), err
        assert float(m.group(1)) >= 0.2, err        # the real planner: 0.207
    else:
        assert "RP702" in err


def test_real_cam_surface_posts_corner_aware_on_linuxcnc_by_default(corpus, tmp_path, capsys):
    """FreeCAD's 3D-surface program of the corpus, the default corner-aware post: refused
    (RP702 bound 0.013273 mm > 0.01) although the plan's second candidate (the CL points
    kept, G64 P0.009: predicted 113.72 s, the same as the first) is within the tolerance
    (``--points iso-chord`` posts exactly that: bound 0.0093)."""
    src = corpus / "gcode_cam" / "freecad_surface_Starlink_suport.nc"
    out = tmp_path / "out.ngc"
    rc = main([str(src), "--dialect", "linuxcnc", "--points", "corner-aware", "-o", str(out),
               "--jobs", "1", "--no-predict"])
    err = capsys.readouterr().err
    assert rc == 0, err


def test_whole_program_failing_the_check_falls_back_to_the_points_kept(tmp_path, monkeypatch,
                                                                        capsys):
    """The split is judged on the program's first CL points; when the whole program's
    regenerated points then fail the executed-path check (RP702), the post is made again
    with the points as programmed at the planned blend tolerance, with a warning, instead
    of refusing (QA-11).  The failing check is forced here: certify refuses regenerated
    points, as it did on freecad_surface_Starlink_suport.nc."""
    import postproc.budget.post as bp
    from postproc.errors import Code, ReposError

    real = bp.certify
    calls = []

    def certify(src, written, settings, *args, **kw):
        calls.append(settings.regen.points)
        if settings.regen.points != "original":
            raise ReposError(Code.TOLERANCE_EXCEEDED, "the executed path may leave the "
                             "tolerance: bound 0.0133 mm > --tolerance 0.01 mm", file=str(src))
        return real(src, written, settings, *args, **kw)

    monkeypatch.setattr(bp, "certify", certify)
    src = tmp_path / "zig.ngc"
    src.write_text(OWN_G64.replace("G64 P0.5\n", ""))
    out = tmp_path / "out.ngc"
    rc = main([str(src), "--dialect", "linuxcnc", "--points", "corner-aware", "-o", str(out),
               "--no-predict"])
    err = capsys.readouterr().err
    assert rc == 0, err
    assert calls == ["corner-aware", "original"], calls
    assert "on the whole program" in err and "kept the points" in err, err
    body = [ln for ln in out.read_text().splitlines() if ln.startswith(("G1", "X"))]
    assert len(body) >= 59                       # every programmed point is there


#: a helical bore of one and a half turns (LinuxCNC ``P2``; mix.ngc of the QA run): Fanuc
#: writes one helix block per turn, the intermediate Z rounded (-2.3333)
HELIX = """\
G21 G90 G17
G0 X10 Y10 Z5
G1 Z-1 F300
G2 X0 Y10 I-5 J0 Z-3 P2
G1 X0.3 Y10.7
G1 X0.9 Y11.1
G1 X1.7 Y11.3
G0 Z5
M2
"""



def test_fanuc_corner_aware_with_a_multi_turn_helix_is_not_refused_for_rounding(tmp_path, capsys):
    """``--dialect fanuc --points corner-aware`` keeps every point ("the controller's own corner
    tolerance 0.01 mm takes all of --tolerance"), yet fails RP702 bound 0.0101 > 0.01: the excess
    is the rounding of the helix split per turn, which ``--points original`` writes too."""
    src = tmp_path / "h.ngc"
    src.write_text(HELIX)
    out = tmp_path / "out.nc"
    assert main([str(src), "--dialect", "fanuc", "-o", str(tmp_path / "orig.nc")]) == 0
    capsys.readouterr()
    rc = main([str(src), "--dialect", "fanuc", "--points", "corner-aware", "-o", str(out)])
    err = capsys.readouterr().err
    assert "RP702" not in err and rc == 0, err
