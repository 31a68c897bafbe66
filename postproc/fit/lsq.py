"""Penalised least-squares cubic B-spline approximation with adaptive knots.

Piegl & Tiller, *The NURBS Book* section 9.4.1 (least-squares curve
approximation with fixed end points) with a small second-difference penalty
on the control points (Eilers & Marx P-splines) so every system is regular;
the normal equations are banded (bandwidth p) and solved with
``scipy.linalg.solveh_banded``.  Parameters start as chord-length or
centripetal (P&T eq. 9.4-9.6); after a solve, |C(u_k) - Q_k| (an upper bound of
the point's distance to the curve) is checked first, and only when it exceeds
the tolerance are the parameters corrected by Newton point projection (P&T
eq. 6.3), so the error measured is the true distance where it matters.  Knots are inserted (at the median parameter
of the offending points of a span) until every point is within the tolerance, up
to :data:`MAX_CTRL_PER_POINT` control points per data point (more spans than points
is fine: the penalty keeps the system regular; coarse CAM rows with sharp bends
need it).
"""

from __future__ import annotations

import numpy as np

from ..jit import clip, kernel

from .bspline import _DERIVS2, _POINTS, _SPANS, _TRIANGLE, Spline, basis_funs, find_spans
from .bspline import _derivs2_loop, _points_loop, _spans_loop, _triangle_loop  # noqa: F401  (called by kernels)

#: knot insertion stops beyond this many control points per data point (plus the degree)
MAX_CTRL_PER_POINT = 2


def chord_params(q: np.ndarray, kind: str = "chord") -> np.ndarray:
    """Normalised parameters of the data points (chord-length or centripetal)."""
    d = np.linalg.norm(np.diff(q, axis=0), axis=1)
    if kind == "centripetal":
        d = np.sqrt(d)
    s = np.concatenate([[0.0], np.cumsum(d)])
    if s[-1] <= 0:
        return np.linspace(0.0, 1.0, len(q))
    return s / s[-1]


def initial_knots(u: np.ndarray, n_spans: int, degree: int = 3) -> np.ndarray:
    """Clamped knot vector with interior knots at parameter quantiles of the data."""
    n_spans = max(1, min(n_spans, len(u) - 1))
    inner = np.quantile(u, np.linspace(0, 1, n_spans + 1)[1:-1]) if n_spans > 1 else np.empty(0)
    inner = np.unique(inner[(inner > 0) & (inner < 1)])
    return np.concatenate([np.zeros(degree + 1), inner, np.ones(degree + 1)])


def _band_add_loop(band, start, coef):
    """Compiled form of :func:`_band_add` (per band entry the same sums in the same order
    as ``np.bincount``, then added to the band)."""
    ku = band.shape[0] - 1
    n = band.shape[1]
    w = coef.shape[1]
    temp = np.empty(n)
    for r in range(w):
        for s in range(r, w):
            off = s - r
            if off > ku:
                continue
            temp[:] = 0.0
            for k in range(coef.shape[0]):
                col = start[k] + s
                if col < n:
                    temp[col] += coef[k, r] * coef[k, s]
            for c in range(n):
                band[ku - off, c] += temp[c]


def _rhs_loop(start, N, q, rhs):
    """Compiled form of the right-hand side of :func:`solve_lsq` (``np.bincount`` order)."""
    n = rhs.shape[0]
    rhs[:, :] = 0.0
    for c in range(q.shape[1]):
        for k in range(N.shape[0]):
            for r in range(N.shape[1]):
                col = start[k] + r
                if col < n:
                    rhs[col, c] += N[k, r] * q[k, c]


