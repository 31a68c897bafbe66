"""5-axis CL input as a CAM engineer posts it (found by QA).

A CL file whose tool is tilted on a run of GOTOs must never come out as 3-axis
G-code that silently drops the tilt: either it goes through the machine's
kinematics (rotary words) or the post is refused with RP501 (docs/kinematics.md).
"""

from __future__ import annotations

import pytest

from postproc.cli import main

#: three GOTOs tilted 45 degrees about X: a run of G1 moves with one tool vector
TILTED_RUN = """\
PARTNO/TEST
UNITS/MM
LOADTL/1
SPINDL/5000,RPM,CLW
RAPID
GOTO/0,0,50,0,0,1
FEDRAT/1000,MMPM
GOTO/0,0,10,0,0,1
GOTO/10,0,10,0,-0.7071068,0.7071068
GOTO/20,0,10,0,-0.7071068,0.7071068
GOTO/30,0,10,0,0,1
END
"""


@pytest.mark.parametrize("dialect", ["fanuc", "linuxcnc", "rs274"])
def test_tilted_run_without_kinematics_is_refused_not_flattened(dialect, tmp_path, capsys):
    src = tmp_path / "five.apt"
    src.write_text(TILTED_RUN)
    out = tmp_path / "five.nc"
    rc = main([str(src), "--dialect", dialect, "-o", str(out)])
    err = capsys.readouterr().err
    assert rc == 1 and "RP501" in err, f"posted as 3-axis:\n{out.read_text() if out.exists() else ''}"
    assert not out.exists()


def test_tilted_run_with_kinematics_gets_rotary_words(tmp_path, capsys):
    """The same program with a 5-axis machine: A45 on the tilted moves (the good path)."""
    src = tmp_path / "five.apt"
    src.write_text(TILTED_RUN)
    out = tmp_path / "five.nc"
    assert main([str(src), "--dialect", "fanuc", "--machine", "gnc62-kmc400u", "-o", str(out)]) == 0
    assert "A45." in out.read_text()


@pytest.mark.parametrize("points", ["original", "iso-chord"])
def test_dialect_default_machine_carries_kinematics_for_any_points(points, tmp_path, capsys):
    """``--dialect gnc62`` alone: its default machine (gnc62-kmc400u, xyzac-trt) posts the
    tilted run through kinematics whatever ``--points`` (RP501 with ``original`` before)."""
    src = tmp_path / "five.apt"
    src.write_text(TILTED_RUN)
    out = tmp_path / "five.nc"
    rc = main([str(src), "--dialect", "gnc62", "--points", points, "-o", str(out)])
    assert rc == 0, capsys.readouterr().err
    assert "A45." in out.read_text()


@pytest.mark.parametrize("command", ["analyze", "parse"])
def test_repost_reads_its_own_fanuc_5axis_output(command, tmp_path, capsys):
    """``repost compare IN OUT`` / ``analyze OUT`` after a 5-axis Fanuc post (README:
    ``repost PART.cls --dialect fanuc --machine gnc62-kmc400u``) failed on the first block
    repost wrote itself, ``G43.4 H01``."""
    src = tmp_path / "five.apt"
    src.write_text(TILTED_RUN)
    out = tmp_path / "five.nc"
    assert main([str(src), "--dialect", "fanuc", "--machine", "gnc62-kmc400u", "-o", str(out)]) == 0
    capsys.readouterr()
    rc = main([command, str(out)])
    err = capsys.readouterr().err
    assert "RP110" not in err and rc == 0, err


def test_verify_5axis_linuxcnc_post_named_nc(tmp_path, capsys):
    """docs/kinematics.md's re-check, ``repost verify part.cls out.nc --machine ...``, of a
    LinuxCNC RTCP post (``M428``) written to ``.nc``: the output was read as generic RS274,
    which has no TCP block, so "FAIL tcp  TCP mode switched on 0 times"."""
    src = tmp_path / "five.apt"
    src.write_text(TILTED_RUN)
    out = tmp_path / "five.nc"
    machine = ["--machine", "linuxcnc-2.9", "--machine-set", "kinematics.type=xyzac-trt",
               "--machine-set", "kinematics.rtcp=true"]
    assert main([str(src), "--dialect", "linuxcnc", *machine, "-o", str(out)]) == 0
    assert "M428" in out.read_text()
    capsys.readouterr()
    rc = main(["verify", str(src), str(out), *machine])
    text = capsys.readouterr().out
    assert rc == 0, text
    assert "TCP mode switched on 1 times" in text
