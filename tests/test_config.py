"""Settings from TOML mapped generically onto argparse (postproc.config)."""

from __future__ import annotations

import argparse

import pytest

from postproc import config, config_effective
from postproc.errors import ReposError

COMMANDS = ("post", "analyze", "verify")


def _parser():
    p = argparse.ArgumentParser(prog="repost")
    p.add_argument("inputs", nargs="+")
    p.add_argument("-o", "--output")
    p.add_argument("--dialect", choices=["fanuc", "gnc62", "linuxcnc", "rs274"], default="rs274")
    p.add_argument("--points", choices=["original", "iso-chord", "corner-aware"],
                   default="original")
    p.add_argument("--tolerance", dest="tolerance_mm", type=float, default=0.01)
    p.add_argument("--program-number", type=int, default=None)
    p.add_argument("--no-verify", dest="verify", action="store_false")
    p.add_argument("--smoothing", action=argparse.BooleanOptionalAction, default=False)
    p.add_argument("--machine", default=None)
    p.add_argument("--machine-set", action="append", default=[])
    p.add_argument("--capture", nargs=3, default=None)
    p.add_argument("-v", "--verbose", action="count", default=0)
    p.add_argument("--jobs", type=lambda s: int(s) if int(s) > 0 else int("x"), default=None)
    return p


