"""One settings schema (issue 15): a setting declared once is a flag, a checked
settings-file key and a ``repost config`` row; nothing restates it."""

from __future__ import annotations

import ast
import dataclasses
from dataclasses import dataclass
from pathlib import Path

import pytest

from postproc import config, config_effective
from postproc.commands.parser import Parser
from postproc.errors import ReposError
from postproc.settings import declared, setting
from postproc.settings_cli import add_options

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class WidgetSettings:
    """A settings dataclass of a test stage: each field declared once."""

    count: int = setting(3, "widgets per run", flag="--widget-count", metavar="N", ge=1, le=9)
    mode: str = setting("fast", "how widgets are made", flag="--widget-mode",
                        choices=("fast", "slow"))
    gap_mm: float = setting(0.25, "gap between widgets", flag="--widget-gap", gt=0)
    shiny: bool = setting(False, "polish the widgets", flag="--shiny")
    internal: int = 7                      # not a setting: no option, no key


def _widget_parser() -> Parser:
    p = Parser(prog="repost widget")
    p.add_argument("inputs", nargs="*")
    add_options(p, WidgetSettings, ("count", "mode", "gap_mm", "shiny"))
    return p


def test_a_declared_setting_is_an_option_with_its_declared_default_and_range(capsys):
    p = _widget_parser()
    text = p.format_help()
    assert "--widget-count N" in text and "widgets per run (default 3)" in text
    assert "{fast,slow}" in text and "--internal" not in text
    args = p.parse_args([])
    assert (args.widget_count, args.widget_mode, args.widget_gap, args.shiny) == (
        3, "fast", 0.25, False)
    assert p.parse_args(["--widget-count", "9", "--shiny"]).widget_count == 9
    with pytest.raises(SystemExit) as e:
        p.parse_args(["--widget-count", "10"])
    assert e.value.code == 2 and "must be >= 1 and <= 9" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        p.parse_args(["--widget-gap", "0"])
    assert "must be a positive number" in capsys.readouterr().err


@pytest.mark.parametrize("text, line, col, words", [
    ("widget-count = 12\n", 1, 1, "must be >= 1 and <= 9"),
    ('\n\n   widget-mode = "medium"\n', 3, 4, 'is not one of fast, slow'),
    ('widget_count = "3"\n', 1, 1, "expected an integer"),
    ("widget-gap = -1.0\n", 1, 1, "must be > 0"),
    ("shiny = 1\n", 1, 1, "expected true or false"),
])
def test_the_same_declaration_checks_the_settings_file_located(tmp_path, text, line, col, words):
    (tmp_path / "repost.toml").write_text(text)
    with pytest.raises(ReposError) as e:
        config.parse_args(_widget_parser(), [], cwd=str(tmp_path))
    err = e.value
    assert (err.code, err.line, err.col) == (602, line, col), err.format()
    assert words in err.message and err.file == str(tmp_path / "repost.toml")
    assert err.format().splitlines()[1].strip() == text.strip().splitlines()[-1].strip()


def test_the_same_declaration_is_listed_by_repost_config(tmp_path):
    (tmp_path / "repost.toml").write_text('widget-mode = "slow"\nwidget-count = 5\n')
    path, rows = config_effective.effective(_widget_parser(), ["--shiny"], cwd=str(tmp_path))
    by = {k: (v, s) for k, v, s in rows}
    assert by["widget-mode"] == ("slow", f"{path}:1")
    assert by["widget-count"] == (5, f"{path}:2")
    assert by["widget-gap"] == (0.25, "default")
    assert by["shiny"] == (True, "command line")
    assert "internal" not in by and "inputs" not in by


def test_library_defaults_are_the_declarations():
    """The dataclass default, the option default and the listed default are one value."""
    s = declared(WidgetSettings)
    assert set(s) == {"count", "mode", "gap_mm", "shiny"}
    assert {k: v.default for k, v in s.items()} == {
        f.name: f.default for f in dataclasses.fields(WidgetSettings) if f.name in s}


