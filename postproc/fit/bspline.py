"""Vectorised (rational) B-spline evaluation in numpy.

Basis functions by the Cox-de Boor triangle (Piegl & Tiller, *The NURBS Book*,
A2.1 FindSpan and A2.2 BasisFuns), evaluated for a whole parameter array at
once; curve points as in A3.1 (sum of the p+1 non-zero basis functions times
their control points); derivatives through the derivative curve (P&T eq. 3.8:
Q_i = p (P_{i+1} - P_i) / (U_{i+p+1} - U_{i+1})) and, for rational curves, the
quotient rule on the homogeneous curve (P&T eq. 4.8).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..jit import clip, kernel


def find_spans(knots: np.ndarray, degree: int, u: np.ndarray) -> np.ndarray:
    """Knot span index of every parameter (A2.1, vectorised): knots[s] <= u < knots[s+1],
    the last non-empty span for u at the end of the domain."""
    n = len(knots) - degree - 1          # number of control points
    s = np.searchsorted(knots, u, side="right") - 1
    return clip(s, degree, n - 1)


def basis_funs(knots: np.ndarray, degree: int, u: np.ndarray,
               spans: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Non-zero basis functions N_{s-p..s, p}(u) (A2.2), shape ``(len(u), p + 1)``."""
    u = np.asarray(u, dtype=float)
    if spans is None:
        spans = find_spans(knots, degree, u)
    return spans, basis_columns(knots, degree, u, spans, (degree,))[degree]


def basis_columns(knots: np.ndarray, degree: int, u: np.ndarray, spans: np.ndarray,
                  keep: tuple[int, ...]) -> dict[int, np.ndarray]:
    """The Cox-de Boor triangle of :func:`basis_funs`, keeping column ``j`` (the non-zero
    degree-j basis functions N_{s-j..s, j}(u), shape ``(len(u), j + 1)``) for every j in
    ``keep``: one pass gives the bases of a curve and of its derivative curves."""
    k = _TRIANGLE.get()
    if k is not None:
        tri = np.empty((u.shape[0], degree + 1, degree + 1))
        k(knots, degree, np.ascontiguousarray(u, dtype=float), spans.astype(np.int64), tri)
        return {j: tri[:, j, :j + 1] for j in keep}
    m = u.shape[0]
    N = np.zeros((m, degree + 1))
    N[:, 0] = 1.0
    out = {0: N[:, :1].copy()} if 0 in keep else {}
    left = np.empty((degree + 1, m))
    right = np.empty((degree + 1, m))
    for j in range(1, degree + 1):
        left[j] = u - knots[spans + 1 - j]
        right[j] = knots[spans + j] - u
        saved = np.zeros(m)
        for r in range(j):
            den = right[r + 1] + left[j - r]   # contains the (non-empty) span: > 0
            temp = N[:, r] / np.where(den != 0, den, 1.0)
            N[:, r] = saved + right[r + 1] * temp
            saved = left[j - r] * temp
        N[:, j] = saved
        if j in keep:
            out[j] = N[:, :j + 1].copy()
    return out


def _triangle_loop(knots, degree, u, spans, tri):
    """Compiled form of :func:`basis_columns` (the same operations in the same order):
    ``tri[i, j, :j + 1]`` = the degree-j column at ``u[i]``."""
    left = np.empty(degree + 1)
    right = np.empty(degree + 1)
    N = np.empty(degree + 1)
    for i in range(u.shape[0]):
        x = u[i]
        s = spans[i]
        N[0] = 1.0
        tri[i, 0, 0] = 1.0
        for j in range(1, degree + 1):
            left[j] = x - knots[s + 1 - j]
            right[j] = knots[s + j] - x
            saved = 0.0
            for r in range(j):
                den = right[r + 1] + left[j - r]
                temp = N[r] / (den if den != 0 else 1.0)
                N[r] = saved + right[r + 1] * temp
                saved = left[j - r] * temp
            N[j] = saved
            for r in range(j + 1):
                tri[i, j, r] = N[r]


def _combine_loop(N, ctrl, base, out):
    """Compiled form of :func:`_combine`."""
    w = N.shape[1]
    d = ctrl.shape[1]
    for i in range(N.shape[0]):
        b = base[i]
        for c in range(d):
            acc = N[i, 0] * ctrl[b, c]
            for r in range(1, w):
                acc = acc + N[i, r] * ctrl[b + r, c]
            out[i, c] = acc


