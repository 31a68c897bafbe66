"""LinuxCNC's "naive CAM detector": collinear G1 chains merged before planning.

LinuxCNC's canon (src/emc/task/emccanon.cc, ``see_segment`` / ``linkable`` /
``flush_segments``) collects consecutive straight feed moves while every point
collected so far lies within the naive-CAM tolerance (``G64 Q``, which defaults
to ``P``: ``Path.naivecam_mm``) of the single line from the chain start to the newest point, at most
101 points per chain, and sends the chain as one straight move.  A feed change,
any non-motion word, a rapid or an arc ends the chain.

:func:`merge` applies the same greedy rule to a :class:`~postproc.sim.path.Path`.
The per-point work runs only where the three-point test already passes, so a
program with real corners costs one vectorised pass.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..jit import clip

from .path import LINE, Path

MAX_CHAIN = 101          # chained_points.size() > 100 -> not linkable


def _seg_dist(p, a, b):
    """Distance of points ``p`` (k, 3) to the segment a-b (t clipped to [0, 1])."""
    m = b - a
    mm = float(m @ m)
    if mm <= 0.0:
        return np.linalg.norm(p - a, axis=-1)
    t = clip((p - a) @ m / mm, 0.0, 1.0)
    return np.linalg.norm(p - (a + t[..., None] * m), axis=-1)


def _max_dev(pts: np.ndarray, s: int, e0: int, e1: int) -> np.ndarray:
    """For ends e = e0..e1: max distance of P[s+1 .. e-1] to the segment P[s] - P[e]."""
    a = pts[s]
    m = pts[e0:e1 + 1] - a                          # (E, 3)
    q = pts[s + 1:e1] - a                           # (k, 3) candidate chained points
    mm = np.maximum(np.einsum("ij,ij->i", m, m), 1e-300)
    t = clip((q @ m.T) / mm, 0.0, 1.0)           # (k, E)
    d = np.linalg.norm(q[:, None, :] - t[:, :, None] * m[None, :, :], axis=2)
    idx = np.arange(s + 1, e1)[:, None]
    d = np.where(idx < np.arange(e0, e1 + 1)[None, :], d, 0.0)   # only points before e
    return d.max(axis=0)


def merge(path: Path, tolerance_mm: float) -> Path:
    """``path`` with naive-CAM chains merged (``tolerance_mm``: the default ``G64 Q``).

    The program's own ``G64 P Q`` set the tolerance per segment (``Path.naivecam_mm``;
    LinuxCNC's interpreter sets Q = P when Q is absent, and Q0 merges nothing)."""
    n = len(path)
    if n < 2:
        return path
    own = path.tolerance_mm if path.naivecam_mm is None else path.naivecam_mm
    tol = np.where(np.isnan(own), tolerance_mm, own)
    pts = np.vstack([path.p0[:1], path.p1])
    ok = _passable(path, tol)
    if not ok.any():
        return path
    keep = _chains(pts, ok, tol)
    return path if keep.all() else _merged(path, keep)


def _passable(path: Path, tol: np.ndarray) -> np.ndarray:
    """Vertex k (1..n-1) joins segment k-1 and k; a chain may pass it only if both are
    feed lines with the same feed and tolerance and the control does not stop there."""
    n = len(path)
    lines = path.kind == LINE
    ok = np.zeros(n + 1, bool)
    ok[1:-1] = (lines[:-1] & lines[1:] & ~path.stop_before[1:]
                & (path.feed_mm_s[:-1] == path.feed_mm_s[1:]) & (tol[:-1] == tol[1:])
                & (tol[1:] > 0))
    return ok


def _three_point(pts: np.ndarray, ok: np.ndarray, tol: np.ndarray) -> np.ndarray:
    """``ok`` where also P[k] lies within tol of the segment P[k-1] - P[k+1] (vectorised)."""
    a, p, b = pts[:-2], pts[1:-1], pts[2:]
    m = b - a
    mm = np.einsum("ij,ij->i", m, m)
    with np.errstate(invalid="ignore", divide="ignore"):
        t = clip(np.einsum("ij,ij->i", p - a, m) / mm, 0.0, 1.0)
    d = np.linalg.norm(p - (a + np.nan_to_num(t)[:, None] * m), axis=1)
    ok3 = ok.copy()
    ok3[1:-1] &= d <= tol[1:]
    return ok3


