"""Corner-transition models are a registry (``repost.corner_models.v1``, issue 15): the
built-ins register like plugins, the profile's ``transition`` key chooses one, and a new
model is one module (tests/plugin_corner_models.py) plus one entry point."""

from __future__ import annotations

import json
import subprocess
import sys
import warnings
from dataclasses import replace
from importlib import metadata
from pathlib import Path

import numpy as np
import pytest

from plugin_corner_models import ExactStop
from plugin_regen import FakeEntryPoint as _EP, plugin_env, regen_plugins
from postproc.errors import ReposError
from postproc.sim import corner_models, load_profile, simulate_polyline
from postproc.sim.corner_models.arc import Arc
from postproc.sim.corner_models.base import CornerModel
from postproc.sim.transitions import blend_distance_mm, corner_speed_mm_s

ZIGZAG = np.array([[0, 0, 0], [10, 0, 0], [10, 10, 0], [20, 10, 0], [20, 20, 0.0]])


def test_builtins_register_through_the_entry_point_group():
    eps = {ep.name: ep.value for ep in metadata.entry_points(group=corner_models.GROUP)}
    assert eps["arc"] == "postproc.sim.corner_models.arc:Arc"
    assert {"direct", "line", "arc", "spline", "linuxcnc"} <= set(corner_models.model_names())
    assert type(corner_models.get_model("arc")) is Arc
    prof = load_profile("fanuc-aicc")
    assert corner_models.model_for(prof).name == prof.transition == "direct"
    assert corner_models.model_for(load_profile("linuxcnc-2.9")).name == "linuxcnc"


def test_unknown_model_in_a_profile_is_rp602_listing_the_models():
    with pytest.raises(ReposError) as e:
        load_profile("fanuc-aicc", ["transition=exact-stop"])       # not installed here
    assert e.value.code == 602 and "transition" in e.value.message
    assert "direct" in e.value.message and "spline" in e.value.message


def test_double_registration_is_refused_naming_both_packages():
    eps = [_EP("arc", "postproc.sim.corner_models.arc:Arc", "repost", Arc),
           _EP("arc", "other_pkg:Arc", "repost-other", ExactStop)]
    with pytest.raises(ReposError) as e:
        corner_models.make_registry(eps)
    assert e.value.code == 616 and "'repost'" in e.value.message and "repost-other" in e.value.message
    reg = corner_models.make_registry(eps[:1])
    with pytest.raises(ReposError) as e:                             # the decorator too
        reg.register(name="arc")(ExactStop)
    assert e.value.code == 616
    reg.register(ExactStop)
    assert reg.load("exact-stop") is ExactStop and reg.names() == ["arc", "exact-stop"]


def test_a_broken_plugin_warns_naming_its_package_and_the_rest_work():
    eps = [_EP("arc", "postproc.sim.corner_models.arc:Arc", "repost", Arc),
           _EP("bad", "bad_pkg:Model", "repost-bad-model", ImportError("no such module")),
           _EP("odd", "odd_pkg:NotAModel", "repost-odd", dict)]
    reg = corner_models.make_registry(eps)
    with pytest.warns(corner_models.CornerModelPluginWarning, match="repost-bad-model"):
        assert reg.load("bad") is None
    with pytest.warns(corner_models.CornerModelPluginWarning, match="repost-odd"):
        assert reg.load("odd") is None
    assert reg.load("arc") is Arc
    assert issubclass(ExactStop, CornerModel)


def test_a_profile_naming_a_broken_plugin_is_rp616(monkeypatch):
    eps = [*metadata.entry_points(group=corner_models.GROUP),
           _EP("bad", "bad_pkg:Model", "repost-bad-model", ImportError("no such module"))]
    reg = corner_models.make_registry(eps)
    monkeypatch.setattr(corner_models, "registry", lambda: reg)
    corner_models.get_model.cache_clear()
    try:
        prof = load_profile("fanuc-aicc", ["transition=bad"])          # a registered name
        with pytest.warns(corner_models.CornerModelPluginWarning, match="repost-bad-model"):
            with pytest.raises(ReposError) as e:
                corner_speed_mm_s(1.0, 1.0, 0.5, prof)
        assert e.value.code == 616 and "repost-bad-model" in e.value.message
        assert corner_speed_mm_s(1.0, 1.0, 0.5, replace(prof, transition="arc")) > 0
    finally:
        corner_models.get_model.cache_clear()


def test_a_plugin_model_chosen_by_a_profile_is_used(tmp_path):
    with regen_plugins():
        assert "exact-stop" in corner_models.model_names()
        prof = load_profile("fanuc-aicc", ["transition=exact-stop"])
        assert type(corner_models.model_for(prof)).__name__ == "ExactStop"
        sim = simulate_polyline(ZIGZAG, 6000.0, prof)
        assert np.all(sim.plan.v_junction == 0.0)                    # rest at every turn
        assert float(blend_distance_mm(10.0, 10.0, 1.0, prof)) == 0.0
        assert corner_speed_mm_s(10.0, 10.0, 0.0, prof) == pytest.approx(prof.max_feed_mm_s)
        t_stop = sim.total_time_s
    t_direct = simulate_polyline(ZIGZAG, 6000.0, replace(prof, transition="direct")).total_time_s
    assert t_stop > t_direct


def _analyze(env, *args, cwd):
    proc = subprocess.run([sys.executable, "-m", "postproc.cli", "analyze", "--json", *args],
                          capture_output=True, text=True, env=env, cwd=cwd, timeout=120)
    return proc


def test_a_profile_file_naming_the_plugin_model_works_end_to_end(tmp_path):
    prog = tmp_path / "zig.nc"
    prog.write_text("G21 G90 G94\nG1 F6000 X0 Y0 Z0\n" +
                    "".join(f"X{x:g} Y{y:g} Z{z:g}\n" for x, y, z in ZIGZAG[1:]) + "M2\n")
    machine = tmp_path / "stop.toml"
    base = Path(corner_models.__file__).parents[1] / "profiles" / "fanuc-aicc.toml"
    text = base.read_text().replace('transition = "direct"', 'transition = "exact-stop"')
    assert 'transition = "exact-stop"' in text
    machine.write_text(text)
    times = {}
    for label, env in (("plugin", plugin_env()), ("none", None)):
        proc = _analyze(env, "--machine", str(machine), str(prog), cwd=tmp_path)
        if label == "none":                       # without the plugin installed: a located RP602
            assert proc.returncode != 0 and "RP602" in proc.stderr and "Traceback" not in proc.stderr
            continue
        assert proc.returncode == 0, proc.stderr
        times[label] = json.loads(proc.stdout)
    direct = _analyze(None, "--machine", "fanuc-aicc", str(prog), cwd=tmp_path)
    assert direct.returncode == 0, direct.stderr
    assert times["plugin"]["total_time_s"] > json.loads(direct.stdout)["total_time_s"] > 0
