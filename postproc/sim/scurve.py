"""Jerk-limited (7-phase S-curve) and trapezoidal speed profiles, vectorised.

A speed change ``dv`` at rest acceleration on both ends with limits ``a``
(mm/s^2) and ``j`` (mm/s^3) takes (jerk up, constant acceleration, jerk down)

* ``t = dv / a + a / j``  when ``dv >= a^2 / j`` (acceleration reaches ``a``),
* ``t = 2 sqrt(dv / j)``   otherwise (triangular acceleration, peak ``sqrt(dv j)``),

and, its speed curve being point-symmetric, covers ``s = (v0 + v1) / 2 * t``.
``j = inf`` gives the trapezoid (``t = dv / a``).  A segment of length ``L``
runs accelerate (v0 -> vp), cruise at ``vp``, decelerate (vp -> v1): the 7
phases of the classic S-curve (e.g. Erkorkmaz & Altintas, IJMTM 41, 2001).

Across a program the look-ahead plans trapezoids (acceleration ``a``) and the
jerk limit is imposed by a moving-average (FIR) filter of length ``Tj = a / j``
on the speed: a trapezoid filtered so is exactly the 7-phase double-S with jerk
``a / Tj`` (Biagiotti & Melchiorri, "FIR filters for online trajectory
planning", Mechatronics 22, 2012; Tajima & Sencer, IJMTM 2016), acceleration
keeps flowing across short segments (a per-segment S-curve would return to zero
acceleration at every junction), and every rest-to-rest motion lasts ``Tj``
longer: a line reaching ``V`` and ``a`` takes ``L / V + V / a + a / j``, the closed
form of :func:`rest_to_rest_time`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..jit import clip, kernel


def change_time(dv, a, j):
    """Time of a rest-to-rest-acceleration speed change ``dv >= 0``."""
    dv = np.maximum(np.asarray(dv, dtype=float), 0.0)
    a = np.asarray(a, dtype=float)
    j = np.asarray(j, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        if j.ndim == 0:                  # one jerk limit: the same values, fewer passes
            jf = float(j)
            if math.isinf(jf):
                return np.asarray(dv / a + 0.0)
            return np.where(dv * jf >= a * a, dv / a + a / jf, 2.0 * np.sqrt(dv / jf))
        full = dv / a + np.where(np.isinf(j), 0.0, a / j)
        tri = 2.0 * np.sqrt(dv / j)
        return np.where(np.isinf(j) | (dv * j >= a * a), full, tri)


def change_dist(v0, v1, a, j):
    """Distance needed to change speed between ``v0`` and ``v1``."""
    v0 = np.asarray(v0, dtype=float)
    v1 = np.asarray(v1, dtype=float)
    return 0.5 * (v0 + v1) * change_time(np.abs(v1 - v0), a, j)


def _r2r_peak(length, a, j):
    """Peak speed of a rest-to-rest move of ``length`` with no speed cap: the root of
    ``2 change_dist(0, v) = v change_time(v) = L`` (module docstring), in closed form:
    ``v = sqrt(a L)`` (trapezoid, ``j = inf``); ``v = 2 L / (a/j + sqrt((a/j)^2 + 4 L / a))``
    (acceleration reaches ``a``: ``v^2 / a + v a / j = L``, valid when ``L >= 2 a^3 / j^2``);
    ``v = (L^2 j / 4)^(1/3)`` otherwise (triangular acceleration: ``2 v sqrt(v / j) = L``)."""
    length = np.maximum(length, 0.0)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        b = np.where(np.isinf(j), 0.0, a / j)                 # Tj = a / j
        full = 2.0 * length / (b + np.sqrt(b * b + 4.0 * length / a))
        tri = np.cbrt(length * length * j / 4.0)
        v = np.where(np.isinf(j), np.sqrt(a * length),
                     np.where(length >= 2.0 * a * b * b, full, tri))
    return np.where(length > 0, v, 0.0)


def rest_to_rest_time(length, vmax, a, j):
    """Exact time of one rest-to-rest 7-phase S-curve move of ``length`` (mm).

    Peak speed ``vp = min(vmax, v*)`` with ``v*`` the closed-form root of
    ``2 change_dist(0, v*) = L`` (:func:`_r2r_peak`: the 7-phase cases -- distance too
    short to reach ``a`` and/or ``vmax``); time ``= 2 change_time(vp) + (L - 2
    change_dist(0, vp)) / vp``.  When ``vp = vmax`` and ``vmax >= a^2 / j`` this is
    ``L / V + V / a + a / j``.  Equals the bisection it replaced
    (:func:`rest_to_rest_time_bisect`) to ~1e-15 relative (tests/test_sim_fast.py).
    """
    length = np.asarray(length, dtype=float)
    vmax = np.broadcast_to(np.asarray(vmax, dtype=float), length.shape)
    a = np.asarray(a, dtype=float)
    j = np.asarray(j, dtype=float)
    vp = np.minimum(vmax, _r2r_peak(length, a, j))
    with np.errstate(divide="ignore", invalid="ignore"):
        cruise = np.where(vp > 0, (length - 2 * change_dist(0.0, vp, a, j)) / vp, 0.0)
    return 2 * change_time(vp, a, j) + np.maximum(cruise, 0.0)


def rest_to_rest_time_1(length: float, vmax: float, a: float, j: float) -> float:
    """Scalar :func:`rest_to_rest_time` in plain floats (the one-block fast path)."""
    if length > 0:
        if math.isinf(j):
            v = math.sqrt(a * length)
        else:
            b = a / j
            v = (2.0 * length / (b + math.sqrt(b * b + 4.0 * length / a))
                 if length >= 2.0 * a * b * b else math.cbrt(length * length * j / 4.0))
    else:
        v = 0.0
    vp = min(vmax, v)
    if vp <= 0:
        return 2.0 * _change_time_1(max(vp, 0.0), a, j)
    ct = _change_time_1(vp, a, j)
    return 2.0 * ct + max((length - 2.0 * (0.5 * vp * ct)) / vp, 0.0)


def _change_time_1(dv: float, a: float, j: float) -> float:
    """Scalar :func:`change_time`."""
    dv = max(dv, 0.0)
    if math.isinf(j):
        return dv / a + 0.0
    if dv * j >= a * a:
        return dv / a + a / j
    return 2.0 * math.sqrt(dv / j)


def rest_to_rest_time_bisect(length, vmax, a, j, iters: int = 60):
    """Reference: :func:`rest_to_rest_time` by bisection of the peak speed (``iters``
    halvings of ``[0, vmax]``, the largest ``vp`` with ``2 change_dist(0, vp) <= L``)."""
    length = np.asarray(length, dtype=float)
    vmax = np.broadcast_to(np.asarray(vmax, dtype=float), length.shape)
    lo = np.zeros_like(length)
    hi = vmax.copy()
    fits = 2 * change_dist(0.0, hi, a, j) <= length
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        ok = 2 * change_dist(0.0, mid, a, j) <= length
        lo = np.where(ok, mid, lo)
        hi = np.where(ok, hi, mid)
    vp = np.where(fits, vmax, lo)
    with np.errstate(divide="ignore", invalid="ignore"):
        cruise = np.where(vp > 0, (length - 2 * change_dist(0.0, vp, a, j)) / vp, 0.0)
    return 2 * change_time(vp, a, j) + np.maximum(cruise, 0.0)


def peak_speed(v0, v1, vmax, length, a):
    """Trapezoid peak speed: ``vp^2 = min(vmax^2, (2 a L + v0^2 + v1^2) / 2)``."""
    v0 = np.asarray(v0, dtype=float)
    v1 = np.asarray(v1, dtype=float)
    vp2 = np.minimum(np.square(vmax), 0.5 * (2 * a * np.asarray(length, float) + v0 * v0 + v1 * v1))
    return np.maximum(np.sqrt(np.maximum(vp2, 0.0)), np.maximum(v0, v1))


def fir_smooth(values: np.ndarray, window: int) -> np.ndarray:
    """Causal moving average over ``window`` samples (the jerk filter; axis 0)."""
    if window <= 1:
        return np.asarray(values, dtype=float)
    x = np.asarray(values, dtype=float)
    pad = np.zeros((window,) + x.shape[1:])
    c = np.cumsum(np.concatenate([pad, x], axis=0), axis=0)
    return (c[window:] - c[:-window]) / window


def _phases(dv, a, j):
    """(t1, t2, ap): jerk phase, constant-acceleration phase, peak acceleration."""
    dv = np.maximum(dv, 0.0)
    inf = np.isinf(j)
    with np.errstate(divide="ignore", invalid="ignore"):
        full = inf | (dv * j >= a * a)
        t1 = np.where(inf, 0.0, np.where(full, a / j, np.sqrt(dv / j)))
        t2 = np.where(full, dv / a - np.where(inf, 0.0, a / j), 0.0)
        ap = np.where(full, a, j * t1)
    return t1, np.maximum(t2, 0.0), ap       # finite: a > 0, j > 0 or inf, dv >= 0


@dataclass(frozen=True)
class Profiles:
    """Per-segment S-curve data: speeds, phase times, limits and segment times."""

    v0: np.ndarray
    vp: np.ndarray
    v1: np.ndarray
    length: np.ndarray
    accel: np.ndarray
    jerk: np.ndarray
    ta1: np.ndarray
    ta2: np.ndarray
    tc: np.ndarray
    td1: np.ndarray
    td2: np.ndarray

    @property
    def duration(self) -> np.ndarray:
        return 2 * self.ta1 + self.ta2 + self.tc + 2 * self.td1 + self.td2


def plan(v0, v1, vmax, length, accel, jerk) -> Profiles:
    """Trapezoid profiles of segments with end speeds ``v0``/``v1`` (assumed feasible).

    ``jerk`` is kept for reporting; the jerk limit is applied by the FIR filter
    of length ``a / j`` (module docstring), not inside the segment.
    """
    inf = np.full_like(np.asarray(length, float), np.inf)
    vp = peak_speed(v0, v1, vmax, length, accel)
    ta1, ta2, _ = _phases(vp - v0, accel, inf)
    td1, td2, _ = _phases(vp - v1, accel, inf)
    s_a = 0.5 * (v0 + vp) * (2 * ta1 + ta2)
    s_d = 0.5 * (vp + v1) * (2 * td1 + td2)
    with np.errstate(divide="ignore", invalid="ignore"):
        tc = np.where(vp > 0, np.maximum(length - s_a - s_d, 0.0) / vp, 0.0)
    return Profiles(np.asarray(v0, float), vp, np.asarray(v1, float), np.asarray(length, float),
                    np.asarray(accel, float) + 0 * vp, inf, ta1, ta2,
                    tc if np.isfinite(tc).all() else np.nan_to_num(tc), td1, td2)


def _change(vs, sign, t1, t2, ap, j, tau):
    """s, v, a, jerk at ``tau`` into a speed change starting at ``vs`` (sign +1 / -1)."""
    jj = np.where(np.isinf(j), 0.0, j)
    tau = np.maximum(tau, 0.0)
    # phase 1: jerk sign*j
    p1 = np.minimum(tau, t1)
    s = vs * p1 + sign * jj * p1 ** 3 / 6.0
    v = vs + sign * jj * p1 ** 2 / 2.0
    acc = sign * jj * p1
    jerk = np.where(tau < t1, sign * jj, 0.0)
    # phase 2: constant acceleration
    p2 = clip(tau - t1, 0.0, t2)
    s = s + v * p2 + sign * ap * p2 ** 2 / 2.0
    v = v + sign * ap * p2
    acc = np.where(tau >= t1, sign * ap, acc)
    # phase 3: jerk -sign*j back to zero acceleration
    p3 = clip(tau - t1 - t2, 0.0, t1)
    s = s + v * p3 + sign * (ap * p3 ** 2 / 2.0 - jj * p3 ** 3 / 6.0)
    v = v + sign * (ap * p3 - jj * p3 ** 2 / 2.0)
    in3 = tau >= t1 + t2
    acc = np.where(in3, sign * (ap - jj * p3), acc)
    jerk = np.where(in3 & (tau < 2 * t1 + t2), -sign * jj, jerk)
    done = tau >= 2 * t1 + t2
    acc = np.where(done, 0.0, acc)
    jerk = np.where(done, 0.0, jerk)
    return s, v, acc, jerk


def evaluate(p: Profiles, seg: np.ndarray, tau: np.ndarray):
    """Distance along the segment, speed, acceleration and jerk at local time ``tau``."""
    v0, vp, v1 = p.v0[seg], p.vp[seg], p.v1[seg]
    a, j = p.accel[seg], p.jerk[seg]
    ta1, ta2, tc, td1, td2 = p.ta1[seg], p.ta2[seg], p.tc[seg], p.td1[seg], p.td2[seg]
    _, _, apa = _phases(vp - v0, a, j)
    _, _, apd = _phases(vp - v1, a, j)
    ta = 2 * ta1 + ta2
    tau = clip(tau, 0.0, ta + tc + 2 * td1 + td2)
    sa, va, aa, ja = _change(v0, 1.0, ta1, ta2, apa, j, tau)
    s_acc_end = 0.5 * (v0 + vp) * ta
    sc = s_acc_end + vp * (tau - ta)
    sd, vd, ad, jd = _change(vp, -1.0, td1, td2, apd, j, tau - ta - tc)
    in_a = tau < ta
    in_c = ~in_a & (tau < ta + tc)
    s = np.where(in_a, sa, np.where(in_c, sc, s_acc_end + vp * tc + sd))
    v = np.where(in_a, va, np.where(in_c, vp, vd))
    acc = np.where(in_a, aa, np.where(in_c, 0.0, ad))
    jerk = np.where(in_a, ja, np.where(in_c, 0.0, jd))
    return np.minimum(s, p.length[seg]), v, acc, jerk


def jerk_extra_s(p: Profiles, jerk) -> np.ndarray:
    """Extra time the jerk limit adds to the planned trapezoids, per segment.

    The trapezoid plan is cut into acceleration phases: maximal runs of
    accelerating (or decelerating) parts of consecutive segments with no cruise
    between them, so one phase may span many short segments.  A phase changing
    speed by ``dv`` between ``v_lo`` and ``v_hi`` takes ``change_time(dv)`` jerk-limited
    instead of ``dv / a``; the extra distance it covers is taken from the cruise at
    ``v_hi``, so the net cost is ``(change_time(dv) - dv / a) * dv / (2 v_hi)`` -- exactly
    ``a / (2 j)`` per phase for a rest-to-rest move reaching ``a``, which gives the
    closed form ``L / V + V / a + a / j``.  The cost is charged to the segment where
    the phase ends.
    """
    return phase_jerk_extra_s(p.vp, p.vp - p.v0, p.vp - p.v1, p.tc, p.accel, jerk)


def phase_jerk_extra_s(vp, dv_a, dv_d, tc, accel, jerk) -> np.ndarray:
    """:func:`jerk_extra_s` on plain arrays: peak speeds, the speed gained in each
    segment's acceleration part (``dv_a = vp - v0``) and lost in its deceleration part
    (``dv_d = vp - v1``), cruise times ``tc``, accelerations; ``jerk`` scalar or per segment."""
    n = vp.shape[0]
    if n == 0:
        return np.zeros(0)
    k = _PHASE_EXTRA.get_if_loaded()      # a pass-through post does not import numba
    acc = np.broadcast_to(np.asarray(accel, dtype=float), (n,))
    jrk = np.broadcast_to(np.asarray(jerk, dtype=float), (n,))
    if k is not None and (acc > 0).all() and (jrk > 0).all():       # no 0 / 0 to mimic
        out = np.zeros(n)
        k(np.asarray(vp, dtype=float), np.asarray(dv_a, dtype=float), np.asarray(dv_d, dtype=float),
          np.asarray(tc, dtype=float), np.ascontiguousarray(acc), np.ascontiguousarray(jrk), out)
        return out
    eps = 1e-9
    # token stream A_i, C_i, D_i (type +1 / 0 / -1), present where they exist
    present = np.empty((n, 3), bool)
    present[:, 0] = dv_a > eps
    present[:, 1] = tc > 1e-9
    present[:, 2] = dv_d > eps
    sel = np.flatnonzero(present.ravel())
    if sel.size == 0:
        return np.zeros(n)
    tok = np.zeros((n, 3))
    tok[:, 0] = dv_a
    tok[:, 2] = dv_d
    dv = tok.ravel()[sel]
    seg = sel // 3
    typ = 1 - (sel - 3 * seg)
    start = np.empty(sel.size, bool)
    start[0] = True
    np.not_equal(typ[1:], typ[:-1], out=start[1:])
    pid = np.cumsum(start) - 1
    first = np.flatnonzero(start)
    last = np.empty_like(first)
    last[:-1] = first[1:] - 1
    last[-1] = sel.size - 1
    dv_sum = np.bincount(pid, weights=dv)
    ptype = typ[first]
    s_first, s_last = seg[first], seg[last]
    v_hi = np.where(ptype > 0, vp[s_last], vp[s_first])
    a = accel[s_first] if np.ndim(accel) else accel
    j = jerk[s_first] if np.ndim(jerk) else jerk
    with np.errstate(divide="ignore", invalid="ignore"):
        extra = (change_time(dv_sum, a, j) - dv_sum / a) * dv_sum / (2.0 * v_hi)
    keep = (ptype != 0) & (v_hi > 0)
    out = np.where(keep, extra, 0.0)
    extra = out if np.isfinite(out).all() else np.where(keep, np.nan_to_num(extra), 0.0)
    return np.bincount(s_last, weights=extra, minlength=n)


def _phase_extra_loop(vp, dv_a, dv_d, tc, accel, jerk, out):
    """Compiled form of :func:`phase_jerk_extra_s` (``accel``, ``jerk`` per segment): the
    token stream walked once, each phase's speed change summed in token order (as
    ``np.bincount``), its cost from :func:`change_time`'s formulas, charged where it ends."""
    n = vp.shape[0]
    big = np.finfo(np.float64).max
    ptype = 2                              # no phase open
    dv_sum, s_first, s_last = 0.0, 0, 0
    for i in range(n + 1):
        for slot in range(3):
            if i < n:
                if slot == 0:
                    present, typ, dv = dv_a[i] > 1e-9, 1, dv_a[i]
                elif slot == 1:
                    present, typ, dv = tc[i] > 1e-9, 0, 0.0
                else:
                    present, typ, dv = dv_d[i] > 1e-9, -1, dv_d[i]
                if not present:
                    continue
            else:
                if slot > 0:
                    break
                typ = 3                    # the end closes the last phase
            if typ != ptype:
                if ptype != 2:             # close the open phase
                    v_hi = vp[s_last] if ptype > 0 else vp[s_first]
                    if ptype != 0 and v_hi > 0:
                        a, j = accel[s_first], jerk[s_first]
                        d = max(dv_sum, 0.0)
                        if math.isinf(j):
                            t = d / a + 0.0
                        elif d * j >= a * a:
                            t = d / a + a / j
                        else:
                            t = 2.0 * math.sqrt(d / j)
                        x = (t - dv_sum / a) * dv_sum / (2.0 * v_hi)
                        if x != x:
                            x = 0.0
                        elif x > big:
                            x = big
                        elif x < -big:
                            x = -big
                        out[s_last] += x
                    else:
                        out[s_last] += 0.0
                ptype, dv_sum, s_first = typ, 0.0, i
            if i < n:
                dv_sum += dv
                s_last = i


_PHASE_EXTRA = kernel(_phase_extra_loop)
