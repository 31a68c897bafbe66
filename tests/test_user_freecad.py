"""``repost freecad-install`` as a FreeCAD user runs it (found by QA)."""

from __future__ import annotations

import shutil

import pytest

from postproc.cli import main


@pytest.mark.skipif(shutil.which("freecadcmd") is None, reason="FreeCAD's freecadcmd is not installed")
def test_install_into_a_relative_macro_dir_passes_its_own_check(tmp_path, monkeypatch, capsys):
    """``repost freecad-install --macro-dir Macro`` (a folder named relative to the current
    one) wrote the post, then its check loaded it in freecadcmd from a temporary folder,
    where the relative name points nowhere: "No module named 'repost_post'", exit 1."""
    monkeypatch.chdir(tmp_path)
    rc = main(["freecad-install", "--macro-dir", "Macro"])
    out, err = capsys.readouterr()
    assert (tmp_path / "Macro" / "repost_post.py").is_file()
    assert rc == 0, err
    assert "checked: repost post loaded in FreeCAD" in out