def _literals(path: Path) -> list:
    """Every constant of a module: numbers, strings, and tuples of constants."""
    out = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Constant) and not isinstance(node.value, bool):
            out.append(node.value)
        elif isinstance(node, ast.Tuple) and node.elts and all(
                isinstance(e, ast.Constant) for e in node.elts):
            out.append(tuple(e.value for e in node.elts))
    return out


def test_the_post_command_restates_no_default_nor_choice():
    """commands/post.py names the settings it offers; their defaults (0.01, 0.001, 0.5,
    "original" ...) and choices (the points modes ...) live only in the declarations."""
    from postproc.commands import post
    from postproc.emit.settings import EmitSettings
    from postproc.parse.settings import ReadSettings
    from postproc.pipeline import PostSettings
    from postproc.regen.settings import RegenSettings

    lits = _literals(ROOT / "postproc" / "commands" / "post.py")
    restated = []
    for cls in (PostSettings, ReadSettings, RegenSettings, EmitSettings):
        for s in declared(cls).values():
            if not s.flag:
                continue
            if isinstance(s.default, float) and s.default in lits:
                restated.append((s.name, s.default))
            if isinstance(s.choices, tuple) and s.choices in lits:
                restated.append((s.name, s.choices))
    assert not restated, restated
    assert not hasattr(post, "POINTS")


def test_every_post_option_of_a_settings_class_comes_from_its_declaration():
    from postproc.commands.parser import build_parser
    from postproc.settings_cli import options_of

    parser = build_parser("post")
    opts = options_of(parser)
    for dest in ("tolerance", "fit_tolerance", "points", "weight", "judge", "fast_path",
                 "units", "program_number", "dialect", "verify", "machine_set",
                 "input_format", "apt_msys", "blend_tolerance", "output", "cl_tolerance"):
        assert dest in opts, dest
    assert opts["tolerance"].default == 0.01 and opts["points"].name == "points"


def test_regen_validate_is_derived_from_the_declarations():
    from postproc.regen.settings import RegenSettings

    for bad in ({"weight": 1.5}, {"judge": "sideways"}, {"samples_per_segment": 99},
                {"tolerance_mm": 0.0}, {"corner_angle_deg": 200.0}, {"points": "all"}):
        with pytest.raises(ReposError) as e:
            RegenSettings(**bad).validate()
        assert e.value.code == 402, bad
    assert RegenSettings(points="corner-aware").validate().points == "corner-aware"


def test_machine_table_is_checked_by_the_profile_declarations_and_not_rewritten(tmp_path):
    """[machine] keys are checked where they are (a nested [machine.kinematics] key too),
    and reach the profile as values, never as "k=v" text parsed a second time."""
    from postproc.commands.parser import build_parser
    from postproc.sim.profiles import load_profile

    (tmp_path / "repost.toml").write_text(
        'machine-set = ["lookahead_blocks=7"]\n'
        '[machine]\nname = "linuxcnc-2.9"\nmax_feed_mm_min = 9000\n'
        '[machine.kinematics]\ntype = "xyzac-trt"\na_limits_deg = [-90, 45]\n')
    args = config.parse_args(build_parser("post"), ["in.nc", "--machine-set",
                                                    "max_feed_mm_min=8000"], cwd=str(tmp_path))
    assert args.machine_set[0] == "lookahead_blocks=7" and args.machine_set[-1] == \
        "max_feed_mm_min=8000"
    assert not any(isinstance(x, str) for x in args.machine_set[1:-1])
    prof = load_profile(args.machine, args.machine_set)
    assert prof.max_feed_mm_min == 8000.0 and prof.kinematics.a_limits_deg == (-90.0, 45.0)
    assert prof.lookahead_blocks == 7                   # file first, command line last
    (tmp_path / "repost.toml").write_text(
        '[machine]\nname = "linuxcnc-2.9"\n[machine.kinematics]\ntype = "xyzac-trt"\n'
        "retract_mm = -1\n")
    with pytest.raises(ReposError) as e:
        config.parse_args(build_parser("post"), ["in.nc"], cwd=str(tmp_path))
    assert (e.value.code, e.value.line, e.value.col) == (602, 5, 1), e.value.format()
    assert "machine.kinematics.retract_mm" in e.value.message


