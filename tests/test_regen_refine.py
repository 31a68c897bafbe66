"""Local search of objective auto against the motion model (postproc.regen.optimal.
refine_chain) and the batched model run it uses (postproc.regen.timing.batch_times_s)."""

import numpy as np
import pytest

from _regen_helpers import s_curve_candidates
from postproc.regen import choose_chain, fix_tail
from postproc.regen.objectives.corner_speed import CornerSpeed
from postproc.regen.chord import chord_error
from postproc.regen.optimal import refine_budget, refine_chain
from postproc.regen.timing import batch_times_s
from postproc.sim import load_profile, simulate_polyline

F = 15000.0


@pytest.fixture(scope="module")
def setup():
    sp, c, s, prof, min_len = s_curve_candidates(F)
    start = fix_tail(c, choose_chain(c, s, F, prof, CornerSpeed(penalty_s=3e-4)), min_len)
    return sp, c, s, prof, min_len, start


@pytest.mark.parametrize("name", ["linuxcnc-2.9", "fanuc-aicc", "gnc62-kmc400u"])
def test_batched_times_equal_one_simulation_per_polyline(setup, name):
    _, c, _, _, _, start = setup
    prof = load_profile(name)
    p = c.sm.p
    rng = np.random.default_rng(3)
    polys = [p[start], p[start[:40]], p[[0, 300, 700, c.m - 1]],
             np.vstack([p[start[-20:]], p[start[-20]][None, :] + [5.0, 0, 0]]),   # back near its start
             np.cumsum(rng.normal(0, 1, (30, 3)), axis=0)]
    polys.append(np.vstack([polys[-1][-1], polys[-1][-1] + [3.0, 4.0, 0]]))      # starts where the last ends
    for feed in (15000.0, 3000.0):
        want = [simulate_polyline(q, feed, prof).total_time_s for q in polys]
        assert batch_times_s(polys, feed, prof) == pytest.approx(want, rel=1e-12, abs=1e-12)


def test_refine_keeps_the_guarantees_and_is_faster(setup):
    sp, c, s, prof, min_len, start = setup
    p = c.sm.p
    t0 = simulate_polyline(p[start], F, prof).total_time_s
    max_points = len(start) + 20
    idx, t = refine_chain(c, start, F, prof, 3000, max_points, min_len)
    assert t == pytest.approx(simulate_polyline(p[idx], F, prof).total_time_s, abs=1e-9)
    assert t < t0 - 0.01                              # > 10 ms of 1.86 s (measured: ~24 ms)
    assert idx[0] == 0 and idx[-1] == c.m - 1 and len(idx) <= max_points
    assert all(b > a for a, b in zip(idx[:-1], idx[1:]))
    d = np.diff(idx)
    assert np.all(c.feas[np.array(idx[:-1]), d - 1])
    seg = np.linalg.norm(np.diff(p[idx], axis=0), axis=1)
    assert seg.min() >= min_len * (1 - 1e-9)
    assert chord_error(sp, c.sm.u[idx[:-1]], c.sm.u[idx[1:]]).max() <= s.tolerance_mm


def test_refine_budget_follows_the_slack_and_zero_budget_changes_nothing(setup):
    _, c, _, prof, min_len, start = setup
    assert refine_budget(1.0, 1.0) == 0 and refine_budget(1.0, 1.2) == 0
    assert 0 < refine_budget(1.01, 1.0) < refine_budget(1.05, 1.0)
    t0 = simulate_polyline(c.sm.p[start], F, prof).total_time_s
    assert refine_chain(c, start, F, prof, 0, len(start) + 20, min_len) == (start, pytest.approx(t0))


def test_a_piece_judged_between_its_neighbouring_moves(setup):
    from postproc.regen import auto_chain
    from postproc.regen.timing import with_context

    _, c, s, prof, _, _ = setup
    p = c.sm.p
    t0 = (p[1] - p[0]) / np.linalg.norm(p[1] - p[0])
    t1 = (p[-1] - p[-2]) / np.linalg.norm(p[-1] - p[-2])
    before = p[0] - np.outer(np.linspace(40.0, 0.0, 5), t0)        # straight run-in ...
    after = p[-1] + np.outer(np.linspace(0.0, 40.0, 5), t1)         # ... and run-out
    assert np.array_equal(with_context(p[:3], before, after)[4:7], p[:3])
    rest, _ = auto_chain(c, s, F, prof)
    ctx, t_ctx = auto_chain(c, s, F, prof, before=before, after=after)
    both = with_context(p[ctx], before, after)
    assert t_ctx == pytest.approx(simulate_polyline(both, F, prof).total_time_s, abs=1e-6)
    # joined at speed, the rest-to-rest winner (short blocks into the stops) is no better
    t_rest_in_ctx = simulate_polyline(with_context(p[rest], before, after), F, prof).total_time_s
    assert ctx != rest and t_ctx <= t_rest_in_ctx


def test_piece_time_in_context_and_the_bound_at_speed(setup):
    from postproc.regen import predicted_time_s, straight_bound_s

    _, c, _, prof, _, start = setup
    p = c.sm.p[start]
    assert predicted_time_s(p, F, prof) == pytest.approx(simulate_polyline(p, F, prof).total_time_s)
    t0 = (p[1] - p[0]) / np.linalg.norm(p[1] - p[0])
    t1 = (p[-1] - p[-2]) / np.linalg.norm(p[-1] - p[-2])
    before = p[0] - np.outer(np.linspace(40.0, 0.0, 5), t0)
    after = p[-1] + np.outer(np.linspace(0.0, 40.0, 5), t1)
    t_ctx = predicted_time_s(p, F, prof, before, after)
    length = np.linalg.norm(np.diff(p, axis=0), axis=1).sum()
    # joined at speed the piece is faster than rest to rest, and never beats L / F
    assert straight_bound_s(p, F, prof, at_speed=True) == pytest.approx(length / 250.0)
    assert length / 250.0 < t_ctx < predicted_time_s(p, F, prof) - 0.05
