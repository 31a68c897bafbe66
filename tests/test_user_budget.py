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
