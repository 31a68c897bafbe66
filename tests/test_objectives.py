"""Point-choice objectives are a registry (``repost.objectives.v1``, issue 15): the built-ins
register like plugins, ``--objective`` names one, the portfolios are parameterised instances,
and a new objective is one module (tests/plugin_objectives.py) plus one entry point."""

from __future__ import annotations

import subprocess
import sys
from importlib import metadata
from pathlib import Path

import numpy as np
import pytest

from _regen_helpers import lcnc_profile, s_curve
from plugin_objectives import LeastTurn
from plugin_regen import FakeEntryPoint as _EP, plugin_env, regen_plugins
from postproc.errors import ReposError
from postproc.pipeline import PostSettings, post_file
from postproc.regen import RegenSettings, choose_chain, objectives, regenerate_curve
from postproc.regen.candidates import build_candidates
from postproc.regen.objectives.angle_cap import AngleCap
from postproc.regen.objectives.auto import AUTO_PORTFOLIO, Auto
from postproc.regen.objectives.corner_speed import CornerSpeed
from postproc.regen.objectives.iso_chord import IsoChord
from postproc.regen.objectives.paper import Paper
from postproc.regen.portfolio import GROUP_ALTERNATIVES

SAMPLE = Path(__file__).resolve().parents[1] / "samples" / "s_lower_baseline_isochord_F15000.nc"
USER_NAMES = ("angle-cap", "auto", "corner-speed", "optimal", "paper")
F = 15000.0


@pytest.fixture(scope="module")
def cands():
    s = RegenSettings(points="corner-aware")
    min_len = F / 60.0 * lcnc_profile().min_block_time_s
    return build_candidates(s_curve(), s.tolerance_mm, per_segment=s.samples_per_segment,
                            min_len_mm=min_len, max_len_mm=s.max_segment_mm)


def test_builtins_register_through_the_entry_point_group():
    eps = {ep.name: ep.value for ep in metadata.entry_points(group=objectives.GROUP)}
    assert eps["angle-cap"] == "postproc.regen.objectives.angle_cap:AngleCap"
    assert objectives.objective_names() == USER_NAMES        # the --objective names of before
    assert objectives.objective_for(RegenSettings()) == Auto()
    assert objectives.objective_for(RegenSettings(objective="paper")) == Paper()


def test_portfolios_are_parameterised_instances(cands):
    assert CornerSpeed(penalty_s=3e-4) in AUTO_PORTFOLIO and AngleCap(cap_deg=2.0) in GROUP_ALTERNATIVES
    assert len(set(AUTO_PORTFOLIO)) == len(AUTO_PORTFOLIO) and AUTO_PORTFOLIO[-1] == IsoChord()
    s, prof = RegenSettings(points="corner-aware", angle_cap_deg=2.0), lcnc_profile()
    # a parameter left None comes from the settings; an own parameter wins over them
    assert choose_chain(cands, s, F, prof, AngleCap()) == choose_chain(cands, s, F, prof, "angle-cap")
    assert AngleCap(cap_deg=1.0).chain(cands, s, F, prof) != AngleCap().chain(cands, s, F, prof)
    assert choose_chain(cands, s, F, prof, Paper(weight=0.3)) == \
        choose_chain(cands, RegenSettings(points="corner-aware", weight=0.3), F, prof, "paper")


def test_unknown_objective_is_rp402_naming_the_registered_ones(tmp_path):
    with pytest.raises(ReposError) as e:
        RegenSettings(points="corner-aware", objective="least-turn").validate()   # not installed
    assert e.value.code == 402 and "least-turn" in e.value.message
    assert e.value.hint == "use " + "|".join(USER_NAMES)
    with pytest.raises(ReposError) as e:
        RegenSettings(objective="iso-chord").validate()       # --points iso-chord, not an objective
    assert e.value.code == 402


def test_double_registration_is_refused_naming_both_packages():
    eps = [_EP("paper", "postproc.regen.objectives.paper:Paper", "repost", Paper),
           _EP("paper", "other_pkg:Paper", "repost-other", LeastTurn)]
    with pytest.raises(ReposError) as e:
        objectives.make_registry(eps)
    assert e.value.code == 403 and "'repost'" in e.value.message and "repost-other" in e.value.message
    reg = objectives.make_registry(eps[:1])
    with pytest.raises(ReposError) as e:
        reg.register(name="paper")(LeastTurn)
    assert e.value.code == 403
    with pytest.raises(TypeError):
        reg.register(name="x")(dict)


def test_a_broken_plugin_warns_naming_its_package_and_using_it_is_rp403(monkeypatch):
    eps = [*metadata.entry_points(group=objectives.GROUP),
           _EP("broken", "broken_pkg:Objective", "repost-broken-objective", ImportError("gone"))]
    reg = objectives.make_registry(eps)
    monkeypatch.setattr(objectives, "registry", lambda: reg)
    objectives.objective_for.cache_clear()
    with pytest.warns(objectives.ObjectivePluginWarning, match="repost-broken-objective"):
        with pytest.raises(ReposError) as e:
            RegenSettings(points="corner-aware", objective="broken").validate()
    assert e.value.code == 403 and "repost-broken-objective" in e.value.message
    RegenSettings(points="corner-aware", objective="paper").validate()      # the rest work
    objectives.objective_for.cache_clear()


def test_the_plugin_objective_chooses_the_points(tmp_path, cands):
    with regen_plugins():
        assert "least-turn" in objectives.objective_names()
        s = RegenSettings(points="corner-aware", objective="least-turn").validate()
        assert type(objectives.objective_for(s)).__name__ == "LeastTurn"
        prof = lcnc_profile()
        r = regenerate_curve(s_curve(), s, F, prof)
        assert r.idx == regenerate_curve(s_curve(), s, F, prof, mode=LeastTurn()).idx
        assert r.idx != regenerate_curve(s_curve(), s, F, prof, mode="paper").idx
        outs = {}
        for name in ("least-turn", "angle-cap"):
            dst = tmp_path / f"{name}.nc"
            res = post_file(str(SAMPLE), str(dst), PostSettings(
                dialect="linuxcnc", parallel_verify=False,
                regen=RegenSettings(points="corner-aware", objective=name)))
            assert res.verified and res.runs >= 1
            outs[name] = dst.read_text()
        assert outs["least-turn"] != outs["angle-cap"]


def _post(env, *args, cwd):
    return subprocess.run([sys.executable, "-m", "postproc.cli", str(SAMPLE), *args],
                          capture_output=True, text=True, env=env, cwd=cwd, timeout=300)


def test_objective_plugin_is_a_cli_name_end_to_end(tmp_path):
    out = tmp_path / "o.nc"
    args = ("-o", str(out), "--dialect", "linuxcnc", "--points", "corner-aware",
            "--objective", "least-turn", "--jobs", "2")
    proc = _post(plugin_env(), *args, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert out.exists() and sum(1 for ln in out.read_text().splitlines() if ln.startswith("X")) > 10
    out.unlink()
    proc = _post(None, *args, cwd=tmp_path)   # not installed: a usage error naming the choices
    assert proc.returncode == 2 and "least-turn" in proc.stderr and "angle-cap" in proc.stderr
    assert "Traceback" not in proc.stderr and not out.exists()
    helps = {label: subprocess.run([sys.executable, "-m", "postproc.cli", "--help-post"],
                                   capture_output=True, text=True, env=env, timeout=120).stdout
             for label, env in (("plugin", plugin_env()), ("none", None))}
    assert "least-turn" in " ".join(helps["plugin"].split())     # the help lists the registry
    assert "least-turn" not in helps["none"] and "corner-speed" in helps["none"]
