"""The path LinuxCNC 2.9 executes, as the motion model predicts it (issue 17).

``G64 P<p> Q<q>`` semantics (src/emc/rs274ngc interp_convert.cc, emccanon.cc):
``P`` is the blend tolerance, ``Q`` the naive-CAM merge tolerance, and ``Q``
takes the value of ``P`` when it is absent (``Q0`` merges nothing).  The
executed path is

1. canon's naive-CAM merge of the straight feed moves within ``Q``
   (:func:`postproc.sim.naivecam.merge`, the same greedy rule);
2. a tangent blend arc at every corner between two feed lines, whose tangent
   length ``d`` is the model's (:func:`postproc.sim.transitions.blend_distance_mm`:
   ``T_b = min(P, l1/4, l2/4)``, ``d <= min(l1/2, l2/2, cos(theta) T_b / (1 -
   sin(theta)))``, shortened to ``v^2 / a_n`` where the speed allows).  The arc
   of radius ``R = d tan(theta)``, ``theta = (pi - alpha) / 2``, reaches
   ``h = R (1 / sin(theta) - 1) <= T_b <= P`` from the corner (its reach).

:func:`executed_points` samples that path; :func:`executed_deviation_mm` is its
largest distance from a reference program (the input).  Calibrated on the real
planner: ``tests/data/lcnc_blend_family.json`` (docs/method.md, section 7).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np


@dataclass(frozen=True)
class G64:
    """LinuxCNC path-control tolerances: ``p_mm`` blend, ``q_mm`` naive-CAM (None: = P)."""

    p_mm: float
    q_mm: float | None = None

    @property
    def naivecam_mm(self) -> float:
        """The merge tolerance in effect: Q, or P when Q is absent."""
        return self.p_mm if self.q_mm is None else self.q_mm


def blend_reach_mm(d_mm, alpha_rad) -> np.ndarray:
    """Distance ``h = R (1/sin(theta) - 1)``, ``R = d tan(theta)``, from the corner to the
    arc of tangent length ``d`` in a corner turning by ``alpha`` (0 where d or alpha is 0)."""
    d = np.asarray(d_mm, dtype=float)
    a = np.asarray(alpha_rad, dtype=float)
    theta = (math.pi - a) / 2.0
    with np.errstate(invalid="ignore", divide="ignore"):
        h = d * (1.0 - np.sin(theta)) / np.cos(theta)
    return np.where((d > 0) & (a > 1e-12), np.nan_to_num(h), 0.0)


def _corners(path, profile):
    """Corner data between consecutive feed lines that blend: index k (segment k / k+1),
    turning angle, tangent length of the model's blend."""
    from ..sim.path import LINE
    from ..sim.transitions import blend_distance_mm

    n = len(path)
    if n < 2:
        return np.zeros(0, np.int64), np.zeros(0), np.zeros(0)
    lines = path.kind == LINE
    ok = lines[:-1] & lines[1:] & ~path.stop_before[1:]
    k = np.flatnonzero(ok)
    u1, u2 = path.t_out[k], path.t_in[k + 1]
    alpha = np.arccos(np.clip(np.einsum("ij,ij->i", u1, u2), -1.0, 1.0))
    feed = np.minimum(path.feed_mm_s[k], path.feed_mm_s[k + 1])
    feed = np.minimum(np.nan_to_num(feed, nan=np.inf), profile.max_feed_mm_min / 60.0)
    # the program's own G64 P (per segment, as the look-ahead reads it); nan: the profile's
    tol = np.where(np.isnan(path.tolerance_mm[k + 1]), profile.corner_tolerance_mm,
                   path.tolerance_mm[k + 1])
    d = np.zeros(k.size)
    for t in np.unique(tol):
        sel = tol == t
        prof = replace(profile, corner_tolerance_mm=float(t))
        d[sel] = blend_distance_mm(path.length[k][sel], path.length[k + 1][sel], alpha[sel], prof,
                                   feed[sel])
    return k, alpha, d


def _arc_samples(v, u1, u2, d, alpha, step_mm):
    """Points of the tangent arc with tangent length ``d`` at corner ``v`` (u1 in, u2 out)."""
    a = v - d * u1
    b = v + d * u2
    theta = (math.pi - alpha) / 2.0
    r = d * math.tan(theta)
    bis = u2 - u1
    nb = float(np.linalg.norm(bis))
    if not (nb > 1e-12 and math.isfinite(r) and math.sin(theta) > 1e-12):
        return np.asarray(v, dtype=float)[None, :]      # degenerate corner: the corner point
    bis /= nb
    c = v + (r / math.sin(theta)) * bis
    ea, eb = (a - c) / r, (b - c) / r
    m = max(2, int(math.ceil(r * alpha / step_mm)) + 1)
    t = np.linspace(0.0, 1.0, m)[:, None]
    return c + r * (np.sin((1.0 - t) * alpha) * ea + np.sin(t * alpha) * eb) / math.sin(alpha)


