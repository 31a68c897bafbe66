"""Output a target controller cannot run, found by QA posting LinuxCNC programs to Fanuc."""

from __future__ import annotations

import pytest

from postproc.cli import main

#: the shape of LinuxCNC's nc_files/3D_Chips.ngc: named parameters scaling every word
NAMED = """\
#<xscale> = 2.0
#<feed> = 300
G21 G90
G0 X0 Y0 Z5
G1 Z0 F[#<feed>]
G1 X[#<xscale>*5] Y1
G1 X[#<xscale>*6] Y2
M2
"""


@pytest.mark.parametrize("dialect", ["fanuc", "gnc62"])
def test_linuxcnc_named_parameters_do_not_reach_a_fanuc_program(dialect, tmp_path, capsys):
    """Fanuc custom macro B has numbered variables only: ``#<xscale> = 2.0`` is an alarm on
    the control.  repost evaluates every expression (the output has X10. and F300.), so the
    assignments are dead text there: leave them out (or refuse the post), never write them."""
    src = tmp_path / "named.ngc"
    src.write_text(NAMED)
    out = tmp_path / "out.nc"
    rc = main([str(src), "--dialect", dialect, "-o", str(out)])
    capsys.readouterr()
    if rc == 0:
        text = out.read_text()
        assert "X10." in text and "F300." in text
        assert "#<" not in text, text
        assert "(xscale = 2.0)" in text                 # kept, as a comment
    else:
        assert rc == 1 and not out.exists()


#: an inch program of short moves, units set on its first line (as arcspiral.ngc's ``g20``)
INCH_FIRST = "G20 G90 G17\nG0 X0 Y0 Z0.1\nG1 Z0 F200\n" + "".join(
    f"G1 X{1.5 * __import__('math').cos(i * 0.03) - 1.5:.5f} "
    f"Y{__import__('math').sin(i * 0.06):.5f}\n" for i in range(1, 120)) + "G0 Z1\nM2\n"


@pytest.mark.parametrize("points", ["iso-chord", "corner-aware"])
def test_linuxcnc_inch_blend_tolerance_is_never_written_as_p0(points, tmp_path, capsys):
    """LinuxCNC reads ``G64 P0`` as *no* tolerance (its real planner: 0.207 mm off on a 1 mm
    zigzag, the same as P0.5).  The blend tolerance of an inch program was quantized to P's
    3 inch decimals: 0.01 mm = 0.00039 in -> ``G64 P0.`` while the summary said
    "controller tolerance P 0.01 mm" (arcspiral.ngc), or no split fitted at all (RP702)."""
    import re

    src = tmp_path / "inch.ngc"
    src.write_text(INCH_FIRST)
    out = tmp_path / "out.ngc"
    rc = main([str(src), "--dialect", "linuxcnc", "--points", points, "-o", str(out)])
    err = capsys.readouterr().err
    assert rc == 0, err
    text = out.read_text()
    assert text.splitlines()[1].startswith("G20")
    p_in = float(re.match(r"G64 P([0-9.]+)", text).group(1))
    p_mm = float(re.search(r"controller tolerance P ([0-9.]+) mm", err).group(1))
    assert p_in > 0 and abs(p_in * 25.4 - p_mm) <= 0.0002, (text.splitlines()[0], p_mm)


def test_dialects_show_unknown_name_is_a_usage_error(capsys):
    """``repost dialects --show heidenhain`` said ``<input>:0:0: RP505`` and exit 1; the post
    command's unknown dialect is a usage error (exit 2) with the list (docs/cli.md)."""
    assert main(["dialects", "--show", "heidenhain"]) == 2
    err = capsys.readouterr().err
    assert "unknown dialect 'heidenhain'" in err and "linuxcnc" in err and "<input>" not in err


#: a row of three holes 5 mm apart, the RS274NGC way (LinuxCNC docs, G81 example with L)
INCREMENTAL_ROW = """\
G21 G90 G17
G0 X0 Y0 Z5
G91 G81 X5 Y0 Z-2 R-4 L3 F100
G80 G90
G0 Z10
M2
"""


@pytest.mark.parametrize("dialect", ["linuxcnc", "fanuc"])
def test_incremental_canned_cycle_with_repeats_is_posted(dialect, tmp_path, capsys):
    """``G91 G81 X5 Y0 Z-2 R-4 L3``: three holes at X5, X10, X15, read by repost (docs/input.md)
    and run by LinuxCNC and Fanuc (K3), but no dialect would write it."""
    src = tmp_path / "row.ngc"
    src.write_text(INCREMENTAL_ROW)
    out = tmp_path / "out.nc"
    rc = main([str(src), "--dialect", dialect, "-o", str(out)])
    assert rc == 0, capsys.readouterr().err
