"""One figure, one saving: the compare plot's time saved equals the predicted times
printed beside it (QA-14: the map said 0.140 s on the S-curve against 2.439 -> 2.258 s)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from postproc.sim import plot_data
from postproc.sim.plot import plot_compare

ROOT = Path(__file__).resolve().parents[1]


def test_saved_map_and_elapsed_difference_sum_to_the_predicted_saving(tmp_path, monkeypatch):
    pytest.importorskip("matplotlib")
    from postproc.sim.profiles import load_profile
    from postproc.sim.run import simulate_file

    prof = load_profile("linuxcnc-2.9")
    assert prof.blend_overhead_s > 0          # the case: dead time per corner
    src = ROOT / "samples" / "s_lower_baseline_isochord_F15000.nc"
    out = tmp_path / "b.nc"
    from postproc.pipeline import PostSettings, post_file
    from postproc.regen.settings import RegenSettings

    post_file(str(src), str(out), PostSettings(dialect="linuxcnc", parallel_verify=False,
                                               regen=RegenSettings(points="corner-aware")))
    runs = [simulate_file(str(f), prof) for f in (src, out)]
    sims, trajs = [r[0] for r in runs], [r[1] for r in runs]
    seen = {}
    real_map, real_diff = plot_data.saved_map, plot_data.time_b_minus_a

    def spy_map(a, b, *k, **kw):
        seen["map"] = real_map(a, b, *k, **kw)[1].sum()
        return real_map(a, b, *k, **kw)

    def spy_diff(a, b):
        seen["diff"] = real_diff(a, b)[-1]
        return real_diff(a, b)

    import postproc.sim.plot_path as pp
    import postproc.sim.plot_signals as ps
    monkeypatch.setattr(pp, "saved_map", spy_map)
    monkeypatch.setattr(ps, "time_b_minus_a", spy_diff)
    plot_compare(sims, trajs, ("A", "B"), tmp_path / "c.png")
    predicted = sims[0].total_time_s - sims[1].total_time_s
    assert predicted > 0.1
    assert seen["map"] == pytest.approx(predicted, abs=1e-6)
    assert -seen["diff"] == pytest.approx(predicted, abs=1e-6)
    assert np.isfinite(seen["map"])