def model_path(path, profile, g64: G64):
    """The path after canon's naive-CAM merge, and ``profile`` at blend tolerance P:
    ``g64`` where the program sets none (its own ``G64 P Q`` win where it does)."""
    from ..sim.naivecam import merge

    prof = replace(profile, corner_tolerance_mm=float(g64.p_mm))
    if prof.naivecam and g64.naivecam_mm > 0:
        nc = path.naivecam_mm
        if nc is None or np.isnan(nc).all():
            path = replace(path, naivecam_mm=np.full(len(path), g64.naivecam_mm))
        path = merge(path, g64.naivecam_mm)
    return path, prof


#: the real planner's executed deviation above the model's, calibrated on the family of
#: tests/data/lcnc_blend_family.json (docs/method.md section 7): at most +0.00035 mm on
#: every run whose corners turn by less than :data:`SHARP_CORNER_DEG` (S-curve, circles,
#: Starlink pass), at most +0.00089 mm at the 12-gon's 30 deg corners; rounded up
SMOOTH_MARGIN_MM = 0.0004
SHARP_MARGIN_MM = 0.0009
SHARP_CORNER_DEG = 10.0


def executed_samples(path, profile, g64: G64, *, step_mm: float = 0.05,
                     arc_step_mm: float = 0.005) -> tuple[np.ndarray, np.ndarray]:
    """Sampled executed path (feed moves: merged lines with the model's blend arcs) and
    each sample's calibrated margin: :data:`SHARP_MARGIN_MM` on the blend arc of a corner
    turning by :data:`SHARP_CORNER_DEG` or more, :data:`SMOOTH_MARGIN_MM` elsewhere."""
    from ..sim.path import ARC, RAPID
    from .distance import arc_points, _plane_radius

    path, prof = model_path(path, profile, g64)
    n = len(path)
    if n == 0:
        return np.zeros((0, 3)), np.zeros(0)
    k, alpha, d = _corners(path, prof)
    d_in = np.zeros(n)                # blend length eaten at each segment's start / end
    d_out = np.zeros(n)
    d_out[k] = d
    d_in[k + 1] = d
    out, margin = [], []
    for s in range(n):
        if path.kind[s] == RAPID:
            continue
        if path.kind[s] == ARC:
            pts = arc_points(path.center[s], _plane_radius(path, s), path.plane[s],
                             float(path.theta0[s]), float(path.sweep[s]), float(path.dz[s]), 1e-5)
        else:
            a, b, L = path.p0[s], path.p1[s], float(path.length[s])
            t0, t1 = d_in[s] / L if L > 0 else 0.0, 1.0 - (d_out[s] / L if L > 0 else 0.0)
            m = max(2, int(math.ceil(max(t1 - t0, 0.0) * L / step_mm)) + 1)
            t = np.linspace(t0, max(t0, t1), m)[:, None]
            pts = a + t * (b - a)
        out.append(pts)
        margin.append(np.full(len(pts), SMOOTH_MARGIN_MM))
    sharp = math.radians(SHARP_CORNER_DEG)
    for j, kk in enumerate(k):
        # a reversal (alpha = pi) is an exact stop: the corner point itself, no arc
        if d[j] > 0 and 1e-9 < alpha[j] < math.pi - 1e-9:
            pts = _arc_samples(path.p1[kk], path.t_out[kk], path.t_in[kk + 1], float(d[j]),
                               float(alpha[j]), arc_step_mm)
            out.append(pts)
            margin.append(np.full(len(pts), SHARP_MARGIN_MM if alpha[j] >= sharp
                                  else SMOOTH_MARGIN_MM))
    if not out:
        return np.zeros((0, 3)), np.zeros(0)
    return np.vstack(out), np.concatenate(margin)


def executed_points(path, profile, g64: G64, *, step_mm: float = 0.05,
                    arc_step_mm: float = 0.005) -> np.ndarray:
    """Sampled executed path (feed moves): merged lines with the model's blend arcs."""
    return executed_samples(path, profile, g64, step_mm=step_mm, arc_step_mm=arc_step_mm)[0]


def max_reach_mm(path, profile, g64: G64) -> float:
    """Largest blend reach ``h`` of the model's blends on ``path`` (<= P)."""
    path, prof = model_path(path, profile, g64)
    _, alpha, d = _corners(path, prof)
    h = blend_reach_mm(d, alpha)
    return float(h.max()) if h.size else 0.0


def executed_deviation_mm(path, profile, g64: G64, reference, *, step_mm: float = 0.05) -> float:
    """Largest distance of the model's executed path from ``reference`` feed segments
    (``(a, b)`` of :func:`postproc.budget.distance.feed_segments`)."""
    from .distance import max_distance_mm

    return max_distance_mm(executed_points(path, profile, g64, step_mm=step_mm), *reference)


def executed_bound_mm(path, profile, g64: G64, reference, *, step_mm: float = 0.05) -> float:
    """The calibrated bound of the real planner's executed deviation from ``reference``:
    the largest model distance plus its sample's margin (:func:`executed_samples`)."""
    from .distance import distances_mm

    pts, margin = executed_samples(path, profile, g64, step_mm=step_mm)
    if pts.shape[0] == 0:
        return 0.0
    return float(np.max(distances_mm(pts, *reference) + margin))
