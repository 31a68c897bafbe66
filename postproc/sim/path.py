"""Flatten a block / run stream into numpy segment arrays for the motion model.

:func:`from_items` turns :class:`~postproc.model.Block` s and
:class:`~postproc.model.Run` s into a :class:`Path`: one row per segment
(feed line, arc / helix kept analytic, rapid), with the speed asked for, the
places where the control must stop (program start and end, tool change, M0/M1,
spindle and coolant changes, other M codes, dwells, canned cycles, machine
moves, rapid <-> feed changes, G61 exact stop) and dwell time before each
segment.  Comments and other non-motion words do not stop.  Unknown start
coordinates are resolved with :func:`postproc.model.fill_unknown`.  A
``G64 P<tol>`` in the program sets the corner tolerance of the segments after
it (``tolerance_mm``; nan = the profile's).  Canned cycles expand to rapid /
feed / dwell / rapid moves (pecks are not modelled).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Iterable

import numpy as np

from ..model import PLANE_AXES, Block, Item, Kind, Run, fill_unknown

LINE, ARC, RAPID = 0, 1, 2
_STOP_EVENTS = {"tool_change", "stop", "program_end", "spindle", "coolant", "mcode"}
_P_WORD = re.compile(r"P\s*([-+]?\d*\.?\d+)", re.I)
_Q_WORD = re.compile(r"Q\s*([-+]?\d*\.?\d+)", re.I)


@dataclass(frozen=True)
class Path:
    """Segments as flat arrays (n segments; positions mm, speeds mm/s).

    ``p0``/``p1`` start / end points, ``kind`` LINE | ARC | RAPID, ``length``,
    ``feed_mm_s`` programmed speed, ``radius`` curvature radius (inf for lines),
    arc data (``center``, ``plane`` index 0 XY / 1 ZX / 2 YZ, ``theta0`` start
    angle, ``sweep`` signed angle, ``dz`` travel along the plane normal),
    ``t_in``/``t_out`` unit tangents at start / end, ``stop_before`` (control at
    rest before the segment), ``hard_stop_before`` (that stop comes from the
    motion itself -- rapid <-> feed, G61, cycle, machine move -- rather than from a
    non-motion word or a dwell), ``dwell_before_s``, ``tolerance_mm`` (nan: profile),
    ``line`` source line.  ``stop_at_end`` is always true (program end).
    """

    p0: np.ndarray
    p1: np.ndarray
    kind: np.ndarray
    length: np.ndarray
    feed_mm_s: np.ndarray
    radius: np.ndarray
    center: np.ndarray
    plane: np.ndarray
    theta0: np.ndarray
    sweep: np.ndarray
    dz: np.ndarray
    t_in: np.ndarray
    t_out: np.ndarray
    stop_before: np.ndarray
    hard_stop_before: np.ndarray
    dwell_before_s: np.ndarray
    tolerance_mm: np.ndarray
    line: np.ndarray
    dwell_end_s: float = 0.0
    #: LinuxCNC naive-CAM tolerance ``G64 Q`` per segment (P when Q is absent; nan: profile)
    naivecam_mm: np.ndarray | None = None

    def __len__(self) -> int:
        return int(self.length.shape[0])

    @property
    def s_start(self) -> np.ndarray:
        return np.concatenate([[0.0], np.cumsum(self.length)[:-1]]) if len(self) else self.length


class _Builder:
    """Collects raw segments (targets may hold nan) before geometry is computed."""

    def __init__(self) -> None:
        self.targets: list[np.ndarray] = []      # chunks of (m, 3) end points
        self.kind: list[np.ndarray] = []
        self.feed: list[np.ndarray] = []
        self.stop: list[np.ndarray] = []
        self.hard: list[np.ndarray] = []
        self.dwell: list[np.ndarray] = []
        self.tol: list[np.ndarray] = []
        self.qtol: list[np.ndarray] = []
        self.line: list[np.ndarray] = []
        self.arcs: dict[int, tuple] = {}         # segment index -> (center, cw, plane_idx, turns)
        self.n = 0
        self.pending_stop = True                 # program start
        self.pending_hard = False                # stop by motion type / G61 / cycle / G53
        self.pending_dwell = 0.0
        self.tolerance = math.nan
        self.naivecam = math.nan
        self.exact = False
        self.last_kind = None

    def add(self, pts, kind, feed, line, arc=None):
        pts = np.asarray(pts, dtype=float).reshape(-1, 3)
        m = pts.shape[0]
        if m == 0:
            return
        stop = np.full(m, self.exact, dtype=bool)
        if self.last_kind is not None and (kind == RAPID) != (self.last_kind == RAPID):
            self.pending_stop = self.pending_hard = True
        hard = stop.copy()
        stop[0] |= self.pending_stop
        hard[0] |= self.pending_hard
        dwell = np.zeros(m)
        dwell[0] = self.pending_dwell
        self.pending_stop, self.pending_dwell, self.pending_hard = False, 0.0, False
        self.targets.append(pts)
        self.hard.append(hard)
        self.kind.append(np.full(m, kind, dtype=np.int8))
        self.feed.append(np.broadcast_to(np.asarray(feed, dtype=float), (m,)).copy())
        self.stop.append(stop)
        self.dwell.append(dwell)
        self.tol.append(np.full(m, self.tolerance))
        self.qtol.append(np.full(m, self.naivecam))
        self.line.append(np.broadcast_to(np.asarray(line, dtype=np.int64), (m,)).copy())
        if arc is not None:
            self.arcs[self.n] = arc
        self.n += m
        self.last_kind = kind


def _feed_mm_s(block: Block, length_hint: float | None = None) -> float:
    m = block.modal
    f = m.feed_mm_min
    if f is None or f <= 0:
        return math.nan
    if m.feed_mode == "per_rev":
        return f * (m.spindle_rpm or 0.0) / 60.0 if m.spindle_rpm else math.nan
    if m.feed_mode == "inverse_time":
        return math.nan if length_hint is None else length_hint * f / 60.0
    return f / 60.0


def _events(b: _Builder, block: Block) -> None:
    for e in block.events:
        if e.kind in _STOP_EVENTS:
            b.pending_stop = True
        elif e.kind == "gcode":
            code = (e.code or "").upper().replace(" ", "")
            if code.startswith("G61"):
                b.exact = True
            elif code.startswith("G64"):
                b.exact = False
                m = _P_WORD.search(e.text or "")
                q = _Q_WORD.search(e.text or "")          # LinuxCNC: P also sets Q
                if code == "G64" and (m is None or float(m.group(1)) <= 0.0):
                    # LinuxCNC: G64 alone or P0 is "no tolerance" (inf; other planners read
                    # it as their own tolerance: no_tolerance_as_profile) and merges nothing
                    b.tolerance = math.inf
                    b.naivecam = float(q.group(1)) if q else 0.0
                    continue
                b.tolerance = float(m.group(1))
                b.naivecam = float(q.group(1)) if q else b.tolerance


def no_tolerance_as_profile(tol: np.ndarray, profile) -> np.ndarray:
    """Per-segment ``G64`` tolerances as ``profile``'s planner reads them: ``inf`` (a bare
    ``G64`` / ``P0``: LinuxCNC's "no tolerance") is nan (the profile's) on other planners."""
    if getattr(profile, "planner", "generic") == "linuxcnc":
        return tol
    return np.where(np.isinf(tol), np.nan, tol)


def _cycle(b: _Builder, block: Block, pos: np.ndarray, rapid_mm_s: float) -> None:
    """Drill-style expansion: rapid over the hole, rapid to R, feed to Z, dwell, rapid out."""
    params = dict(block.cycle.params) if block.cycle else {}
    x, y, z_ret = block.target
    z_r = params.get("R", z_ret)
    z_bottom = params.get("Z", z_r)
    feed = _feed_mm_s(block)
    b.pending_stop = b.pending_hard = True
    z0 = pos[2] if not math.isnan(pos[2]) else z_ret
    b.add([x, y, z0], RAPID, rapid_mm_s, block.line)
    b.pending_stop = b.pending_hard = True
    b.add([x, y, z_r], RAPID, rapid_mm_s, block.line)
    b.pending_stop = b.pending_hard = True
    b.add([x, y, z_bottom], LINE, feed, block.line)
    b.pending_stop = b.pending_hard = True
    b.pending_dwell += float(params.get("P", 0.0) or 0.0)
    b.add([x, y, z_ret], RAPID, rapid_mm_s, block.line)
    b.pending_stop = b.pending_hard = True


def _curve_points(block: Block) -> np.ndarray | None:
    curve = block.curve
    if curve is None:
        return None
    try:
        n = max(16, 8 * len(curve.ctrlpts))
        pts = np.array(curve.evaluate_list(list(np.linspace(0.0, 1.0, n + 1)[1:])), dtype=float)
    except Exception:   # pragma: no cover - a curve the model cannot evaluate: straight move
        return None
    return pts[:, :3] if pts.ndim == 2 and pts.shape[1] >= 3 else None


def from_items(items: Iterable[Item], *, rapid_mm_s: float = 20000.0 / 60.0) -> Path:
    """Flatten ``items`` into a :class:`Path` (see module docstring)."""
    b = _Builder()
    pos = np.full(3, np.nan)
    start = None
    for it in items:
        if isinstance(it, Run):
            if len(it) == 0:
                continue
            f = it.modal.feed_mm_min
            if b.n == 0 and start is None and np.isfinite(it.start).all():
                start = np.asarray(it.start, dtype=float)      # a stream opening with a run
            b.add(it.points, LINE, (f / 60.0) if f else math.nan, it.lines)
            pos = np.asarray(it.points[-1], dtype=float)
            continue
        blk: Block = it
        _events(b, blk)
        k = blk.kind
        if k is Kind.OTHER or blk.target is None:
            continue
        tgt = np.asarray(blk.target, dtype=float)
        tgt = np.where(np.isnan(tgt), pos, tgt)     # unset axes stay where they were
        if blk.machine_move:
            b.pending_stop = b.pending_hard = True
            if blk.via is not None:
                via = np.where(np.isnan(np.asarray(blk.via, float)), pos, np.asarray(blk.via, float))
                b.add(via, RAPID, rapid_mm_s, blk.line)
            b.add(tgt, RAPID, rapid_mm_s, blk.line)
            b.pending_stop = b.pending_hard = True
        elif k is Kind.RAPID:
            b.add(tgt, RAPID, rapid_mm_s, blk.line)
        elif k is Kind.FEED:
            b.add(tgt, LINE, _feed_mm_s(blk, float(np.linalg.norm(tgt - pos))
                                        if not np.isnan(pos).any() else None), blk.line)
        elif k is Kind.ARC and blk.arc is not None:
            a = blk.arc
            b.add(tgt, ARC, _feed_mm_s(blk), blk.line,
                  arc=(np.asarray(a.center, float), a.clockwise,
                       ["XY", "ZX", "YZ"].index(a.plane.value), max(1, int(a.turns))))
        elif k is Kind.ARC:
            b.add(tgt, LINE, _feed_mm_s(blk), blk.line)
        elif k is Kind.DWELL:
            b.pending_stop = True
            b.pending_dwell += float(blk.dwell_s or 0.0)
            continue
        elif k is Kind.CYCLE:
            _cycle(b, blk, pos, rapid_mm_s)
        elif k is Kind.CURVE:
            pts = _curve_points(blk)
            b.add(pts if pts is not None else tgt, LINE, _feed_mm_s(blk), blk.line)
        pos = tgt
    return _build(b, start=start)


def _empty() -> Path:
    z3, z = np.zeros((0, 3)), np.zeros(0)
    return Path(z3, z3, np.zeros(0, np.int8), z, z, z, z3, np.zeros(0, np.int8), z, z, z, z3, z3,
                np.zeros(0, bool), np.zeros(0, bool), z, z, np.zeros(0, np.int64))


def _build(b: _Builder, start: np.ndarray | None = None) -> Path:
    if b.n == 0:
        return _empty()
    tg = np.concatenate(b.targets)
    first = np.full((1, 3), np.nan) if start is None else np.asarray(start, float).reshape(1, 3)
    pts = fill_unknown(np.vstack([first, tg]))
    p0, p1 = pts[:-1].copy(), pts[1:].copy()
    kind = np.concatenate(b.kind)
    feed = np.concatenate(b.feed)
    stop = np.concatenate(b.stop)
    hard = np.concatenate(b.hard)
    dwell = np.concatenate(b.dwell)
    tol = np.concatenate(b.tol)
    qtol = np.concatenate(b.qtol)
    line = np.concatenate(b.line)
    n = p0.shape[0]
    d = p1 - p0
    length = np.linalg.norm(d, axis=1)
    radius = np.full(n, np.inf)
    center = np.zeros((n, 3))
    plane = np.zeros(n, np.int8)
    theta0 = np.zeros(n)
    sweep = np.zeros(n)
    dz = np.zeros(n)
    with np.errstate(invalid="ignore", divide="ignore"):
        t_in = d / length[:, None]
    t_out = t_in.copy()
    for i, (c, cw, pidx, turns) in b.arcs.items():
        g = _arc_geometry(p0[i], p1[i], c, cw, pidx, turns)
        if g is None:
            kind[i] = LINE
            continue
        (center[i], r, theta0[i], sweep[i], dz[i], length[i], radius[i], t_in[i], t_out[i]) = g
        plane[i] = pidx
    # drop zero-length moves, carrying their stop / dwell to the next segment
    keep = length > 1e-9
    if not keep.all():
        stop_c = np.cumsum(stop.astype(np.int64))
        hard_c = np.cumsum(hard.astype(np.int64))
        dwell_c = np.cumsum(dwell)
        idx = np.flatnonzero(keep)
        prev_idx = np.concatenate([[-1], idx[:-1]])
        s_before = np.where(prev_idx >= 0, stop_c[np.maximum(prev_idx, 0)], 0)
        d_before = np.where(prev_idx >= 0, dwell_c[np.maximum(prev_idx, 0)], 0.0)
        stop_k = (stop_c[idx] - s_before) > 0
        h_before = np.where(prev_idx >= 0, hard_c[np.maximum(prev_idx, 0)], 0)
        hard_k = (hard_c[idx] - h_before) > 0
        dwell_k = dwell_c[idx] - d_before
        tail_dwell = float(dwell_c[-1] - (dwell_c[idx[-1]] if idx.size else 0.0))
        arrays = [p0, p1, kind, length, feed, radius, center, plane, theta0, sweep, dz, t_in,
                  t_out, tol, line, qtol]
        (p0, p1, kind, length, feed, radius, center, plane, theta0, sweep, dz, t_in, t_out,
         tol, line, qtol) = (x[idx] for x in arrays)
        stop, dwell, hard = stop_k, dwell_k, hard_k
    else:
        tail_dwell = 0.0
    tail_dwell += b.pending_dwell
    return Path(p0, p1, kind, length, feed, radius, center, plane, theta0, sweep, dz,
                np.nan_to_num(t_in), np.nan_to_num(t_out), stop, hard & stop, dwell, tol, line,
                tail_dwell, qtol)


def _arc_geometry(p0, p1, c, cw, pidx, turns):
    i, j, k = PLANE_AXES[list(PLANE_AXES)[pidx]]
    ci, cj = (c[i] if not math.isnan(c[i]) else p0[i]), (c[j] if not math.isnan(c[j]) else p0[j])
    a0 = math.atan2(p0[j] - cj, p0[i] - ci)
    a1 = math.atan2(p1[j] - cj, p1[i] - ci)
    r = math.hypot(p0[i] - ci, p0[j] - cj)
    if r < 1e-9:
        return None
    if cw:
        sw = a1 - a0
        sw = sw - 2 * math.pi if sw >= -1e-12 else sw
        sw -= 2 * math.pi * (turns - 1)
    else:
        sw = a1 - a0
        sw = sw + 2 * math.pi if sw <= 1e-12 else sw
        sw += 2 * math.pi * (turns - 1)
    dzk = p1[k] - p0[k]
    length = math.hypot(r * sw, dzk)
    pitch = dzk / abs(sw)
    rad = (r * r + pitch * pitch) / r          # helix curvature radius
    center = np.zeros(3)
    center[i], center[j], center[k] = ci, cj, p0[k]
    def tangent(ang):
        t = np.zeros(3)
        sgn = 1.0 if sw > 0 else -1.0
        t[i], t[j] = -math.sin(ang) * r * sgn, math.cos(ang) * r * sgn
        t[k] = pitch
        return t / np.linalg.norm(t)
    return center, r, a0, sw, dzk, length, rad, tangent(a0), tangent(a0 + sw)


def polyline(points: np.ndarray, feed_mm_s: float, *, stop_ends: bool = True) -> Path:
    """A :class:`Path` of straight feed moves through ``points`` ((n + 1, 3), mm)."""
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] not in (2, 3):
        raise ValueError("points must be an (n, 3) array")
    if pts.shape[1] == 2:
        pts = np.hstack([pts, np.zeros((pts.shape[0], 1))])
    if np.isfinite(pts).all():
        return _finite_polyline(pts, feed_mm_s, stop_ends)
    b = _Builder()
    b.pending_stop = stop_ends
    b.targets.append(pts[1:])
    m = pts.shape[0] - 1
    b.kind.append(np.full(m, LINE, np.int8))
    b.feed.append(np.full(m, float(feed_mm_s)))
    st = np.zeros(m, bool)
    if m:
        st[0] = stop_ends
    b.stop.append(st)
    b.hard.append(np.zeros(m, bool))
    b.dwell.append(np.zeros(m))
    b.tol.append(np.full(m, np.nan))
    b.line.append(np.zeros(m, np.int64))
    b.n = m
    return _build(b, start=pts[0])


def polyline_segments(pts: np.ndarray, line: np.ndarray | None = None):
    """``(p0, p1, length, t, line)`` of the moves through finite ``pts`` ((n + 1, 3)), zero-length
    moves (<= 1e-9 mm) dropped as :func:`_build` drops them (``line``: per move, or zeros)."""
    p0, p1 = pts[:-1], pts[1:]
    d = p1 - p0
    length = np.linalg.norm(d, axis=1)
    if line is None:
        line = np.zeros(length.shape[0], np.int64)
    keep = length > 1e-9
    if not keep.all():
        p0, p1, d, length, line = p0[keep], p1[keep], d[keep], length[keep], line[keep]
    return p0, p1, length, d / length[:, None], line


def _finite_polyline(pts: np.ndarray, feed_mm_s: float, stop_ends: bool,
                     line: np.ndarray | None = None) -> Path:
    """:func:`polyline` of finite points without the general builder: the same arrays."""
    pts = np.array(pts, dtype=float)
    p0, p1, length, t, line = polyline_segments(pts, line)
    n = length.shape[0]
    if n == 0:
        return _empty()
    stop = np.zeros(n, bool)
    stop[0] = stop_ends
    z3 = np.zeros((n, 3))
    return Path(p0, p1, np.full(n, LINE, np.int8), length, np.full(n, float(feed_mm_s)),
                np.full(n, np.inf), z3, np.zeros(n, np.int8), np.zeros(n), np.zeros(n), np.zeros(n),
                t, t.copy(), stop, np.zeros(n, bool), np.zeros(n), np.full(n, np.nan),
                np.asarray(line, np.int64), 0.0)
