"""Small things a user meets on the command line (found by QA)."""

from __future__ import annotations

from postproc.cli import main
from postproc.errors import Code, ReposError


def test_repost_help_is_the_help(tmp_path, capsys, monkeypatch):
    """``repost help`` printed "-o OUT is required" (it was read as an input file named
    help); ``repost help post`` is the post command's help.  A file named ``help`` in the
    current folder is still an input."""
    monkeypatch.chdir(tmp_path)
    assert main(["help"]) == 0
    assert "commands" in capsys.readouterr().out.lower()
    try:
        main(["help", "verify"])
    except SystemExit as exc:                 # argparse's --help exits 0
        assert exc.code == 0
    assert "usage" in capsys.readouterr().out.lower()
    (tmp_path / "help").write_text("G0 X0\nM2\n")
    assert main(["help"]) == 2                # an input without -o: the usual usage error
    assert "-o OUT is required" in capsys.readouterr().err


def test_located_error_columns_are_one_based():
    """A located error with a line but no column said ``file:5:0:``; columns count from 1."""
    err = ReposError(Code.NOT_WRITABLE_IN_DIALECT, "x", file="a.nc", line=5, source_line="G1 X")
    assert err.format().startswith("a.nc:5:1: RP")
    assert ReposError(Code.NOT_WRITABLE_IN_DIALECT, "x", file="a.nc").format().startswith("a.nc:0:0:")


def test_an_empty_registry_says_how_to_fill_it():
    """A stale install (entry points of a new plugin group missing) refused every value
    with "... is not one of " and an empty list."""
    import dataclasses

    import pytest

    from postproc.settings import check, declared, setting

    @dataclasses.dataclass(frozen=True)
    class S:
        model: str = setting("arc", "a registered name", choices=lambda: ())

    with pytest.raises(ValueError, match="pip install -e"):
        check(declared(S)["model"], "arc")


def test_an_unknown_machine_is_a_usage_error(tmp_path, capsys):
    """``--machine nosuch`` said ``<input>:0:0: RP603`` and exit 1, a pseudo-location for a
    command-line mistake; it is a usage error (exit 2) naming the built-ins, as an unknown
    dialect is."""
    src = tmp_path / "a.nc"
    src.write_text("G0 X0\nG1 X1 F100\nM2\n")
    rc = main([str(src), "--machine", "linuxcnc-2.8", "-o", str(tmp_path / "o.nc")])
    err = capsys.readouterr().err
    assert rc == 2 and "unknown machine profile" in err and "linuxcnc-2.9" in err, err
    assert not (tmp_path / "o.nc").exists()