def _four_point(pts: np.ndarray, ok: np.ndarray, tol: np.ndarray) -> np.ndarray:
    """Per vertex k: can the chain P[k-1]; P[k], P[k+1] take P[k+2] (vectorised)?"""
    n = len(pts) - 1
    ext = np.zeros(n + 1, bool)
    if n >= 3:
        a4, e4 = pts[:-3], pts[3:]
        m4 = e4 - a4
        mm4 = np.maximum(np.einsum("ij,ij->i", m4, m4), 1e-300)
        dev = np.zeros(n - 2)
        for off in (1, 2):
            q = pts[off:n - 2 + off] - a4
            t4 = clip(np.einsum("ij,ij->i", q, m4) / mm4, 0.0, 1.0)
            dev = np.maximum(dev, np.linalg.norm(q - t4[:, None] * m4, axis=1))
        ext[1:n - 1] = ok[2:n] & (dev <= tol[1:n - 1])
    return ext


def _chains(pts: np.ndarray, ok: np.ndarray, tol: np.ndarray) -> np.ndarray:
    """The vertices that stay (``keep``, n + 1) after canon's greedy chaining: a chain
    grows while every vertex it swallows is within tol of its chord (at most MAX_CHAIN)."""
    n = len(pts) - 1
    idx = np.where(ok, n + 1, np.arange(n + 1))
    next_bad = np.minimum.accumulate(idx[::-1])[::-1]   # first vertex >= j no chain passes
    ext_l = _four_point(pts, ok, tol).tolist()
    keep = np.ones(n + 1, bool)
    cand = np.flatnonzero(_three_point(pts, ok, tol)).tolist()
    done = 0                           # vertices below it are settled
    for k in cand:
        if k <= done:                  # P[k-1] was merged away or ends the last chain
            continue
        if not ext_l[k]:               # the common case: a chain of two segments
            keep[k] = False
            done = k + 1
            continue
        s = k - 1                      # chain start P[s]; P[k] linked to P[k + 1] (3-point test)
        # linking P[e] needs vertex e - 1 passable; chain size <= 100 before a link
        lim = min(n, s + MAX_CHAIN, int(next_bad[k + 1]) if k + 1 <= n else n)
        chain_end = k + 1
        w = 4
        while chain_end < lim:
            hi = min(lim, chain_end + w)
            dev = _max_dev(pts, s, chain_end + 1, hi)
            bad = np.flatnonzero(dev > tol[s + 1])
            if bad.size:
                chain_end += int(bad[0])
                break
            chain_end = hi
            w *= 4
        keep[k:chain_end] = False
        done = chain_end               # flushed at P[chain_end]: the next chain starts there
    return keep


def _merged(path: Path, keep: np.ndarray) -> Path:
    """``path`` with the segments between kept vertices joined into single lines."""
    n = len(path)
    starts = np.flatnonzero(keep[:-1])
    ends = np.concatenate([starts[1:] - 1, [n - 1]])
    merged = ends > starts
    p0 = path.p0[starts]
    p1 = path.p1[ends]
    length = path.length[starts].copy()
    t_in = path.t_in[starts].copy()
    t_out = path.t_out[ends].copy()
    dv = p1[merged] - p0[merged]
    ln = np.linalg.norm(dv, axis=1)
    length[merged] = ln
    t_in[merged] = t_out[merged] = dv / np.maximum(ln, 1e-300)[:, None]
    return replace(path, p0=p0, p1=p1, kind=path.kind[starts], length=length,
                   feed_mm_s=path.feed_mm_s[starts], radius=path.radius[starts],
                   center=path.center[starts], plane=path.plane[starts],
                   theta0=path.theta0[starts], sweep=path.sweep[starts], dz=path.dz[starts],
                   t_in=t_in, t_out=t_out, stop_before=path.stop_before[starts],
                   hard_stop_before=path.hard_stop_before[starts],
                   dwell_before_s=path.dwell_before_s[starts],
                   tolerance_mm=path.tolerance_mm[starts], line=path.line[starts],
                   naivecam_mm=None if path.naivecam_mm is None else path.naivecam_mm[starts])