def _spans_loop(knots, degree, u, spans):
    """Compiled form of :func:`find_spans` (binary search for ``searchsorted(side="right")``;
    NaN sorts last, as in numpy)."""
    nk = knots.shape[0]
    n = nk - degree - 1
    for i in range(u.shape[0]):
        x = u[i]
        if x != x:
            lo = nk
        else:
            lo, hi = 0, nk
            while lo < hi:
                mid = (lo + hi) // 2
                if knots[mid] <= x:
                    lo = mid + 1
                else:
                    hi = mid
        spans[i] = min(max(lo - 1, degree), n - 1)


def _points_loop(knots, degree, ctrl, u, out):
    """Compiled form of :func:`_eval_poly` (degree >= 1): spans, basis, sums."""
    m = u.shape[0]
    spans = np.empty(m, np.int64)
    _spans_loop(knots, degree, u, spans)
    tri = np.empty((m, degree + 1, degree + 1))
    _triangle_loop(knots, degree, u, spans, tri)
    _combine_loop(tri[:, degree, :], ctrl, spans - degree, out)


def _derivs2_loop(knots, degree, c0, c1, c2, u, o0, o1, o2):
    """Compiled form of :meth:`Spline.derivs` to order 2 (degree >= 2): one basis triangle,
    columns p, p-1, p-2 with the control points of the curve and its derivative curves."""
    m = u.shape[0]
    spans = np.empty(m, np.int64)
    _spans_loop(knots, degree, u, spans)
    tri = np.empty((m, degree + 1, degree + 1))
    _triangle_loop(knots, degree, u, spans, tri)
    base = spans - degree
    _combine_loop(tri[:, degree, :degree + 1], c0, base, o0)
    _combine_loop(tri[:, degree - 1, :degree], c1, base, o1)
    _combine_loop(tri[:, degree - 2, :degree - 1], c2, base, o2)


_TRIANGLE = kernel(_triangle_loop)
_COMBINE = kernel(_combine_loop)
_SPANS = kernel(_spans_loop)
_POINTS = kernel(_points_loop, uses=(_SPANS, _TRIANGLE, _COMBINE))
_DERIVS2 = kernel(_derivs2_loop, uses=(_SPANS, _TRIANGLE, _COMBINE))


def _combine(N: np.ndarray, ctrl: np.ndarray, base: np.ndarray) -> np.ndarray:
    """sum_r N[:, r] ctrl[base + r] (A3.1)."""
    k = _COMBINE.get()
    if k is not None:
        out = np.empty((N.shape[0], ctrl.shape[1]))
        k(N, np.ascontiguousarray(ctrl, dtype=float), base.astype(np.int64), out)
        return out
    out = N[:, :1] * ctrl[base]
    for r in range(1, N.shape[1]):
        out += N[:, r:r + 1] * ctrl[base + r]
    return out


