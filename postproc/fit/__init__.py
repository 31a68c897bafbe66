"""NURBS refit of runs: the only package that imports geomdl.

``fit_run(run, FitSettings) -> FitResult`` fits a cubic B-spline (a NURBS with
unit weights) through the run's end points exactly and within
``fit_tolerance_mm`` of every CL point (``postproc.fit.lsq``), and checks that
it stays within ``chord_tolerance_mm`` of the input polyline (no wiggles).
``FitResult.curve`` is the geomdl ``NURBS.Curve`` (built on first access);
``FitResult.spline`` the numpy form used by the regeneration stage.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import Code, ReposError
from ..jit import clip, kernel
from ..model import Run
from .bspline import Spline, arc_length_table
from .lsq import fit_points

__all__ = ["FitSettings", "FitResult", "LazyCurve", "Spline", "fit_run", "fit_polyline", "dump_curve",
           "polyline_deviation", "leaves_polyline"]


@dataclass(frozen=True)
class FitSettings:
    """Refit settings (mm).  ``params``: ``chord`` or ``centripetal`` parameters."""

    fit_tolerance_mm: float = 0.001
    chord_tolerance_mm: float = 0.01     # the curve must stay this close to the input polyline
    degree: int = 3
    params: str = "chord"
    smooth: float = 1e-6                 # second-difference penalty weight (per point)
    points_per_span: int = 8             # initial knot density
    max_iterations: int = 40


@dataclass
class FitResult:
    """A fitted run: ``spline`` (numpy), ``params`` (curve parameter of every polyline
    vertex, start included), ``max_error_mm`` (largest vertex distance),
    ``max_polyline_dev_mm`` (largest distance of the curve to the input polyline)."""

    spline: Spline
    params: np.ndarray
    max_error_mm: float
    max_polyline_dev_mm: float
    iterations: int
    extra: dict[str, Any] = field(default_factory=dict)

    @cached_property
    def curve(self):
        """The geomdl ``NURBS.Curve``."""
        return self.spline.to_geomdl()


class LazyCurve:
    """The geomdl ``NURBS.Curve`` of a :class:`Spline`, built on first attribute access
    (a regenerated run carries its curve; most posts never look at it).  ``spline``:
    the numpy form."""

    def __init__(self, spline: Spline) -> None:
        self.spline = spline
        self._curve = None

    def __reduce__(self):
        return (LazyCurve, (self.spline,))

    def __getattr__(self, name: str):
        if name.startswith("__") or name in ("spline", "_curve"):
            raise AttributeError(name)
        if self._curve is None:
            self._curve = self.spline.to_geomdl()
        return getattr(self._curve, name)


def second_derivative_bound(sp: Spline, ua: np.ndarray, ub: np.ndarray) -> np.ndarray:
    """An upper bound of |C''(u)| over every interval [ua_i, ub_i] of a non-rational spline:
    C'' is a B-spline with control points R_i (P&T eq. 3.8 twice) whose basis functions are
    non-negative and sum to one, so on span s |C''| <= max |R_{s-p..s-2}| (convex hull)."""
    p = sp.degree
    if p < 2:
        return np.zeros(len(ua))
    from .bspline import find_spans
    r = np.linalg.norm(sp._deriv_chain[2][2], axis=1)          # |R_i|, i = 0..n-3
    n = len(sp.ctrl)
    spans = np.arange(p, n)                                     # every span s
    per = r[spans - p]
    for k in range(1, p - 1):
        per = np.maximum(per, r[spans - p + k])
    sa = find_spans(sp.knots, p, ua) - p
    sb = find_spans(sp.knots, p, ub) - p
    out = np.maximum(per[sa], per[sb])
    wide = np.flatnonzero(sb - sa > 1)                          # rare: spans in between
    for i in wide.tolist():
        out[i] = per[sa[i]:sb[i] + 1].max()
    return out


def _subdivided_bound(sp: Spline, q: np.ndarray, u: np.ndarray, m2: np.ndarray,
                      idx: np.ndarray, n: int) -> np.ndarray:
    """The bound of :func:`polyline_deviation` on intervals ``idx`` split into ``n`` pieces."""
    m = len(q)
    du = u[idx + 1] - u[idx]
    t = np.arange(n + 1) / n
    pts = sp((u[idx, None] + du[:, None] * t[None, :]).ravel()).reshape(len(idx), n + 1, 3)
    k = _SUBDIV.get()
    if k is not None:
        best = np.empty((len(idx), n))
        k(np.ascontiguousarray(q, dtype=float), idx.astype(np.int64), pts, best)
        return (best + ((du / n) ** 2 / 8.0 * m2[idx])[:, None]).max(axis=1)
    best = np.full((len(idx), n), np.inf)
    for off in (-1, 0, 1):
        k = clip(idx + off, 0, m - 2)
        a, b = q[k][:, None, :], q[k + 1][:, None, :]
        ab = b - a
        den = np.einsum("ijk,ijk->ij", ab, ab)
        tt = np.einsum("ijk,ijk->ij", pts - a, ab) / np.where(den > 0, den, 1.0)
        d = np.linalg.norm(pts - (a + clip(tt, 0.0, 1.0)[..., None] * ab), axis=2)
        best = np.minimum(best, np.maximum(d[:, :-1], d[:, 1:]))
    return (best + ((du / n) ** 2 / 8.0 * m2[idx])[:, None]).max(axis=1)


def _subdiv_loop(q, idx, pts, best):
    """Compiled form of the segment-distance part of :func:`_subdivided_bound` (the same
    operations in the same order)."""
    m = q.shape[0]
    n = pts.shape[1] - 1
    d = np.empty(n + 1)
    for i in range(idx.shape[0]):
        for j in range(n):
            best[i, j] = np.inf
        for off in range(-1, 2):
            k = min(max(idx[i] + off, 0), m - 2)
            a0, a1, a2 = q[k, 0], q[k, 1], q[k, 2]
            b0, b1, b2 = q[k + 1, 0] - a0, q[k + 1, 1] - a1, q[k + 1, 2] - a2
            den = (b0 * b0 + b2 * b2) + b1 * b1      # numpy's einsum order over 3 terms
            dd = den if den > 0 else 1.0
            for j in range(n + 1):
                x0, x1, x2 = pts[i, j, 0] - a0, pts[i, j, 1] - a1, pts[i, j, 2] - a2
                t = ((x0 * b0 + x2 * b2) + x1 * b1) / dd
                t = min(max(t, 0.0), 1.0)
                e0 = pts[i, j, 0] - (a0 + t * b0)
                e1 = pts[i, j, 1] - (a1 + t * b1)
                e2 = pts[i, j, 2] - (a2 + t * b2)
                d[j] = np.sqrt((e0 * e0 + e1 * e1) + e2 * e2)   # np.linalg.norm's order
            for j in range(n):
                v = max(d[j], d[j + 1])
                if v < best[i, j]:
                    best[i, j] = v


_SUBDIV = kernel(_subdiv_loop)


def polyline_deviation(sp: Spline, q: np.ndarray, u: np.ndarray, per_segment: int = 8,
                       vertex_err: np.ndarray | None = None, tol_mm: float | None = None) -> float:
    """A certified upper bound of the curve's distance from the polyline ``q`` (``u``: the
    curve parameter of every vertex).  On [u_k, u_k+1] the curve is within
    (du^2 / 8) max|C''| of the chord C(u_k) C(u_k+1) (the linear-interpolation error bound),
    which is within max(e_k, e_k+1) of the segment q_k q_k+1 (e_k = |C(u_k) - q_k|; points
    at the same fraction of both chords).  Intervals where that bound exceeds the curve's
    largest vertex error plus a quarter of it are subdivided into ``per_segment`` pieces
    [v_j, v_j+1], each bounded by max(dist(C(v_j), S), dist(C(v_j+1), S)) + (dv^2 / 8)
    max|C''| for the best S of segments k-1..k+1 (distance to a segment is convex along
    a line); those still above ``tol_mm`` (when given) into 8 and 64 times as many, so a
    fit is only rejected where the curve really comes within a hair of the tolerance.
    Rational splines: sampled at ``per_segment`` points per interval.
    ``vertex_err``: the e_k when already known (the fit computes them)."""
    m = len(q)
    if m < 2:
        return 0.0
    e = np.linalg.norm(sp(u) - q, axis=1) if vertex_err is None else vertex_err
    if sp.weights is not None:
        return max(float(e.max()), _sampled_deviation(sp, q, u, per_segment))
    du = np.diff(u)
    m2 = second_derivative_bound(sp, u[:-1], u[1:])
    bound = np.maximum(e[:-1], e[1:]) + du * du / 8.0 * m2
    emax = float(e.max())
    loose = np.flatnonzero(bound > 1.25 * emax + 1e-12)
    if loose.size:
        bound[loose] = np.minimum(bound[loose], _subdivided_bound(sp, q, u, m2, loose, per_segment))
    if tol_mm is not None:
        for n in (8 * per_segment, 64 * per_segment):
            hi = np.flatnonzero(bound > tol_mm)
            for c0 in range(0, hi.size, max(1, (1 << 21) // n)):
                h = hi[c0:c0 + max(1, (1 << 21) // n)]
                bound[h] = np.minimum(bound[h], _subdivided_bound(sp, q, u, m2, h, n))
    return float(bound.max())


def _sampled_deviation(sp: Spline, q: np.ndarray, u: np.ndarray, per_segment: int) -> float:
    """Max distance of the curve sampled ``per_segment`` times per vertex interval to the
    polyline segments around it (k-1..k+1)."""
    m = len(q)
    t = (np.arange(1, per_segment) / per_segment)
    uu = (u[:-1, None] + (u[1:] - u[:-1])[:, None] * t[None, :]).ravel()
    seg = np.repeat(np.arange(m - 1), per_segment - 1)
    pts = sp(uu)
    best = np.full(len(uu), np.inf)
    for off in (-1, 0, 1):
        k = clip(seg + off, 0, m - 2)
        a, b = q[k], q[k + 1]
        ab = b - a
        den = np.einsum("ij,ij->i", ab, ab)
        tt = np.divide(np.einsum("ij,ij->i", pts - a, ab), den, out=np.zeros(len(k)), where=den > 0)
        tt = clip(tt, 0.0, 1.0)
        d = np.linalg.norm(pts - (a + tt[:, None] * ab), axis=1)
        best = np.minimum(best, d)
    return float(best.max()) if best.size else 0.0


#: :func:`leaves_polyline` compares every sample with every segment: pieces up to this many points
LOWER_BOUND_MAX_POINTS = 400
#: ... at these fractions of every vertex interval
LOWER_BOUND_FRACTIONS = (0.25, 0.5, 0.75)


def _leaves_loop(q, pts, limit):
    """Compiled form of the test of :func:`leaves_polyline`."""
    for i in range(pts.shape[0]):
        best = np.inf
        for k in range(q.shape[0] - 1):
            a0, a1, a2 = q[k, 0], q[k, 1], q[k, 2]
            d0, d1, d2 = q[k + 1, 0] - a0, q[k + 1, 1] - a1, q[k + 1, 2] - a2
            w0, w1, w2 = pts[i, 0] - a0, pts[i, 1] - a1, pts[i, 2] - a2
            den = d0 * d0 + d1 * d1 + d2 * d2
            t = (w0 * d0 + w1 * d1 + w2 * d2) / den if den > 0 else 0.0
            t = min(max(t, 0.0), 1.0)
            w0, w1, w2 = w0 - t * d0, w1 - t * d1, w2 - t * d2
            best = min(best, w0 * w0 + w1 * w1 + w2 * w2)
            if best <= limit * limit:
                break
        if best > limit * limit:
            return True
    return False


_LEAVES = kernel(_leaves_loop)


def leaves_polyline(sp: Spline, q: np.ndarray, u: np.ndarray, limit_mm: float) -> bool:
    """True when the curve certainly leaves the polyline ``q`` by more than ``limit_mm``:
    a point of it at :data:`LOWER_BOUND_FRACTIONS` of a vertex interval is farther than
    that from every segment (its true distance to the polyline: a lower bound of the
    deviation, so :func:`polyline_deviation`'s upper bound is above it too).  Decided
    before that bound is refined (a failed refit costs half as much); pieces over
    :data:`LOWER_BOUND_MAX_POINTS` points: False (not tested)."""
    m = len(q)
    if m < 2 or m > LOWER_BOUND_MAX_POINTS:
        return False
    t = np.array(LOWER_BOUND_FRACTIONS)
    pts = sp((u[:-1, None] + np.diff(u)[:, None] * t[None, :]).ravel())
    k = _LEAVES.get()
    if k is not None:
        return bool(k(np.ascontiguousarray(q, dtype=float), pts, float(limit_mm)))
    from ..geometry import segment_distance

    d = segment_distance(pts[:, None, :], q[None, :-1, :], q[None, 1:, :]).min(axis=1)
    return bool(d.max() > limit_mm)


def fit_polyline(q: np.ndarray, settings: FitSettings = FitSettings()) -> FitResult:
    """Fit a polyline ``q`` (m, 3); raises ``ValueError`` when the tolerances cannot be met."""
    q = np.asarray(q, dtype=float)
    keep = np.concatenate([[True], np.linalg.norm(np.diff(q, axis=0), axis=1) > 1e-9])
    keep[-1] = True
    qk = q[keep]
    if len(qk) >= 2 and np.linalg.norm(qk[-1] - qk[-2]) <= 1e-9:
        qk = np.delete(qk, -2, axis=0)
    sp, u, err, it, dist = fit_points(qk, tol_mm=settings.fit_tolerance_mm, degree=settings.degree,
                                params=settings.params, smooth=settings.smooth,
                                points_per_span=settings.points_per_span,
                                max_iter=settings.max_iterations)
    # a margin of 1e-9 mm over rounding: the decision is the same as the bound's below
    if leaves_polyline(sp, qk, u, settings.chord_tolerance_mm + 1e-9):
        raise ValueError(f"refit curve leaves the input polyline by more than "
                         f"{settings.chord_tolerance_mm} mm (chord tolerance)")
    dev = polyline_deviation(sp, qk, u, vertex_err=dist, tol_mm=settings.chord_tolerance_mm)
    if dev > settings.chord_tolerance_mm:
        raise ValueError(f"refit curve leaves the input polyline by {dev:.4g} mm "
                         f"(> chord tolerance {settings.chord_tolerance_mm} mm)")
    # parameters of every original vertex (duplicates share their neighbour's)
    idx = np.cumsum(keep) - 1
    idx = np.minimum(idx, len(u) - 1)
    params = u[idx]
    params[-1] = u[-1]
    return FitResult(sp, params, err, dev, it)


def fit_run(run: Run, settings=FitSettings()) -> FitResult:
    """Refit a run (its polyline, start included); raises RP301 when it cannot be done.

    ``settings``: :class:`FitSettings`, or a ``RegenSettings`` (its fit tolerance, and
    E + fit tolerance as the bound on leaving the input polyline)."""
    if not isinstance(settings, FitSettings) and hasattr(settings, "fit_tolerance_mm"):
        settings = FitSettings(fit_tolerance_mm=settings.fit_tolerance_mm,
                               chord_tolerance_mm=settings.tolerance_mm + settings.fit_tolerance_mm)
    try:
        return fit_polyline(run.polyline, settings)
    except ValueError as exc:
        line = int(run.lines[0]) if len(run.lines) else 0
        raise ReposError(Code.REFIT_NOT_CONVERGED, str(exc), line=line,
                         hint="the run is kept as programmed; a larger --fit-tolerance may help") from None


def curve_from_geomdl(crv) -> Spline:
    return Spline.from_geomdl(crv)


def dump_curve(curve_or_spline, directory: str | Path, name: str) -> Path:
    """Write a curve as a geomdl JSON file (``geomdl.exchange.export_json``)."""
    from geomdl import exchange

    crv = curve_or_spline.to_geomdl() if isinstance(curve_or_spline, Spline) else curve_or_spline
    d = Path(directory)
    path = d / f"{name}.json"
    try:
        d.mkdir(parents=True, exist_ok=True)
        exchange.export_json(crv, str(path))
    except OSError as exc:                   # a file named DIR, read-only, disk full
        from ..errors import ReposError

        raise ReposError(Code.OUTPUT_NOT_WRITTEN, f"--dump-curves: {path} cannot be written ({exc.strerror})",
                         file=str(directory)) from None
    return path


def curve_length_mm(sp: Spline) -> float:
    return float(arc_length_table(sp, 513)[1][-1])
