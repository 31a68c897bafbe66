"""Shared helpers of the fit / regen tests (not a test module)."""

from __future__ import annotations

import json
from functools import lru_cache

import numpy as np

from conftest import REPO


@lru_cache(maxsize=1)
def s_curve():
    """The S-shaped test piece's lower baseline from the bundled sample
    (samples/s_lower_baseline.json: the same knots and control points as
    ../shared/samples-data, all weights 1), so these tests need no ../shared."""
    from postproc.fit import Spline

    data = json.loads((REPO / "samples" / "s_lower_baseline.json").read_text())["shape"]["data"][0]
    assert set(data["control_points"]["weights"]) == {1.0}
    return Spline(data["degree"], np.array(data["knotvector"]),
                  np.array(data["control_points"]["points"]))


def lcnc_profile(**over):
    """linuxcnc-2.9 at the issue's reference settings (2000 mm/s^2, G64 P0.005)."""
    from postproc.sim import load_profile

    base = ["max_accel_mm_s2=2000", "corner_accel_mm_s2=2000", "corner_tolerance_mm=0.005"]
    return load_profile("linuxcnc-2.9", base + [f"{k}={v}" for k, v in over.items()])


def dense_distance_to_curve(sp, pts, n=200001):
    """Distance of each point to the curve (dense sampling + local minimum)."""
    a, b = sp.domain
    u = np.linspace(a, b, n)
    c = sp(u)
    from scipy.spatial import cKDTree

    _, j = cKDTree(c).query(pts)
    # refine around the nearest sample: 401 samples over +-2 grid steps (0.01 um here)
    h = (b - a) / (n - 1)
    t = np.linspace(-2 * h, 2 * h, 401)
    uu = np.clip(u[j][:, None] + t[None, :], a, b)
    cc = sp(uu.ravel()).reshape(len(pts), len(t), 3)
    return np.linalg.norm(cc - pts[:, None, :], axis=2).min(axis=1)


def s_curve_candidates(feed_mm_min: float):
    """(spline, candidates, corner-aware settings, reference LinuxCNC profile, shortest
    block mm) of the S-curve at ``feed_mm_min``: what the objective tests start from."""
    from postproc.regen import RegenSettings
    from postproc.regen.candidates import build_candidates

    sp, prof = s_curve(), lcnc_profile()
    s = RegenSettings(points="corner-aware")
    min_len = feed_mm_min / 60.0 * prof.min_block_time_s
    c = build_candidates(sp, s.tolerance_mm, per_segment=s.samples_per_segment,
                         min_len_mm=min_len, max_len_mm=s.max_segment_mm)
    return sp, c, s, prof, min_len