def _system_loop(q, u, knots, degree, sq_smooth, band, rhs):
    """Compiled form of the normal equations of :func:`solve_lsq` (band and right-hand side,
    the penalty and the fixed end points; the same operations in the same order)."""
    m = u.shape[0]
    n = band.shape[1]
    ku = band.shape[0] - 1
    spans = np.empty(m, np.int64)
    _spans_loop(knots, degree, u, spans)
    tri = np.empty((m, degree + 1, degree + 1))
    _triangle_loop(knots, degree, u, spans, tri)
    N = np.ascontiguousarray(tri[:, degree, :])
    start = spans - degree
    band[:, :] = 0.0
    _band_add_loop(band, start, N)
    _rhs_loop(start, N, q, rhs)
    if sq_smooth > 0 and n >= 3:
        d2 = np.empty((n - 2, 3))
        for k in range(n - 2):
            d2[k, 0] = 1.0 * sq_smooth
            d2[k, 1] = -2.0 * sq_smooth
            d2[k, 2] = 1.0 * sq_smooth
        _band_add_loop(band, np.arange(n - 2), d2)
    for t in range(2):
        fixed = 0 if t == 0 else n - 1
        src = 0 if t == 0 else q.shape[0] - 1
        for off in range(1, ku + 1):
            j = fixed + off
            if j < n:
                b = band[ku - off, j]
                for c in range(q.shape[1]):
                    rhs[j, c] -= b * q[src, c]
                band[ku - off, j] = 0.0
            i = fixed - off
            if i >= 0:
                b = band[ku - off, fixed]
                for c in range(q.shape[1]):
                    rhs[i, c] -= b * q[src, c]
                band[ku - off, fixed] = 0.0
        band[ku, fixed] = 1.0
        for c in range(q.shape[1]):
            rhs[fixed, c] = q[src, c]


_BAND_ADD = kernel(_band_add_loop)
_RHS = kernel(_rhs_loop)
_SYSTEM = kernel(_system_loop, uses=(_SPANS, _TRIANGLE, _BAND_ADD, _RHS))


def _band_add(band: np.ndarray, start: np.ndarray, coef: np.ndarray) -> None:
    """Add sum_k coef_k coef_k^T (rows starting at column ``start``) into upper band storage."""
    kb = _BAND_ADD.get()
    if kb is not None:
        kb(band, start.astype(np.int64), np.ascontiguousarray(coef, dtype=float))
        return
    ku = band.shape[0] - 1
    n = band.shape[1]
    w = coef.shape[1]
    for r in range(w):
        for s in range(r, w):
            off = s - r
            if off > ku:
                continue
            col = start + s
            band[ku - off] += np.bincount(col, weights=coef[:, r] * coef[:, s], minlength=n)[:n]


def solve_lsq(q: np.ndarray, u: np.ndarray, knots: np.ndarray, degree: int,
              smooth: float) -> np.ndarray:
    """Control points minimising sum |C(u_k) - Q_k|^2 + smooth * sum |D2 P|^2
    with P_0 = Q_0 and P_last = Q_last fixed."""
    n = len(knots) - degree - 1
    ku = max(degree, 2)
    ks = _SYSTEM.get()
    if ks is not None:
        band = np.empty((ku + 1, n))
        rhs = np.empty((n, q.shape[1]))
        ks(np.ascontiguousarray(q, dtype=float), np.ascontiguousarray(u, dtype=float), knots,
           degree, float(np.sqrt(smooth)) if smooth > 0 else 0.0, band, rhs)
        return _solve_band(band, rhs)
    spans, N = basis_funs(knots, degree, u)
    start = spans - degree
    band = np.zeros((ku + 1, n))
    _band_add(band, start, N)
    rhs = np.empty((n, q.shape[1]))
    kr = _RHS.get()
    if kr is not None:
        kr(start.astype(np.int64), np.ascontiguousarray(N), np.ascontiguousarray(q, dtype=float), rhs)
    else:
        idx = (start[:, None] + np.arange(degree + 1)[None, :]).ravel()
        for c in range(q.shape[1]):
            rhs[:, c] = np.bincount(idx, weights=(N * q[:, c:c + 1]).ravel(), minlength=n)[:n]
    if smooth > 0 and n >= 3:
        d2 = np.tile([1.0, -2.0, 1.0], (n - 2, 1)) * np.sqrt(smooth)
        _band_add(band, np.arange(n - 2), d2)
    # fix the end control points (symmetric elimination in band storage)
    x0, x1 = q[0], q[-1]
    for fixed, val in ((0, x0), (n - 1, x1)):
        for off in range(1, ku + 1):
            j = fixed + off
            if j < n:                          # a[fixed, j] stored at band[ku-off, j]
                rhs[j] -= band[ku - off, j] * val
                band[ku - off, j] = 0.0
            i = fixed - off
            if i >= 0:                         # a[i, fixed] stored at band[ku-off, fixed]
                rhs[i] -= band[ku - off, fixed] * val
                band[ku - off, fixed] = 0.0
        band[ku, fixed] = 1.0
        rhs[fixed] = val
    return _solve_band(band, rhs)


