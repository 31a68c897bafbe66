"""numpy B-spline evaluation (postproc.fit.bspline) cross-checked against geomdl."""

import numpy as np
import pytest

from _regen_helpers import s_curve
from postproc.fit import Spline
from postproc.fit.bspline import basis_funs, find_spans


def test_points_and_derivatives_match_geomdl():
    sp = s_curve()
    crv = sp.to_geomdl()
    u = np.linspace(0, 1, 257)
    ref = np.array(crv.evaluate_list(list(u)))
    assert np.abs(sp(u) - ref).max() < 1e-9
    for uu in (0.0, 0.123, 0.461, 0.9, 1.0):
        d_ref = np.array(crv.derivatives(uu, 2))
        d = np.array([x[0] for x in sp.derivs([uu], 2)])
        scale = np.abs(d_ref).max(axis=1, keepdims=True) + 1
        assert np.all(np.abs(d - d_ref) / scale < 1e-9), uu


def test_rational_curve_matches_geomdl():
    # quarter circle as a rational quadratic: exact radius 10
    w = np.array([1.0, np.sqrt(0.5), 1.0])
    sp = Spline(2, np.array([0, 0, 0, 1, 1, 1.0]), np.array([[10, 0, 0], [10, 10, 0], [0, 10, 0.0]]), w)
    crv = sp.to_geomdl()
    u = np.linspace(0, 1, 101)
    assert np.abs(sp(u) - np.array(crv.evaluate_list(list(u)))).max() < 1e-9
    assert np.abs(np.linalg.norm(sp(u), axis=1) - 10).max() < 1e-9
    assert np.abs(sp.curvature(u) - 0.1).max() < 1e-7
    back = Spline.from_geomdl(crv)
    assert np.allclose(back.weights, w)


def test_basis_is_partition_of_unity_and_spans_valid():
    sp = s_curve()
    u = np.concatenate([np.linspace(0, 1, 1001), sp.knots[3:-3]])
    spans, N = basis_funs(sp.knots, 3, u)
    assert np.allclose(N.sum(axis=1), 1.0)
    assert (N >= -1e-15).all()
    assert spans.min() >= 3 and spans.max() <= len(sp.ctrl) - 1
    assert find_spans(sp.knots, 3, np.array([1.0]))[0] == len(sp.ctrl) - 1


def test_make_curve_rejects_bad_definition():
    from postproc.errors import ReposError
    from postproc.fit.nurbs import make_curve

    with pytest.raises(ReposError) as e:
        make_curve(3, [0, 0, 0, 1, 1, 1], [[0, 0], [1, 0], [2, 0], [3, 0]])
    assert e.value.code == 205


def test_shared_basis_derivatives_equal_the_derivative_curves():
    # Spline.derivs evaluates C, C', C'' from one basis triangle; the reference evaluates
    # each derivative curve (P&T eq. 3.8) with its own knots and basis
    from postproc.fit.bspline import _eval_poly

    rng = np.random.default_rng(5)
    for p in (2, 3, 4):
        n = 15
        kn = np.concatenate([np.zeros(p + 1), np.sort(rng.random(n - p - 1)), np.ones(p + 1)])
        kn[p + 3] = kn[p + 4]                        # a double interior knot
        for w in (None, rng.random(n) + 0.5):
            sp = Spline(p, kn, rng.random((n, 3)), w)
            u = np.concatenate([rng.random(500), [0.0, 1.0, kn[p + 3]]])
            got = sp.derivs(u, 2)
            hs = [_eval_poly(k, q, c, u) for (k, q, c) in sp._deriv_chain]
            if w is not None:
                wt, a = [h[:, 3:4] for h in hs], [h[:, :3] for h in hs]
                c0 = a[0] / wt[0]
                c1 = (a[1] - wt[1] * c0) / wt[0]
                hs = [c0, c1, (a[2] - 2 * wt[1] * c1 - wt[2] * c0) / wt[0]]
            for g, h in zip(got, hs):
                assert np.abs(g - h).max() <= 1e-9 * max(1.0, np.abs(h).max())
