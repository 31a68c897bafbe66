"""Arrays the plots draw, independent of the plotting library (numpy only).

* :func:`path_samples` -- the sampled tool path decimated by stride to at most
  ``max_points`` points; each kept point carries the *lowest* speed of the
  samples it stands for, so every slow-down stays visible;
* :func:`envelope` -- min / max of a signal per bucket (one bucket per pixel
  column), so a dense program draws as its true band instead of a solid smear;
* :func:`saved_map` -- where along the path B gains time over A: both runs are
  matched by the fraction of their path length (they trace the same path within
  the chord error E), and each bucket gets t_A - t_B over that stretch;
* :func:`at_fraction` -- a signal of B read at A's path fractions (the B - A panel).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .path import RAPID

#: at most this many points per drawn tool path
MAX_PATH_POINTS = 30_000
#: buckets of an envelope (about one per pixel column of a 10-inch figure at 100 dpi)
ENVELOPE_BUCKETS = 1000


@dataclass(frozen=True)
class PathSamples:
    """Decimated samples of a run: positions (mm), speed (mm/s, the bucket minimum),
    programmed feed (mm/min), rapid flag and source line of each point."""

    pos_mm: np.ndarray
    speed_mm_s: np.ndarray
    feed_mm_min: np.ndarray
    rapid: np.ndarray
    line: np.ndarray


def rapid_mask(sim, traj) -> np.ndarray:
    return sim.path.kind[traj.segment] == RAPID


def path_samples(sim, traj, max_points: int = MAX_PATH_POINTS) -> PathSamples:
    n = traj.speed_mm_s.shape[0]
    step = max(1, int(np.ceil(n / max_points)))
    idx = np.arange(0, n, step)
    v = traj.speed_mm_s
    vmin = np.minimum.reduceat(v, idx) if step > 1 else v[idx]
    seg = traj.segment[idx]
    feed = sim.path.feed_mm_s[seg] * 60.0
    return PathSamples(traj.position_mm[idx], vmin, feed, sim.path.kind[seg] == RAPID,
                       sim.path.line[seg])


def top_feed_mm_s(sim) -> float:
    """Highest programmed feed of the feed moves, capped at the profile's max feed (mm/s)."""
    p, prof = sim.path, sim.profile
    f = p.feed_mm_s[(p.kind != RAPID) & np.isfinite(p.feed_mm_s)]
    return float(min(np.max(f), prof.max_feed_mm_s)) if f.size else prof.max_feed_mm_s


def z_moves(sim, share: float = 0.1) -> bool:
    """True where feed moves span a Z range above ``share`` of the XY extent
    (then XZ / YZ views are drawn too; a plunge to a flat contour does not count)."""
    p = sim.path
    feed = p.kind != RAPID
    if not feed.any():
        return False
    pts = np.concatenate([p.p0[feed], p.p1[feed]])
    span = np.ptp(pts, axis=0)
    return bool(span[2] > max(share * max(span[0], span[1]), 1e-3))


def envelope(x: np.ndarray, y: np.ndarray, buckets: int = ENVELOPE_BUCKETS):
    """``(x_mid, y_min, y_max)`` per bucket of consecutive samples (NaN-aware);
    returns the samples themselves (min = max) when there are few."""
    n = x.shape[0]
    if n <= 2 * buckets:
        return x, y, y
    edges = np.linspace(0, n, buckets + 1).astype(np.int64)
    starts = edges[:-1]
    with np.errstate(invalid="ignore"):
        lo = np.fmin.reduceat(y, starts)
        hi = np.fmax.reduceat(y, starts)
    mid = x[np.minimum((starts + edges[1:]) // 2, n - 1)]
    return mid, lo, hi


def as_predicted(traj, total_s: float):
    """``traj`` with its time axis scaled to the predicted total ``total_s``: the
    sampled trajectory has no per-corner dead time (``blend_overhead_s``, in
    ``SimResult.total_time_s``), so a plot's elapsed time and time saved agree with
    the predicted times printed beside them (spread evenly over the run)."""
    t = traj.time_s
    end = float(t[-1]) if t.size else 0.0
    if end <= 0.0 or not np.isfinite(total_s) or abs(total_s - end) <= 1e-12 * max(end, 1.0):
        return traj
    return replace(traj, time_s=t * (float(total_s) / end))


def _fraction(traj) -> np.ndarray:
    s = traj.s_mm
    total = float(s[-1]) if s.size and s[-1] > 0 else 1.0
    return s / total


def at_fraction(traj_a, traj_b, values_b: np.ndarray) -> np.ndarray:
    """``values_b`` (per sample of B) at the path fractions of A's samples."""
    fb = _fraction(traj_b)
    return np.interp(_fraction(traj_a), fb, values_b)


def time_b_minus_a(traj_a, traj_b) -> np.ndarray:
    """Elapsed time of B minus A at each of A's samples (same path fraction), s."""
    return at_fraction(traj_a, traj_b, traj_b.time_s) - traj_a.time_s


def saved_map(traj_a, traj_b, buckets: int = 400):
    """``(positions along A (k, 3), seconds saved by B in each stretch (k,))``."""
    fa, fb = _fraction(traj_a), _fraction(traj_b)
    edges = np.linspace(0.0, 1.0, buckets + 1)
    ta = np.interp(edges, fa, traj_a.time_s)
    tb = np.interp(edges, fb, traj_b.time_s)
    saved = np.diff(ta) - np.diff(tb)
    mid = 0.5 * (edges[:-1] + edges[1:])
    pos = np.stack([np.interp(mid, fa, traj_a.position_mm[:, i]) for i in range(3)], axis=1)
    return pos, saved
