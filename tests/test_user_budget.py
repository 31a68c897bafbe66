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


@pytest.mark.xfail(strict=True, reason="budget/lcnc.py _arc_samples divides by sin((pi - alpha)/2) "
                                       "= 0 at a 180 degree reversal: RP901 ZeroDivisionError")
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


@pytest.mark.xfail(strict=True, reason="pipeline.py certify slack = sqrt(3) * resolution_mm('mm') "
                                       "even for inch output: RP702 on a pure rounding")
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


@pytest.mark.xfail(strict=True, reason="budget/check.py executed_bound: the additive bound uses only "
                                       "the P repost writes, not the program's own later G64 P0.5; "
                                       "it claims 0.002 mm, LinuxCNC's planner runs 0.21 mm off")
def test_program_own_g64_is_in_the_executed_path_bound(tmp_path, capsys):
    """repost writes G64 P0.001 on line 1 and keeps the program's G64 P0.5 on line 3, which
    the controller obeys from then on: the executed path may be 0.5 mm off (LinuxCNC 2.9's
    real planner: 0.207 mm).  A post that claims ``executed-path bound ... <= 0.01`` is false:
    it must refuse (RP702) or not leave a blend tolerance above --tolerance in force."""
    src = tmp_path / "own.ngc"
    src.write_text(OWN_G64)
    out = tmp_path / "out.ngc"
    rc = main([str(src), "--dialect", "linuxcnc", "--points", "corner-aware", "-o", str(out)])
    err = capsys.readouterr().err
    if rc == 0:
        import re

        ps = [float(m) for m in re.findall(r"^G64 P([0-9.]+)", out.read_text(), re.M)]
        assert max(ps) <= 0.01, f"claims {err.splitlines()[-3:]} but leaves G64 P{max(ps)} in force"
    else:
        assert rc == 1 and "RP702" in err