def _write(tmp_path, text, name="repost.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def _apply(tmp_path, text, command="post", name="repost.toml"):
    cfg = config.load_config(str(_write(tmp_path, text, name)))
    p = _parser()
    return p, config.apply_config(p, cfg, command, COMMANDS)


def _err(tmp_path, text, **kw) -> ReposError:
    with pytest.raises(ReposError) as ei:
        _apply(tmp_path, text, **kw)
    return ei.value


def test_key_positions_finds_tables_keys_dotted_quoted_and_inline():
    text = ('# c\nname = "x"\n\n[machine]\n  corner_tolerance_mm = 0.004\n'
            'a.b = 1\n"quoted key" = 2\nlist = [\n  1,\n  2,\n]\nafter = 3\n'
            '[dialect]\ncfg = { decimals = 3, n = "x" }\ns = """\nfake = 1\n"""\nz = 1\n')
    pos = config.key_positions(text)
    assert pos[("name",)] == (2, 1)
    assert pos[("machine",)] == (4, 2)
    assert pos[("machine", "corner_tolerance_mm")] == (5, 3)
    assert pos[("machine", "a", "b")] == (6, 1)
    assert pos[("machine", "quoted key")] == (7, 1)
    assert pos[("machine", "after")] == (12, 1)
    assert pos[("dialect", "cfg", "decimals")][0] == 14
    assert ("dialect", "fake") not in pos and pos[("dialect", "z")] == (18, 1)


def test_values_are_converted_by_each_action(tmp_path):
    p, ap = _apply(tmp_path, 'dialect = "fanuc"\ntolerance = 0.005\nprogram-number = 12\n'
                             'no-verify = true\nsmoothing = true\ncapture = ["A3", "D576", "C2"]\n'
                             'verbose = 2\njobs = 3\n')
    assert ap.values == {"dialect": "fanuc", "tolerance_mm": 0.005, "program_number": 12,
                         "verify": False, "smoothing": True, "capture": ["A3", "D576", "C2"],
                         "verbose": 2, "jobs": 3}
    args = p.parse_args(["in.nc"])
    assert (args.dialect, args.tolerance_mm, args.verify, args.jobs) == ("fanuc", 0.005, False, 3)
    assert ap.sources["tolerance_mm"].endswith("repost.toml:2")
    # dest spellings work too: `verify = false`, `tolerance_mm = ...`
    _, ap2 = _apply(tmp_path, "verify = false\ntolerance_mm = 0.02\n")
    assert ap2.values == {"verify": False, "tolerance_mm": 0.02}


def test_command_line_wins(tmp_path):
    _write(tmp_path, 'dialect = "fanuc"\ntolerance = 0.005\n[machine]\nname = "gnc62-kmc400u"\n'
                     'corner_tolerance_mm = 0.004\n')
    p = _parser()
    args = config.parse_args(p, ["in.nc", "--tolerance", "0.02", "--machine-set",
                                 "corner_tolerance_mm=0.003"], cwd=str(tmp_path))
    assert args.dialect == "fanuc" and args.tolerance_mm == 0.02
    assert args.machine == "gnc62-kmc400u"
    # file overrides first (checked (key, value) pairs, never written back out as text),
    # command line after: the later --machine-set wins
    assert args.machine_set == [("corner_tolerance_mm", 0.004), "corner_tolerance_mm=0.003"]
    src = args.config_sources
    assert src["tolerance_mm"] == "command line"
    assert src["dialect"] == f"{tmp_path / 'repost.toml'}:1"
    assert src["machine"] == f"{tmp_path / 'repost.toml'}:4"
    assert src["machine_set"].endswith(" + command line") and src["points"] == "default"


def test_unknown_key_is_located_with_a_suggestion(tmp_path):
    e = _err(tmp_path, 'dialect = "fanuc"\n\n  tolerence = 0.01\n')
    assert e.code == 601
    text = e.format()
    assert text.startswith(f"{tmp_path / 'repost.toml'}:3:3: RP601 error: unknown setting "
                           "'tolerence' for repost post")
    assert "  tolerence = 0.01" in text and "did you mean tolerance?" in text


@pytest.mark.parametrize("text, line, col, words", [
    ('dialect = "heidenhain"\n', 1, 1, "is not one of fanuc"),
    ('tolerance = "fine"\n', 1, 1, "expected a number"),
    ("program-number = 1.5\n", 1, 1, "expected an integer"),
    ("no-verify = 1\n", 1, 1, "expected true or false"),
    ('x = 1\n' if False else 'points = "original"\njobs = 0\n', 2, 1, "jobs"),
    ('capture = ["A3"]\n', 1, 1, "expected 3 values"),
    ('dialect = ["fanuc"]\n', 1, 1, "expected a single value"),
    ("verbose = -1\n", 1, 1, "expected a count"),
])
def test_bad_values_are_located(tmp_path, text, line, col, words):
    e = _err(tmp_path, text)
    assert e.code == 602 and (e.line, e.col) == (line, col) and words in e.message, e.format()


def test_positionals_and_unknown_sections(tmp_path):
    e = _err(tmp_path, 'inputs = ["a.nc"]\n')
    assert e.code == 601 and "command-line argument" in e.message
    e = _err(tmp_path, 'dialect = "fanuc"\n[machien]\nx = 1\n')
    assert e.code == 601 and e.line == 2 and "unknown section [machien]" in e.message


def test_command_sections_apply_to_their_command_only(tmp_path):
    text = 'dialect = "fanuc"\n[analyze]\ntolerance = 0.5\n'
    _, post = _apply(tmp_path, text, "post")
    _, ana = _apply(tmp_path, text, "analyze")
    assert post.values == {"dialect": "fanuc"}
    assert ana.values == {"tolerance_mm": 0.5}
    assert ana.sources["tolerance_mm"].endswith(":3")


def test_machine_section_is_validated_against_the_profile(tmp_path):
    _, ap = _apply(tmp_path, '[machine]\nname = "linuxcnc-2.9"\nmax_feed_mm_min = 18000\n'
                             "axis_max_accel_mm_s2 = [1000, 1000, 500]\n")
    assert ap.values["machine"] == "linuxcnc-2.9"
    assert ap.machine == {"max_feed_mm_min": 18000.0,
                          "axis_max_accel_mm_s2": (1000.0, 1000.0, 500.0)}
    assert ap.values["machine_set"] == [("max_feed_mm_min", 18000.0),
                                        ("axis_max_accel_mm_s2", (1000.0, 1000.0, 500.0))]
    e = _err(tmp_path, "[machine]\nmax_feed_mm_mn = 1\n")
    assert e.code == 601 and e.line == 2 and "max_feed_mm_min" in (e.hint or "")
    e = _err(tmp_path, '[machine]\n\nmax_accel_mm_s2 = "fast"\n')
    assert e.code == 602 and e.line == 3 and "expected a number" in e.message
    e = _err(tmp_path, "[machine]\nmax_accel_mm_s2 = -5\n")       # the profile's own range check
    assert e.code == 602 and e.line == 2


def test_machine_overrides_reach_the_real_profile_loader(tmp_path):
    from postproc.sim.profiles import load_profile
    _, ap = _apply(tmp_path, '[machine]\nname = "linuxcnc-2.9"\ncorner_tolerance_mm = 0.004\n'
                             "axis_max_accel_mm_s2 = [1000, 1000, 500]\n")
    prof = load_profile(ap.values["machine"], ap.values["machine_set"])
    assert prof.corner_tolerance_mm == 0.004
    assert prof.axis_max_accel_mm_s2 == (1000.0, 1000.0, 500.0)


def test_dialect_section_passes_settings_through(tmp_path):
    _, ap = _apply(tmp_path, '[dialect]\nname = "fanuc"\ndecimals = 3\nblock_numbers = true\n')
    assert ap.values == {"dialect": "fanuc"}
    assert ap.dialect == {"decimals": 3, "block_numbers": True}
    assert ap.extra_sources["dialect.decimals"].endswith(":3")


def test_pyproject_tool_table_and_precedence(tmp_path):
    _write(tmp_path, '[project]\nname = "x"\n\n[tool.repost]\ndialect = "gnc62"\n'
                     "[tool.repost.machine]\nmax_feed_mm_min = 9000\n", "pyproject.toml")
    assert config.find_config(str(tmp_path)) == str(tmp_path / "pyproject.toml")
    args = config.parse_args(_parser(), ["in.nc"], cwd=str(tmp_path))
    assert args.dialect == "gnc62"
    assert args.config_sources["dialect"] == f"{tmp_path / 'pyproject.toml'}:5"
    assert args.config_machine == {"max_feed_mm_min": 9000.0}
    assert args.machine_set == [("max_feed_mm_min", 9000.0)]
    e = _err(tmp_path, '[tool.repost]\ndialekt = "x"\n', name="pyproject.toml")
    assert e.code == 601 and e.line == 2
    _write(tmp_path, 'dialect = "fanuc"\n')                  # repost.toml wins
    assert config.find_config(str(tmp_path)) == str(tmp_path / "repost.toml")
    other = _write(tmp_path, 'dialect = "linuxcnc"\n', "other.toml")
    args = config.parse_args(_parser(), ["in.nc", "--config", str(other)], cwd=str(tmp_path))
    assert args.dialect == "linuxcnc" and args.config_path == str(other)


def test_pyproject_without_tool_table_is_not_a_config(tmp_path):
    _write(tmp_path, '[project]\nname = "x"\n', "pyproject.toml")
    assert config.find_config(str(tmp_path)) is None
    args = config.parse_args(_parser(), ["in.nc"], cwd=str(tmp_path))
    assert args.config_path is None and args.config_sources["dialect"] == "default"


def test_unreadable_and_invalid_files_are_rp604(tmp_path):
    with pytest.raises(ReposError) as ei:
        config.load_config(str(tmp_path / "missing.toml"))
    assert ei.value.code == 604 and "No such file" in ei.value.message
    with pytest.raises(ReposError) as ei:
        config.load_config(str(tmp_path))                   # a directory: EISDIR
    assert ei.value.code == 604
    p = _write(tmp_path, 'dialect = "fanuc"\ntolerance = = 1\n')
    with pytest.raises(ReposError) as ei:
        config.load_config(str(p))
    assert ei.value.code == 604 and ei.value.line == 2 and ei.value.col > 0
    assert "tolerance = = 1" in ei.value.format()
    p.write_bytes(b'dialect = "\xff"\n')
    with pytest.raises(ReposError) as ei:
        config.load_config(str(p))
    assert ei.value.code == 604 and "UTF-8" in ei.value.message


def test_effective_lists_every_option_with_its_source(tmp_path):
    _write(tmp_path, 'dialect = "fanuc"\n[machine]\ncorner_tolerance_mm = 0.004\n')
    path, rows = config_effective.effective(_parser(), ["--points", "corner-aware"], cwd=str(tmp_path))
    by = {k: (v, s) for k, v, s in rows}
    assert by["dialect"] == ("fanuc", f"{path}:1")
    assert by["points"] == ("corner-aware", "command line")
    assert by["tolerance"] == (0.01, "default")
    assert by["verify"] == (True, "default")
    assert by["machine.corner_tolerance_mm"] == (0.004, f"{path}:3")
    text = config_effective.format_effective(path, rows, "post")
    assert 'dialect = "fanuc"' in text and "# command line" in text
    assert "inputs" not in by


def test_every_real_command_option_can_come_from_the_file(tmp_path):
    """No list of options: every option of every real command, written into the
    file with its default value, is accepted and gives back that value."""
    from postproc.cli import COMMANDS, build_parser
    checked = 0
    for name in COMMANDS:
        try:
            parser = build_parser(name)
        except ImportError:
            continue                       # that command is not in this build yet
        lines = [] if name == "post" else [f"[{name}]"]
        expect = {}
        for a in parser._actions:
            if (not a.option_strings or a.dest in ("help", "version", "config")
                    or a.default is None or a.default is argparse.SUPPRESS
                    or not isinstance(a.default, (bool, int, float, str, list, tuple))):
                continue
            key = a.dest.replace("_", "-")
            if isinstance(a.default, (list, tuple)) and not a.default:
                continue
            lines.append(f"{key} = {config._toml(a.default)}")
            expect[a.dest] = a.default
        cfg_path = _write(tmp_path, "\n".join(lines) + "\n", f"{name}.toml")
        applied = config.apply_config(parser, config.load_config(str(cfg_path)), name)
        for dest, value in expect.items():
            got = applied.values[dest]
            assert (list(got) if isinstance(got, tuple) else got) == (
                list(value) if isinstance(value, tuple) else value), (name, dest)
            checked += 1
    if checked == 0:
        pytest.skip("no command modules in this build yet")


def test_repost_config_command(tmp_path, monkeypatch, capsys):
    pytest.importorskip("postproc.commands.post", reason="the post command is not built yet")
    from postproc.cli import main
    _write(tmp_path, 'dialect = "fanuc"\n[machine]\nname = "linuxcnc-2.9"\n'
                     "corner_tolerance_mm = 0.004\n")
    monkeypatch.chdir(tmp_path)
    assert main(["config", "--", "--tolerance", "0.02"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[1] == f"# settings file: {tmp_path / 'repost.toml'}"
    by = {ln.split(" = ")[0]: ln for ln in out[2:]}
    assert by["dialect"].endswith(f"# {tmp_path / 'repost.toml'}:1")
    assert by["tolerance"].startswith("tolerance = 0.02") and by["tolerance"].endswith(
        "# command line")
    assert by["points"].endswith("# default")
    assert by["machine.corner_tolerance_mm"].endswith(":4")
    (tmp_path / "repost.toml").write_text("tolerence = 1\n")
    assert main(["config"]) == 1
    assert "repost.toml:1:1: RP601 error: unknown setting 'tolerence'" in capsys.readouterr().err
    assert main(["config", "--command", "nope"]) == 2


def test_config_drives_a_real_post(tmp_path, monkeypatch, corpus):
    """What cli.main does once wired: parse with the file, then run the post command."""
    post = pytest.importorskip("postproc.commands.post", reason="the post command is not built yet")
    from postproc.cli import build_parser
    import shutil
    shutil.copy(corpus / "linuxcnc" / "3dtest.ngc", tmp_path / "in.ngc")
    _write(tmp_path, 'dialect = "fanuc"\nprogram-number = 42\nno-predict = true\n'
                     '[machine]\nname = "linuxcnc-2.9"\ncorner_tolerance_mm = 0.004\n')
    monkeypatch.chdir(tmp_path)
    args = config.parse_args(build_parser("post"), ["in.ngc", "-o", "out.nc"])
    settings = post.build_settings(args)
    assert settings.dialect == "fanuc" and settings.emit.program_number == 42
    assert settings.machine == "linuxcnc-2.9"
    assert ("corner_tolerance_mm", 0.004) in settings.machine_set
    assert post.run(args) == 0
    assert (tmp_path / "out.nc").read_text().startswith("%\nO0042")
