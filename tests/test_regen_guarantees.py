"""The guarantee checks (postproc.regen.guarantees) detect every violation."""

import numpy as np

from _regen_helpers import s_curve
from postproc.regen.candidates import build_candidates
from postproc.regen.guarantees import check_run, hausdorff
from postproc.regen.isochord import farthest_chain


def test_hausdorff_of_offset_polylines():
    x = np.linspace(0, 10, 11)
    a = np.c_[x, 0 * x, 0 * x]
    b = np.c_[x[::2], 0 * x[::2] + 0.3, 0 * x[::2]]
    u = x / 10
    assert abs(hausdorff(a, u, b, u[::2]) - 0.3) < 1e-12
    # a bump in the middle of one segment of b is found although no vertex is there
    c = np.array([[0, 0, 0], [4.999, 0, 0], [5.0, 0.2, 0], [5.001, 0, 0], [10, 0, 0.0]])
    uc = c[:, 0] / 10
    assert abs(hausdorff(a, u, c, uc) - 0.2) < 2e-3


def _iso():
    sp = s_curve()
    c = build_candidates(sp, 0.01)
    idx = farthest_chain(c)
    return sp, c.sm.u[idx], c.sm.p[idx]


def test_check_run_accepts_iso_chord_and_rejects_violations():
    sp, u, p = _iso()
    ok = check_run(sp, u, p, u, p, tol_mm=0.01, fit_tol_mm=0.001)
    assert ok.ok and ok.max_chord_error_mm <= 0.01 and ok.max_deviation_mm < 1e-9
    # a segment over two iso-chord steps breaks the chord tolerance
    bad = check_run(sp, np.delete(u, 5), np.delete(p, 5, axis=0), u, p, tol_mm=0.01, fit_tol_mm=0.001)
    assert not bad.ok and "chord error" in bad.reason
    # moved end point
    q = p.copy()
    q[-1, 0] += 1e-6
    assert "end points" in check_run(sp, u, q, u, p, tol_mm=0.01, fit_tol_mm=0.001).reason
    # deviation from the input
    q = p.copy()
    q[10, 1] += 0.05
    r = check_run(sp, u, q, u, p, tol_mm=0.01, fit_tol_mm=0.001)
    expect = _brute_hausdorff(p[7:14], q[7:14])
    assert expect > 0.02
    assert "deviation" in r.reason and abs(r.max_deviation_mm - expect) < 2e-4
    # shortest block and --max-segment
    assert "shorter" in check_run(sp, u, p, u, p, tol_mm=0.01, fit_tol_mm=0.001, min_len_mm=2.0).reason
    assert "longer" in check_run(sp, u, p, u, p, tol_mm=0.01, fit_tol_mm=0.001, max_len_mm=5.0).reason


def _dense(poly, step=0.0005):
    out = [poly[:1]]
    for a, b in zip(poly[:-1], poly[1:]):
        n = max(1, int(np.ceil(np.linalg.norm(b - a) / step)))
        out.append(a + (np.arange(1, n + 1)[:, None] / n) * (b - a))
    return np.vstack(out)


def _brute_hausdorff(a, b):
    from scipy.spatial import cKDTree
    da, db = _dense(a), _dense(b)
    return max(cKDTree(db).query(da)[0].max(), cKDTree(da).query(db)[0].max())


def _exact_directed(a, b, step=0.0005):
    """max over a (sampled every ``step``) of the exact distance to b: every segment of b
    with an end within (distance to b's nearest vertex + longest segment) is tried, which
    includes the segment holding the nearest point."""
    from scipy.spatial import cKDTree

    from postproc.regen.guarantees import _seg_dist
    x = _dense(a, step)
    tree = cKDTree(b)
    r, _ = tree.query(x)
    reach = np.linalg.norm(np.diff(b, axis=0), axis=1).max()
    lists = tree.query_ball_point(x, r + reach)
    lens = np.array([len(v) for v in lists])
    owner = np.repeat(np.arange(len(x)), 2 * lens)
    v = np.concatenate([np.array(v) for v in lists])
    j = np.clip(np.concatenate([v - 1, v]), 0, len(b) - 2)
    j = j[np.argsort(np.concatenate([np.repeat(np.arange(len(x)), lens)] * 2), kind="stable")]
    d = _seg_dist(x[owner], b[j], b[j + 1])
    best = np.full(len(x), np.inf)
    np.minimum.at(best, owner, d)
    return best.max()


def test_certified_hausdorff_is_an_upper_bound_and_tight():
    # regenerated chords (coarse) against a noisy dense input polyline, both ways: the
    # certified bound is >= the exact distance of dense samples and within 1e-5 mm of it
    sp, u, p = _iso()
    rng = np.random.default_rng(2)
    ui = np.linspace(0, 1, 4001)
    inp = sp(ui)
    inp[1:-1] += rng.normal(0, 4e-4, (len(ui) - 2, 3))
    for a, ua, b, ub in ((p, u, inp, ui), (inp, ui, p, u)):
        from postproc.regen.guarantees import directed_hausdorff
        got = directed_hausdorff(a, ua, b, ub)
        exact = _exact_directed(a, b, step=0.005 if len(a) < len(b) else 0.05)
        assert got >= exact - 1e-12
        assert got <= exact + 2e-5
    # a mapping that points at the wrong part of b still gives an upper bound
    wrong = hausdorff(p, u[::-1].copy() * 0 + np.linspace(0, 1, len(u)) ** 3, inp, ui)
    assert wrong >= _exact_directed(p, inp, 0.005) - 1e-12
