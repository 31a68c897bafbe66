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


@pytest.mark.xfail(strict=True, reason="emit: param events are copied as written (docs/dialects.md), "
                                       "so LinuxCNC '#<name> = v' reaches a Fanuc program")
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
    else:
        assert rc == 1 and not out.exists()