_PBSV: list = []


def _solve_band(band: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """``scipy.linalg.solveh_banded(band, rhs, lower=False, check_finite=False)``: LAPACK
    ``dpbsv`` (Cholesky of the upper band), called directly without the wrapper's checks."""
    if not _PBSV:
        from scipy.linalg import get_lapack_funcs

        _PBSV.append(get_lapack_funcs(("pbsv",), (band, rhs))[0])
    _c, x, info = _PBSV[0](band, rhs, lower=0, overwrite_ab=0, overwrite_b=0)
    if info > 0:
        from numpy.linalg import LinAlgError

        raise LinAlgError(f"{info}th leading minor not positive definite")
    if info < 0:
        raise ValueError(f"illegal value in {-info}th argument of internal pbsv")
    return x


def project_params(sp: Spline, q: np.ndarray, u: np.ndarray, iterations: int = 3,
                   settle_mm: float = 1e-9) -> np.ndarray:
    """Newton point projection (P&T eq. 6.3) of every data point; ends stay at the domain ends.
    Stops early once no point moves along the curve by more than ``settle_mm``
    (|step| |C'|: Newton converges quadratically, the next step would be far smaller)."""
    a, b = sp.domain
    u = u.copy()
    kp = _PROJECT.get() if sp.degree >= 2 and sp.weights is None else None
    if kp is not None:
        ch = sp._deriv_chain
        kp(sp.knots, sp.degree, ch[0][2], ch[1][2], ch[2][2], np.ascontiguousarray(q, dtype=float),
           u, a, b, iterations, settle_mm * settle_mm)
        u[0], u[-1] = a, b
        return np.maximum.accumulate(u)
    for _ in range(iterations):
        c, d1, d2 = sp.derivs(u, 2)
        r = c - q
        f = np.einsum("ij,ij->i", r, d1)
        sq = np.einsum("ij,ij->i", d1, d1)
        df = sq + np.einsum("ij,ij->i", r, d2)
        step = np.divide(f, df, out=np.zeros_like(f), where=df > 0)
        u = clip(u - step, a, b)
        if float(np.max(step * step * sq, initial=0.0)) <= settle_mm * settle_mm:
            break
    u[0], u[-1] = a, b
    return np.maximum.accumulate(u)


def _project_loop(knots, degree, c0, c1, c2, q, u, a, b, iterations, settle2):
    """Compiled form of the Newton steps of :func:`project_params` (``u`` updated in place;
    einsum's order over three terms, (x0 y0 + x2 y2) + x1 y1)."""
    m = u.shape[0]
    o0 = np.empty((m, 3))
    o1 = np.empty((m, 3))
    o2 = np.empty((m, 3))
    for _ in range(iterations):
        _derivs2_loop(knots, degree, c0, c1, c2, u, o0, o1, o2)
        mx = 0.0
        for i in range(m):
            r0, r1, r2 = o0[i, 0] - q[i, 0], o0[i, 1] - q[i, 1], o0[i, 2] - q[i, 2]
            f = (r0 * o1[i, 0] + r2 * o1[i, 2]) + r1 * o1[i, 1]
            sq = (o1[i, 0] * o1[i, 0] + o1[i, 2] * o1[i, 2]) + o1[i, 1] * o1[i, 1]
            df = sq + ((r0 * o2[i, 0] + r2 * o2[i, 2]) + r1 * o2[i, 1])
            step = f / df if df > 0 else 0.0
            v = u[i] - step
            v = a if v < a else v
            u[i] = b if v > b else v
            t = step * step * sq
            if t > mx or t != t:
                mx = t
        if mx <= settle2:
            break


_PROJECT = kernel(_project_loop, uses=(_DERIVS2,))


def _new_knots(knots: np.ndarray, spans: np.ndarray, u: np.ndarray, min_width: float) -> np.ndarray:
    """The knot inserted into each span ``s`` of ``spans`` wider than ``min_width``: the
    median of the parameters strictly inside it (two or more), else the span's midpoint.
    ``u`` is non-decreasing (chord parameters, projections made monotone), so the
    parameters of a span are one slice and its median the middle element(s) -- the
    value ``np.median`` gives."""
    lo, hi = knots[spans], knots[spans + 1]
    i0 = np.searchsorted(u, lo, side="right")
    cnt = np.searchsorted(u, hi, side="left") - i0
    mid = i0 + cnt // 2
    top = u[np.minimum(mid, len(u) - 1)]
    below = u[clip(mid - 1, 0, len(u) - 1)]
    med = np.where(cnt % 2 == 1, top, (below + top) / 2)
    half = 0.5 * (lo + hi)
    cand = np.where(cnt >= 2, med, half)
    cand = np.where((lo < cand) & (cand < hi), cand, half)
    return cand[hi - lo > min_width]


def _dist_loop(knots, degree, ctrl, u, q, dist):
    """Compiled form of :func:`_vertex_dist` (norm's order, (x0^2 + x1^2) + x2^2)."""
    c = np.empty((u.shape[0], 3))
    _points_loop(knots, degree, ctrl, u, c)
    for i in range(u.shape[0]):
        e0, e1, e2 = c[i, 0] - q[i, 0], c[i, 1] - q[i, 1], c[i, 2] - q[i, 2]
        dist[i] = np.sqrt((e0 * e0 + e1 * e1) + e2 * e2)


_DIST = kernel(_dist_loop, uses=(_POINTS,))


def _vertex_dist(sp: Spline, q: np.ndarray, u: np.ndarray) -> np.ndarray:
    """|C(u_k) - Q_k| of every data point (non-rational ``sp``)."""
    k = _DIST.get() if sp.degree >= 1 and q.shape[1] == 3 else None
    if k is None:
        return np.linalg.norm(sp(u) - q, axis=1)
    dist = np.empty(len(u))
    k(sp.knots, sp.degree, np.ascontiguousarray(sp.ctrl, dtype=float), np.ascontiguousarray(u, dtype=float),
      np.ascontiguousarray(q, dtype=float), dist)
    return dist


def fit_points(q: np.ndarray, *, tol_mm: float, degree: int = 3, params: str = "chord",
               smooth: float = 1e-6, points_per_span: int = 8, max_iter: int = 40
               ) -> tuple[Spline, np.ndarray, float, int, np.ndarray]:
    """Fit ``q`` (m, 3); return (spline, parameter of every point, max distance, iterations,
    |C(u_k) - Q_k| of every point).

    Raises ``ValueError`` when the tolerance cannot be met (the caller turns it
    into RP301 or passes the run through)."""
    m = len(q)
    if m < 2:
        raise ValueError("need at least two points")
    u = chord_params(q, params)
    if m <= degree + 1:
        # too few points for a least-squares cubic: interpolate with a lower degree
        degree = max(1, m - 1)
    knots = initial_knots(u, max(1, (m - 1) // points_per_span), degree)
    length = float(np.sum(np.linalg.norm(np.diff(q, axis=0), axis=1)))
    # penalty in units of length^2 of the data: scale so it is small against the data term
    lam = smooth * m
    err = np.inf
    for it in range(1, max_iter + 1):
        ctrl = solve_lsq(q, u, knots, degree, lam)
        sp = Spline(degree, knots, ctrl)
        # |C(u_k) - Q_k| at the parameters of the solve bounds the point's distance to the
        # curve from above: when it is within the tolerance no projection is needed
        dist = _vertex_dist(sp, q, u)
        err = float(dist.max())
        if err <= tol_mm:
            return sp, u, err, it, dist
        u = project_params(sp, q, u)
        dist = _vertex_dist(sp, q, u)
        err = float(dist.max())
        if err <= tol_mm:
            return sp, u, err, it, dist
        bad = dist > tol_mm
        spans = find_spans(knots, degree, u[bad])
        new = _new_knots(knots, np.unique(spans), u, 1e-12 * max(1.0, length))
        if not len(new):
            break
        knots = np.sort(np.concatenate([knots, new]))
        if len(knots) - degree - 1 > MAX_CTRL_PER_POINT * m + degree:
            break
    raise ValueError(f"refit did not reach {tol_mm} mm (max distance {err:.4g} mm)")