def _eval_poly(knots: np.ndarray, degree: int, ctrl: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Non-rational B-spline points (A3.1 vectorised); ``ctrl`` shape (n, d)."""
    if degree == 0:
        s = find_spans(knots, 0, u)
        return ctrl[s]
    k = _POINTS.get()
    if k is not None:
        out = np.empty((u.shape[0], ctrl.shape[1]))
        k(knots, degree, np.ascontiguousarray(ctrl, dtype=float), np.ascontiguousarray(u, dtype=float), out)
        return out
    spans, N = basis_funs(knots, degree, u)
    return _combine(N, ctrl, spans - degree)


def _deriv_ctrl(knots: np.ndarray, degree: int, ctrl: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Control points and knots of the derivative curve (P&T eq. 3.8)."""
    p = degree
    den = knots[p + 1:p + len(ctrl)] - knots[1:len(ctrl)]
    diff = ctrl[1:] - ctrl[:-1]
    q = np.divide(p * diff, den[:, None], out=np.zeros_like(diff), where=den[:, None] > 0)
    return knots[1:-1], q


@dataclass(frozen=True)
class Spline:
    """A (rational) B-spline curve held in numpy arrays.

    ``knots``: full clamped knot vector; ``ctrl``: ``(n, 3)`` control points;
    ``weights``: ``(n,)`` or ``None`` (non-rational).
    """

    degree: int
    knots: np.ndarray
    ctrl: np.ndarray
    weights: np.ndarray | None = None

    @property
    def domain(self) -> tuple[float, float]:
        return float(self.knots[self.degree]), float(self.knots[-self.degree - 1])

    @cached_property
    def _homog(self) -> np.ndarray:
        if self.weights is None:
            return self.ctrl
        return np.hstack([self.ctrl * self.weights[:, None], self.weights[:, None]])

    @cached_property
    def _deriv_chain(self) -> list[tuple[np.ndarray, int, np.ndarray]]:
        """(knots, degree, ctrl) of the homogeneous curve and its first two derivatives."""
        chain = [(self.knots, self.degree, self._homog)]
        k, p, c = self.knots, self.degree, self._homog
        for _ in range(2):
            if p == 0:
                chain.append((k, 0, np.zeros_like(c)))
                continue
            k, c = _deriv_ctrl(k, p, c)
            p -= 1
            chain.append((k, p, c))
        return chain

    def __call__(self, u) -> np.ndarray:
        """Points at parameters ``u`` (array), shape ``(len(u), 3)``."""
        u = np.atleast_1d(np.asarray(u, dtype=float))
        h = _eval_poly(self.knots, self.degree, self._homog, u)
        if self.weights is None:
            return h
        return h[:, :3] / h[:, 3:4]

    def derivs(self, u, order: int = 2) -> list[np.ndarray]:
        """``[C(u), C'(u), C''(u)][:order + 1]`` (quotient rule when rational)."""
        u = np.atleast_1d(np.asarray(u, dtype=float))
        p = self.degree
        k = _DERIVS2.get() if order == 2 and p >= 2 else None
        if k is not None:
            hs = [np.empty((u.shape[0], c.shape[1])) for (_, _, c) in self._deriv_chain]
            k(self.knots, p, *(np.ascontiguousarray(c, dtype=float) for (_, _, c) in self._deriv_chain),
              np.ascontiguousarray(u), *hs)
        elif p >= order:
            # one basis triangle for the curve and its derivative curves: the derivative
            # curve of order k (knots U[k:-k], degree p-k, control points D_k,i) has basis
            # N'_{i,p-k} = N_{i+k,p-k} on U, so at span s it is column p-k of the same
            # triangle with control points D_k[s-p .. s-p+(p-k)]
            spans = find_spans(self.knots, p, u)
            cols = basis_columns(self.knots, p, u, spans, tuple(p - k for k in range(order + 1)))
            base = spans - p
            hs = [_combine(cols[p - k], c, base)
                  for k, (_, _, c) in enumerate(self._deriv_chain[:order + 1])]
        else:
            hs = [_eval_poly(k, q, c, u) for (k, q, c) in self._deriv_chain[:order + 1]]
        if self.weights is None:
            return hs
        w = [h[:, 3:4] for h in hs]
        a = [h[:, :3] for h in hs]
        c0 = a[0] / w[0]
        out = [c0]
        if order >= 1:
            c1 = (a[1] - w[1] * c0) / w[0]
            out.append(c1)
        if order >= 2:
            out.append((a[2] - 2 * w[1] * c1 - w[2] * c0) / w[0])
        return out

    def curvature(self, u) -> np.ndarray:
        """|C' x C''| / |C'|^3 at ``u``."""
        _, d1, d2 = self.derivs(u, 2)
        num = np.linalg.norm(np.cross(d1, d2), axis=1)
        den = np.linalg.norm(d1, axis=1) ** 3
        return np.divide(num, den, out=np.zeros_like(num), where=den > 0)

    # --- geomdl interchange -------------------------------------------------
    def to_geomdl(self):
        from .nurbs import make_curve
        w = None if self.weights is None else self.weights.tolist()
        return make_curve(self.degree, self.knots.tolist(), self.ctrl.tolist(), w)

    @classmethod
    def from_geomdl(cls, crv) -> "Spline":
        """From a geomdl ``BSpline.Curve`` / ``NURBS.Curve`` (2-D curves get z = 0)."""
        pts = np.array(crv.ctrlpts, dtype=float)
        if pts.shape[1] == 2:
            pts = np.hstack([pts, np.zeros((len(pts), 1))])
        w = getattr(crv, "weights", None)
        wa = None
        if w:
            wa = np.array(w, dtype=float)
            if np.allclose(wa, 1.0):
                wa = None
        return cls(int(crv.degree), np.array(crv.knotvector, dtype=float), pts, wa)


def arc_length_table(spline: Spline, n: int = 2049) -> tuple[np.ndarray, np.ndarray]:
    """(u, s): cumulative arc length at ``n`` parameters (Simpson on |C'|)."""
    a, b = spline.domain
    u = np.linspace(a, b, 2 * ((n - 1) // 2) + 1)
    sp = np.linalg.norm(spline.derivs(u, 1)[1], axis=1)
    h = u[1] - u[0]
    seg = (sp[0:-2:2] + 4 * sp[1:-1:2] + sp[2::2]) * h / 3
    s = np.concatenate([[0.0], np.cumsum(seg)])
    return u[::2], s
