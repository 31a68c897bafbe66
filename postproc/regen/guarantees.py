"""The guarantees checked on every regenerated run.

1. every output segment's chord error <= E against the fitted curve
   (:func:`postproc.regen.chord.chord_error`, sampling + refinement);
2. output polyline within E + fit tolerance of the input polyline: a certified
   upper bound of the symmetric Hausdorff distance (:func:`directed_hausdorff`;
   both polylines are mapped to the fitted curve's parameter, which picks the
   parts of the other polyline each piece is compared with);
3. run start and end points identical, feed unchanged (the run keeps its modal);
4. no segment shorter than feed x profile.min_block_time_s, none longer than
   ``--max-segment``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geometry import chain_bound
from ..geometry import segment_distance as _seg_dist
from ..jit import clip, kernel
from .chord import chord_error


def _seg_dist1(p, i, b, j):
    """Compiled form of :func:`postproc.geometry.segment_distance` for point ``p[i]`` and
    segment ``b[j] b[j + 1]`` (einsum's order over three terms, (x0 y0 + x2 y2) + x1 y1)."""
    a0, a1, a2 = b[j, 0], b[j, 1], b[j, 2]
    d0, d1, d2 = b[j + 1, 0] - a0, b[j + 1, 1] - a1, b[j + 1, 2] - a2
    w0, w1, w2 = p[i, 0] - a0, p[i, 1] - a1, p[i, 2] - a2
    den = (d0 * d0 + d2 * d2) + d1 * d1
    t = ((w0 * d0 + w2 * d2) + w1 * d1) / (den if den > 0 else 1.0)
    t = 0.0 if t < 0.0 else t          # np.clip(t, 0, 1); NaN stays NaN
    t = 1.0 if t > 1.0 else t
    w0, w1, w2 = w0 - t * d0, w1 - t * d1, w2 - t * d2
    return np.sqrt((w0 * w0 + w2 * w2) + w1 * w1)


def _search(a, x, right):
    """``np.searchsorted(a, x, side="right" if right else "left")`` (NaN sorts last)."""
    if x != x:
        return a.shape[0]
    lo, hi = 0, a.shape[0]
    while lo < hi:
        mid = (lo + hi) // 2
        if a[mid] < x or (right and a[mid] == x):
            lo = mid + 1
        else:
            hi = mid
    return lo


def _vertex_dist_loop(x, ux, b, ub, reach, best, arg):
    """Compiled form of :func:`_vertex_dist`."""
    top = b.shape[0] - 2
    for i in range(x.shape[0]):
        j0 = min(max(_search(ub, ux[i], True) - 1, 0), top)
        best[i] = np.inf
        arg[i] = j0
        for off in range(-reach, reach + 1):
            j = min(max(j0 + off, 0), top)
            d = _seg_dist1(x, i, b, j)
            if d < best[i]:
                best[i] = d
                arg[i] = j


def _nmax(x, y):
    """np.maximum of two floats (NaN propagates)."""
    return x if (x != x or x >= y) else y


def _nmin(x, y):
    """np.minimum of two floats (NaN propagates)."""
    return x if (x != x or x <= y) else y


def _level_loop(P, Q, uP, uQ, dP, sP, dQ, sQ, b, ub, W, slack_mm, bound, lim):
    """Compiled form of one level of :func:`directed_hausdorff`: each piece's bound (the
    end-point bound, then :func:`_chain_bound` where that is loose) and its limit."""
    nb = b.shape[0]
    for i in range(P.shape[0]):
        b1 = _nmax(dP[i], _seg_dist1(Q, i, b, sP[i]))
        b2 = _nmax(_seg_dist1(P, i, b, sQ[i]), dQ[i])
        bd = _nmin(b1, b2)
        lm = _nmax(_nmax(dP[i], dQ[i]), W) + slack_mm
        if bd > lm:
            k0 = min(max(_search(ub, uP[i], True) - 2, 0), nb - 1)
            k1 = max(min(max(_search(ub, uQ[i], False) + 1, 0), nb - 1), k0)
            e0, e1, e2 = Q[i, 0] - P[i, 0], Q[i, 1] - P[i, 1], Q[i, 2] - P[i, 2]
            L2 = (e0 * e0 + e2 * e2) + e1 * e1
            den = L2 if L2 > 0 else 1.0
            out = 0.0
            t = 0.0
            t_first = 0.0
            for k in range(k0, k1 + 1):
                w0, w1, w2 = b[k, 0] - P[i, 0], b[k, 1] - P[i, 1], b[k, 2] - P[i, 2]
                t = ((w0 * e0 + w2 * e2) + w1 * e1) / den
                w0, w1, w2 = w0 - t * e0, w1 - t * e1, w2 - t * e2
                d = np.sqrt((w0 * w0 + w2 * w2) + w1 * w1)
                if k == k0:
                    out, t_first = d, t
                else:
                    out = _nmax(out, d)
            ch = out if (t_first <= 0.0 and t >= 1.0 and L2 > 0) else np.inf
            bd = _nmin(bd, ch)
        bound[i] = bd
        lim[i] = lm


_SEG1 = kernel(_seg_dist1)
_SEARCH = kernel(_search)
_VERTEX = kernel(_vertex_dist_loop, uses=(_SEG1, _SEARCH))
_LEVEL = kernel(_level_loop, uses=(_SEG1, _SEARCH, kernel(_nmax), kernel(_nmin)))


def _vertex_dist(x: np.ndarray, ux: np.ndarray, b: np.ndarray, ub: np.ndarray, reach: int
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Distance of every point ``x`` (curve parameter ``ux``) to the nearest of the segments
    of ``b`` within ``reach`` of its parameter (an upper bound of its distance to ``b``)
    and that segment's index."""
    k = _VERTEX.get()
    if k is not None:
        best, arg = np.empty(len(x)), np.empty(len(x), np.int64)
        k(np.ascontiguousarray(x, dtype=float), np.ascontiguousarray(ux, dtype=float),
          np.ascontiguousarray(b, dtype=float), np.ascontiguousarray(ub, dtype=float), reach, best, arg)
        return best, arg
    j0 = clip(np.searchsorted(ub, ux, side="right") - 1, 0, len(b) - 2)
    best = np.full(len(x), np.inf)
    arg = j0.copy()
    for off in range(-reach, reach + 1):
        j = clip(j0 + off, 0, len(b) - 2)
        d = _seg_dist(x, b[j], b[j + 1])
        better = d < best
        best[better], arg[better] = d[better], j[better]
    return best, arg


def _chain_bound(P: np.ndarray, Q: np.ndarray, uP: np.ndarray, uQ: np.ndarray,
                 b: np.ndarray, ub: np.ndarray) -> np.ndarray:
    """Per piece [P, Q]: :func:`postproc.geometry.chain_bound` against the vertices of ``b``
    from two before uP to one after uQ (the projection-chain certificate)."""
    nb = len(b)
    k0 = clip(np.searchsorted(ub, uP, side="right") - 2, 0, nb - 1)
    k1 = clip(np.searchsorted(ub, uQ, side="left") + 1, 0, nb - 1)
    return chain_bound(P, Q, k0, np.maximum(k1, k0), b)


def directed_hausdorff(a: np.ndarray, ua: np.ndarray, b: np.ndarray, ub: np.ndarray,
                       floor_mm: float = 0.0, slack_mm: float = 1e-5, reach: int = 1,
                       max_levels: int = 24) -> float:
    """A certified upper bound of max over polyline ``a`` of the distance to polyline ``b``
    (vertex curve parameters ``ua``, ``ub``: they only choose which parts of ``b`` are tried).

    Each piece [P, Q] of ``a`` gets the smaller of two bounds: max(dist(P, S), dist(Q, S))
    for a segment S of ``b`` near it (distance to a segment is convex along a line: tight
    where ``a`` is the denser polyline) and :func:`_chain_bound` (tight where ``b`` is the
    denser one).  A piece is done when its bound is within ``slack_mm`` of its own end
    distances or of ``W = max(floor_mm, largest point distance found)`` (a piece below W
    cannot raise the maximum); the others are bisected, ``max_levels`` times and
    ~20 len(a) midpoints at most, then take the Lipschitz bound (d_P + d_Q + |PQ|) / 2.  The result is the largest bound of a
    piece: >= the true value, and within ``slack_mm`` of W where the bounds are tight."""
    if len(a) < 2 or len(b) < 2:
        return float(np.linalg.norm(a[:, None] - b[None], axis=2).min(axis=1).max())
    dv, sv = _vertex_dist(a, ua, b, ub, reach)
    P, Q, uP, uQ = a[:-1], a[1:], ua[:-1], ua[1:]
    dP, sP, dQ, sQ = dv[:-1], sv[:-1], dv[1:], sv[1:]
    W = max(floor_mm, float(dv.max()))
    result = 0.0
    evals, max_evals = len(a), 20 * len(a) + 100_000       # bounded work
    kl = _LEVEL.get()
    b, ub = np.ascontiguousarray(b, dtype=float), np.ascontiguousarray(ub, dtype=float)
    for level in range(max_levels + 1):
        if kl is not None:
            bound, lim = np.empty(len(P)), np.empty(len(P))
            kl(np.ascontiguousarray(P), np.ascontiguousarray(Q), uP, uQ, dP, sP, dQ, sQ, b, ub,
               W, slack_mm, bound, lim)
        else:
            b1 = np.maximum(dP, _seg_dist(Q, b[sP], b[sP + 1]))
            b2 = np.maximum(_seg_dist(P, b[sQ], b[sQ + 1]), dQ)
            bound = np.minimum(b1, b2)
            lim = np.maximum(np.maximum(dP, dQ), W) + slack_mm
            loose = bound > lim
            if loose.any():
                ch = _chain_bound(P[loose], Q[loose], uP[loose], uQ[loose], b, ub)
                bound[loose] = np.minimum(bound[loose], ch)
        open_ = bound > lim
        done = ~open_
        if done.any():
            result = max(result, float(bound[done].max()))
        if not open_.any():
            return result
        P, Q, uP, uQ, dP, sP, dQ, sQ = (x[open_] for x in (P, Q, uP, uQ, dP, sP, dQ, sQ))
        evals += len(P)
        if level == max_levels or evals > max_evals:
            break
        M, uM = 0.5 * (P + Q), 0.5 * (uP + uQ)
        dM, sM = _vertex_dist(M, uM, b, ub, reach)
        W = max(W, float(dM.max()))
        P, Q = np.vstack([P, M]), np.vstack([M, Q])
        uP, uQ = np.concatenate([uP, uM]), np.concatenate([uM, uQ])
        dP, sP = np.concatenate([dP, dM]), np.concatenate([sP, sM])
        dQ, sQ = np.concatenate([dM, dQ]), np.concatenate([sM, sQ])
    lip = 0.5 * (dP + dQ + np.linalg.norm(Q - P, axis=1))
    return max(result, float(lip.max()))


def hausdorff(a, ua, b, ub) -> float:
    """Certified upper bound of the symmetric Hausdorff distance of two polylines: the
    direction from the denser one first (cheap and tight), its figure the floor of the
    other (:func:`directed_hausdorff`)."""
    if len(a) > len(b):
        h = directed_hausdorff(a, ua, b, ub)
        return max(h, directed_hausdorff(b, ub, a, ua, floor_mm=h))
    h = directed_hausdorff(b, ub, a, ua)
    return max(h, directed_hausdorff(a, ua, b, ub, floor_mm=h))


@dataclass
class Check:
    ok: bool
    max_chord_error_mm: float
    max_deviation_mm: float
    min_segment_mm: float
    max_segment_mm: float
    reason: str = ""


def check_run(spline, u_out: np.ndarray, out: np.ndarray, u_in: np.ndarray, inp: np.ndarray, *,
              tol_mm: float, fit_tol_mm: float, min_len_mm: float = 0.0,
              max_len_mm: float | None = None) -> Check:
    """Check the guarantees for one run (``out``/``inp``: polylines, start included)."""
    ce = chord_error(spline, u_out[:-1], u_out[1:])
    max_ce = float(ce.max()) if ce.size else 0.0
    dev = hausdorff(out, u_out, inp, u_in)
    seg = np.linalg.norm(np.diff(out, axis=0), axis=1)
    reasons = []
    slack = 1e-9
    if max_ce > tol_mm + slack:
        reasons.append(f"chord error {max_ce:.6f} mm > {tol_mm} mm")
    if dev > tol_mm + fit_tol_mm + slack:
        reasons.append(f"deviation from the input {dev:.6f} mm > {tol_mm + fit_tol_mm} mm")
    if not (np.array_equal(out[0], inp[0]) and np.array_equal(out[-1], inp[-1])):
        reasons.append("run end points changed")
    if min_len_mm > 0 and seg.size and seg.min() < min_len_mm * (1 - 1e-9):
        reasons.append(f"segment {seg.min():.4f} mm shorter than the shortest block {min_len_mm:.4f} mm")
    if max_len_mm is not None and seg.size and seg.max() > max_len_mm * (1 + 1e-9):
        reasons.append(f"segment {seg.max():.4f} mm longer than --max-segment {max_len_mm} mm")
    return Check(not reasons, max_ce, dev, float(seg.min()) if seg.size else 0.0,
                 float(seg.max()) if seg.size else 0.0, "; ".join(reasons))
