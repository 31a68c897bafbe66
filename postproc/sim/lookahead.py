"""Look-ahead: junction speeds, backward / forward passes, per-segment limits.

For segment ``i`` (length ``L_i``): cruise cap ``vmax_i = min(F_i, F_max,
sqrt(a_n R_i) on arcs, L_i / min_block_time_s)``, tangential acceleration
``a_i`` (a line taken whole by the blends at its ends is capped at their speed;
``blend_accel_fraction`` of ``a`` on arcs; on straight moves, with per-axis
limits ``A_x, A_y, A_z`` or the LinuxCNC planner, ``1 / max_i(|u_i| / A_i)`` -- the
largest acceleration no axis exceeds, as LinuxCNC's canon does) and jerk.  Junction ``k`` (between
segments ``k-1`` and ``k``) is capped by the corner-transition model
(:mod:`postproc.sim.transitions`), by both neighbours' ``vmax`` and is 0 at the
program start / end and at every stop.

Passes (with ``w = v^2`` and ``d_i = 2 a_i L_i``): backward ``w_k <= w_{k+1} + d_k``,
forward ``w_{k+1} <= w_k + d_k``.  Both are min-plus scans solved in closed form,
``w_k = min_{j >= k}(c_j + P_j) - P_k`` with prefix sums ``P``, so they are
vectorised.  The look-ahead window adds ``w_k <= P_{k+W} - P_k``: the control
must be able to stop at the end of the ``W``-th block ahead (LinuxCNC counts its
blend arcs as blocks: ``lookahead_counts_blends``).  The jerk limit is applied
after planning (FIR filter, :mod:`postproc.sim.scurve`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..jit import clip

from .path import ARC, RAPID, Path, no_tolerance_as_profile
from .profile import MachineProfile
from .transitions import blend_distance_mm, corner_speed_and_blend, corner_speed_mm_s


@dataclass(frozen=True)
class Plan:
    """Look-ahead result: per segment limits and end speeds, per junction data."""

    vmax: np.ndarray          # (n,) cruise cap, mm/s
    accel: np.ndarray         # (n,) tangential acceleration, mm/s^2
    jerk: np.ndarray          # (n,) jerk, mm/s^3 (inf: trapezoid)
    v_junction: np.ndarray    # (n + 1,) speed at each junction, mm/s
    corner_cap: np.ndarray    # (n + 1,) corner-model cap (inf at free joints)
    alpha: np.ndarray         # (n + 1,) turning angle at each junction, rad (0 at ends)
    blend_mm: np.ndarray      # (n + 1,) blend distance from the corner, mm


def junction_angles(path: Path) -> np.ndarray:
    """Turning angle at each junction (n + 1 values, 0 at the ends)."""
    n = len(path)
    alpha = np.zeros(n + 1)
    if n > 1:
        dot = np.einsum("ij,ij->i", path.t_out[:-1], path.t_in[1:])
        alpha[1:-1] = np.arccos(clip(dot, -1.0, 1.0))
    return alpha


def _corner_caps(path: Path, profile: MachineProfile, alpha: np.ndarray, feed: np.ndarray):
    n = len(path)
    cap = np.full(n + 1, np.inf)
    blend = np.zeros(n + 1)
    if n < 2:
        return cap, blend
    l1, l2 = path.length[:-1], path.length[1:]
    a = alpha[1:-1]
    f = np.minimum(feed[:-1], feed[1:])
    tol = no_tolerance_as_profile(path.tolerance_mm[1:], profile)
    unset = np.isnan(tol)
    if unset.all():                      # no G64 P in the program: one group, no masks
        cap[1:-1], blend[1:-1] = corner_speed_and_blend(l1, l2, a, profile, f)
        return cap, blend
    groups = [(None, unset)] + [(t, tol == t) for t in np.unique(tol[~unset])]
    for t, mask in groups:
        if not mask.any():
            continue
        prof = profile if t is None else replace(profile, corner_tolerance_mm=float(t))
        cap[1:-1][mask] = corner_speed_mm_s(l1[mask], l2[mask], a[mask], prof, f[mask])
        blend[1:-1][mask] = blend_distance_mm(l1[mask], l2[mask], a[mask], prof, f[mask])
    return cap, blend


def _backward(c: np.ndarray, d: np.ndarray) -> np.ndarray:
    P = np.concatenate([[0.0], np.cumsum(d)])
    return np.minimum.accumulate((c + P)[::-1])[::-1] - P


def _forward(c: np.ndarray, d: np.ndarray) -> np.ndarray:
    P = np.concatenate([[0.0], np.cumsum(d)])
    return P + np.minimum.accumulate(c - P)


def _window(d: np.ndarray, blocks: np.ndarray, window: int) -> np.ndarray:
    """``P_{k+W} - P_k``: w allowed at junction k to stop ``window`` planner blocks ahead."""
    n = d.shape[0]
    P = np.concatenate([[0.0], np.cumsum(d)])
    B = np.concatenate([[0], np.cumsum(blocks)])
    end = np.searchsorted(B, B + window, side="left")
    end = np.minimum(end, n)
    return P[end] - P


def _linuxcnc_limits(path, profile, cap, blend, accel, vmax):
    """LinuxCNC 2.9 acceleration shares (tp.c tpGetScaledAccel, calibrated).

    * a segment ending in a parabolic stop (program end, a non-motion word, a dwell)
      or touching a tangent "kink" joint (no blend arc) runs at half acceleration;
    * the part of a line taken by blend arcs runs at ``blend_accel_fraction``
      (BLEND_ACC_RATIO_TANGENTIAL).
    """
    return _linuxcnc_accel(path.stop_before, path.hard_stop_before, path.kind != ARC,
                           path.length, profile, cap, blend, accel), vmax


def _linuxcnc_accel(stop_before, hard_stop_before, lines, length, profile, cap, blend, accel):
    """:func:`_linuxcnc_limits` on plain arrays (``lines``: the segment is not an arc)."""
    n = length.shape[0]
    soft_end = np.ones(n, bool)
    soft_end[:-1] = stop_before[1:] & ~hard_stop_before[1:]
    interior = np.zeros(n + 1, bool)
    interior[1:-1] = ~stop_before[1:]
    kink = interior & (blend <= 0) & (cap > 0)
    half = soft_end | ((kink[:-1] | kink[1:]) & profile.kink_half_accel)
    with np.errstate(divide="ignore", invalid="ignore"):
        phi = clip((blend[:-1] + blend[1:]) / length, 0.0, 1.0)
    phi = _finite(phi)
    share = np.where(lines, 1.0 - phi + phi * profile.blend_accel_fraction, 1.0)
    return accel * share * np.where(half, 0.5, 1.0)


def _eaten_lines(path, cap, blend, vmax):
    """A line taken whole by the blends at its two ends is no faster than they are."""
    return _eaten(path.length, path.kind != ARC, cap, blend, vmax)


def _finite(x):
    """``np.nan_to_num(x)``, without its cost when ``x`` is already finite."""
    return x if np.isfinite(x).all() else np.nan_to_num(x)


def _eaten(length, lines, cap, blend, vmax):
    with np.errstate(divide="ignore", invalid="ignore"):
        phi = _finite((blend[:-1] + blend[1:]) / length)
    eaten = lines & (phi >= 0.99)
    if not eaten.any():
        return vmax
    return np.where(eaten, np.minimum(vmax, np.maximum(cap[:-1], cap[1:])), vmax)


def blended_corners(path: Path, pl: "Plan") -> np.ndarray:
    """(n - 1,) bool: interior junctions passed on a blend arc between two line remnants."""
    return _blended(path.length, pl.blend_mm, pl.v_junction)


def _blended(length, b, v):
    with np.errstate(divide="ignore", invalid="ignore"):
        phi = _finite((b[:-1] + b[1:]) / length)
    kept = phi < 0.99
    return (b[1:-1] > 0) & (v[1:-1] > 0) & kept[:-1] & kept[1:]


def plan_polyline(length, t_in, t_out, feed_mm_s: float, profile: MachineProfile):
    """:func:`plan` of a polyline: feed lines at one speed ``feed_mm_s``, the control at rest
    before the first and after the last, nowhere else (``postproc.sim.path.polyline``),
    without the general path's per-kind / per-tolerance work.  The same formulas in the
    same order: equal to ``plan`` (tests/test_sim_fast.py).  Returns
    ``(vmax, accel, v_junction, blend_mm)``."""
    n = length.shape[0]
    fmax = profile.max_feed_mm_s
    f = fmax if math.isnan(feed_mm_s) else min(feed_mm_s, fmax)
    vmax = np.full(n, f)
    if profile.min_block_time_s > 0:
        vmax = np.minimum(vmax, length / profile.min_block_time_s)
    if profile.planner == "linuxcnc" or profile.axis_max_accel_mm_s2 is not None:
        ax = np.asarray(profile.axis_max_accel_mm_s2 or (profile.max_accel_mm_s2,) * 3, float)
        with np.errstate(divide="ignore"):
            a_dir = 1.0 / np.max(np.abs(t_in) / ax[None, :], axis=1)
        accel = np.where(np.isfinite(a_dir), a_dir, profile.max_accel_mm_s2)
        if profile.planner != "linuxcnc":
            accel = np.minimum(accel, profile.max_accel_mm_s2)
    else:
        accel = np.full(n, profile.max_accel_mm_s2)
    cap = np.full(n + 1, np.inf)
    blend = np.zeros(n + 1)
    if n > 1:
        alpha = np.arccos(clip(np.einsum("ij,ij->i", t_out[:-1], t_in[1:]), -1.0, 1.0))
        cap[1:-1], blend[1:-1] = corner_speed_and_blend(length[:-1], length[1:], alpha, profile,
                                                        np.full(n - 1, f))
    if profile.planner == "linuxcnc":
        stop = np.zeros(n, bool)
        stop[0] = True
        accel = _linuxcnc_accel(stop, np.zeros(n, bool), True, length, profile, cap, blend, accel)
    vmax = _eaten(length, True, cap, blend, vmax)
    c = cap.copy()
    c[0] = c[-1] = 0.0
    c[1:-1] = np.minimum(c[1:-1], np.minimum(vmax[:-1], vmax[1:]))
    w_cap = np.square(c)
    d = 2.0 * accel * length
    if profile.lookahead_blocks < n:
        blocks = 1 + (profile.lookahead_counts_blends & (blend[1:] > 0)).astype(np.int64)
        w_cap = np.minimum(w_cap, _window(d, blocks, profile.lookahead_blocks))
    w = np.minimum(_forward(_backward(w_cap, d), d), w_cap)
    return vmax, accel, np.sqrt(np.maximum(w, 0.0)), blend


def plan(path: Path, profile: MachineProfile) -> Plan:
    """Look-ahead over ``path`` (see module docstring)."""
    n = len(path)
    is_rapid = path.kind == RAPID
    is_arc = path.kind == ARC
    fmax = np.where(is_rapid, profile.rapid_mm_s, profile.max_feed_mm_s)
    feed = np.where(np.isnan(path.feed_mm_s), fmax, np.minimum(path.feed_mm_s, fmax))
    vmax = feed.copy()
    a_n = profile.corner_accel_mm_s2 * profile.arc_normal_accel_fraction
    vmax = np.where(is_arc, np.minimum(vmax, np.sqrt(a_n * path.radius)), vmax)
    if profile.min_block_time_s > 0:
        vmax = np.minimum(vmax, path.length / profile.min_block_time_s)
    accel = np.full(n, profile.max_accel_mm_s2)
    if n and (profile.planner == "linuxcnc" or profile.axis_max_accel_mm_s2 is not None):
        # straight moves: the largest acceleration no axis exceeds, 1 / max_i(|u_i| / A_i)
        ax = np.asarray(profile.axis_max_accel_mm_s2 or (profile.max_accel_mm_s2,) * 3, float)
        with np.errstate(divide="ignore"):
            a_dir = 1.0 / np.max(np.abs(path.t_in) / ax[None, :], axis=1)
        a_dir = np.where(np.isfinite(a_dir), a_dir, profile.max_accel_mm_s2)
        if profile.planner != "linuxcnc":
            a_dir = np.minimum(a_dir, profile.max_accel_mm_s2)
        accel = np.where(is_arc, accel, a_dir)
    accel = np.where(is_arc, accel * profile.blend_accel_fraction, accel)
    jerk = np.full(n, np.inf if profile.velocity_profile == "trapezoid" else profile.max_jerk_mm_s3)

    alpha = junction_angles(path)
    cap, blend = _corner_caps(path, profile, alpha, feed)
    if n > 1:   # no blend where the control stops (tp.c: no blend unless the previous
        # move ends in a blend, TC_TERM_COND_PARABOLIC): the stop takes no line length
        blend[1:-1] = np.where(path.stop_before[1:], 0.0, blend[1:-1])
    if profile.planner == "linuxcnc" and n:
        accel, vmax = _linuxcnc_limits(path, profile, cap, blend, accel, vmax)
    if n:
        vmax = _eaten_lines(path, cap, blend, vmax)
    c = cap.copy()
    c[0] = c[-1] = 0.0
    if n:
        c[:-1] = np.where(path.stop_before, 0.0, c[:-1])
        c[1:-1] = np.minimum(c[1:-1], np.minimum(vmax[:-1], vmax[1:]))
    w_cap = np.square(c)
    d = 2.0 * accel * path.length
    if n and profile.lookahead_blocks < n:
        blocks = 1 + (profile.lookahead_counts_blends & (blend[1:] > 0)).astype(np.int64)
        w_cap = np.minimum(w_cap, _window(d, blocks, profile.lookahead_blocks))
    # closed-form scans lose ~1e-16 x sum(d) to cancellation: re-impose the caps exactly
    w = np.minimum(_forward(_backward(w_cap, d), d), w_cap) if n else np.zeros(1)
    v = np.sqrt(np.maximum(w, 0.0)) if n else np.zeros(1)
    return Plan(vmax, accel, jerk, v, cap, alpha, blend)