def test_a_plugin_dialect_setting_is_known_everywhere_from_its_declaration(
        tmp_path, capsys, monkeypatch):
    """``acme`` (tests/plugins) declares ``banner`` once: a settings file's [dialect]
    table is checked by it (located), the post uses it, ``repost config`` and
    ``repost dialects --show`` list it; the built-in dialects do not have it."""
    from plugin_dialects import plugins_on_path

    from postproc.cli import main
    from postproc.dialects.base import SETTINGS

    assert "banner" not in SETTINGS
    src = tmp_path / "in.nc"
    src.write_text("G21 G90\nG0 X0 Y0 Z5\nG1 X10 F500\nM30\n")
    monkeypatch.chdir(tmp_path)
    with plugins_on_path():
        (tmp_path / "repost.toml").write_text('[dialect]\nname = "acme"\nbanner = "ACME"\n')
        assert main([str(src), "-o", "out.nc", "--no-predict"]) == 1
        err = capsys.readouterr().err
        assert err.startswith(f"{tmp_path / 'repost.toml'}:3:1: RP602 error: invalid value "
                              "for 'banner'"), err
        assert 'banner = "ACME"' in err and not (tmp_path / "out.nc").exists()
        (tmp_path / "repost.toml").write_text('[dialect]\nname = "acme"\nbanner = "(SHOP 7)"\n')
        assert main([str(src), "-o", "out.nc", "--no-predict"]) == 0
        assert "O0001 (SHOP 7)" in (tmp_path / "out.nc").read_text().splitlines()
        capsys.readouterr()
        assert main(["config"]) == 0
        assert 'dialect.banner = "(SHOP 7)"' in capsys.readouterr().out
        assert main(["dialects", "--show", "acme"]) == 0
        assert 'banner = "(ACME)"' in capsys.readouterr().out


def test_one_toml_loader_locates_syntax_errors_for_every_kind_of_file(tmp_path):
    from postproc.dialects import get_dialect
    from postproc.sim.profiles import load_profile

    bad = tmp_path / "bad.toml"
    bad.write_text('x = 1\ny = = 2\n')
    for load, what in ((lambda: config.load_config(str(bad)), "settings file"),
                       (lambda: get_dialect("fanuc", bad), "dialect config"),
                       (lambda: load_profile(str(bad)), "machine profile")):
        with pytest.raises(ReposError) as e:
            load()
        assert (e.value.code, e.value.line) == (604, 2), what
        assert e.value.message.startswith(f"{what} is not valid TOML")
        assert e.value.format().splitlines()[1].strip() == "y = = 2"


def test_dialect_table_errors_are_located_in_the_settings_file(tmp_path, capsys, monkeypatch):
    """A bad [dialect] key is RP601 at its line in repost.toml (was ``<config>:0:0``)."""
    from postproc.cli import main

    (tmp_path / "in.nc").write_text("G21 G90\nG0 X0 Y0 Z5\nG1 X10 F500\nM30\n")
    (tmp_path / "repost.toml").write_text('[dialect]\nname = "fanuc"\n\nblock_numbrs = true\n')
    monkeypatch.chdir(tmp_path)
    assert main(["in.nc", "-o", "out.nc", "--no-predict"]) == 1
    err = capsys.readouterr().err
    assert err.startswith(f"{tmp_path / 'repost.toml'}:4:1: RP601 error: unknown dialect "
                          "setting 'block_numbrs'"), err
    assert "did you mean block_numbers" in err and not (tmp_path / "out.nc").exists()
    assert main(["config"]) == 1 and ":4:1: RP601" in capsys.readouterr().err
