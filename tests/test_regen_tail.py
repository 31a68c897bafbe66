"""objective auto on LinuxCNC: the block into a stop runs at half acceleration (tp.c), so
auto also tries its winner with the last segment split (postproc.regen.tail.tail_variants)."""

import numpy as np
import pytest

from _regen_helpers import s_curve_candidates
from postproc.regen import auto_chain
from postproc.regen.tail import tail_variants

F = 15000.0


@pytest.fixture(scope="module")
def setup():
    _sp, c, s, prof, min_len = s_curve_candidates(F)
    return c, s, prof, min_len


def test_tail_variants_split_only_the_last_segment_into_feasible_blocks(setup):
    from postproc.regen.isochord import farthest_chain

    c, s, prof, min_len = setup
    idx = farthest_chain(c)
    out = tail_variants(c, idx, min_len)
    assert out, "the S-curve's last segment is long enough to split"
    for v in out:
        assert v[:-2] == idx[:-1] and v[-1] == c.m - 1 and len(v) == len(idx) + 1
        a, j, e = v[-3:]
        assert a < j < e
        assert c.feas[a, j - a - 1] and c.feas[j, e - j - 1]
        p = c.sm.p
        assert np.linalg.norm(p[e] - p[j]) >= min_len and np.linalg.norm(p[j] - p[a]) >= min_len
    # a chain whose last segment cannot hold two blocks is left alone
    assert tail_variants(c, idx[:-1] + [c.m - 1], 10 * np.linalg.norm(c.sm.p[-1] - c.sm.p[idx[-2]])) == []


def test_a_short_block_into_the_stop_is_faster_and_auto_never_loses_by_trying(setup):
    from postproc.regen.isochord import farthest_chain
    from postproc.sim import load_profile, simulate_polyline

    c, s, prof, min_len = setup
    p = c.sm.p
    iso = farthest_chain(c)                          # its last segment is long
    assert np.linalg.norm(p[-1] - p[iso[-2]]) > 1.0
    t_iso = simulate_polyline(p[iso], F, prof).total_time_s
    t_split = min(simulate_polyline(p[v], F, prof).total_time_s for v in tail_variants(c, iso, min_len))
    assert t_split < t_iso - 2e-3                    # half-rate decel of a long last block costs
    # LinuxCNC: auto with the split tried is never predicted slower than without
    plain, t_plain = auto_chain(c, s, F, prof, end_stop=False)
    tail, t_tail = auto_chain(c, s, F, prof, end_stop=True)
    assert t_tail <= t_plain
    assert simulate_polyline(p[tail], F, prof).total_time_s == pytest.approx(t_tail, abs=1e-6)
    # generic planners have no half-rate stop block: nothing is tried, same chain
    gen = load_profile("gnc62-kmc400u")
    assert auto_chain(c, s, F, gen, end_stop=True)[0] == auto_chain(c, s, F, gen, end_stop=False)[0]
