"""5-axis posting: CL tool vectors through the machine kinematics (docs/kinematics.md).

:func:`transform` turns the blocks of a CL program whose tool vectors leave
(0, 0, 1) into blocks the shared writer writes as they are: every motion block
gets its target and its rotary words (``Block.rotary``) and no tool vector.

* ``rtcp = true``: the target stays the tool tip in the part frame; the
  dialect's TCP mode frames the moves (``tcp_on`` after a tool change, before
  the first move; ``tcp_off`` before the next tool change and at the end).
* ``rtcp = false``: the target is the machine X Y Z of the inverse kinematics,
  feed moves are linearised (``postproc.emit.multiaxis_lin``) and those that
  turn a rotary axis are fed in inverse time (``G93``, ``F`` = 1 / minutes,
  ``G94`` restored on the next other move).
* 3+2 arcs (angles unchanged) stay G2/G3 where their axis is a machine axis
  (always with RTCP); others are cut into chords within the tolerance.
* A flip (``postproc.kinematics.solve``) is retract along the tool axis by
  ``retract_mm``, rotate, re-enter at the same point, continue.

Angles come from ``postproc.kinematics.solve.solve`` over all CL points in order.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

import numpy as np

from ..errors import Code, ReposError
from ..model import PLANE_AXES, Arc, Block, Event, Kind, Modal, Plane
from .multiaxis_lin import parts_needed, sub_points
from .words import register

_UP = (0.0, 0.0, 1.0)
_CL_KINDS = (Kind.RAPID, Kind.FEED, Kind.ARC)
_NORMAL_PLANE = {2: Plane.XY, 1: Plane.ZX, 0: Plane.YZ}


@dataclass(frozen=True)
class CLPoints:
    """The CL points of a program: item index, tip, unit tool vector and kind per point."""

    index: np.ndarray
    tips: np.ndarray
    vectors: np.ndarray
    kinds: tuple


@dataclass
class MultiAxisReport:
    """What the transform did (for the summary and the verifier)."""

    points: int = 0
    inserted: int = 0                     # linearisation points added
    runs: int = 0                         # stretches of feed moves with changing vectors
    arcs_kept: int = 0
    arcs_linearised: int = 0
    flips: int = 0
    ranges: tuple = ()                    # (min, max) degrees of the tilt and the C axis


_MODAL_FIELDS = tuple(f.name for f in fields(Modal))


def _modal_with(m: Modal, **changes) -> Modal:
    """``dataclasses.replace`` for the slotted, frozen Modal, without its per-call checks."""
    new = object.__new__(Modal)
    for name in _MODAL_FIELDS:
        object.__setattr__(new, name, changes[name] if name in changes else getattr(m, name))
    return new


def is_tilted(v) -> bool:
    return v is not None and any(abs(a - c) > 1e-9 for a, c in zip(v, _UP))


def needs_kinematics(items) -> Block | None:
    """The first motion block with a tool vector off (0, 0, 1), or ``None``."""
    for b in items:
        if isinstance(b, Block) and b.is_motion and is_tilted(b.tool_vector):
            return b
    return None


def cl_points(items) -> CLPoints:
    """Motion blocks with a known target, their tips and unit vectors ((0, 0, 1) if unset)."""
    idx, tips, vecs, kinds = [], [], [], []
    for i, b in enumerate(items):
        if not isinstance(b, Block) or b.kind not in _CL_KINDS or b.machine_move:
            continue
        t = b.target
        if t is None or any(v != v for v in t):
            continue
        idx.append(i)
        tips.append(t)
        vecs.append(b.tool_vector or _UP)
        kinds.append(b.kind)
    v = np.array(vecs, dtype=float).reshape(-1, 3)
    norm = np.linalg.norm(v, axis=1)
    v = v / np.where(norm > 0, norm, 1.0)[:, None]
    return CLPoints(np.array(idx, dtype=np.int64), np.array(tips, dtype=float).reshape(-1, 3),
                    v, tuple(kinds))


def tcp_words(dialect, on: bool, tool) -> Event | None:
    """The dialect's TCP on/off block as an event (``None`` when the dialect has none)."""
    text = getattr(dialect, "tcp_on" if on else "tcp_off", "")
    if not text:
        return None
    if "{tool}" in text:
        text = text.replace("{tool}", register(dialect, "", tool or 0))
    kind = "mcode" if text.strip().upper().startswith("M") else "gcode"
    return Event(kind, code=text.split()[0], text=text)


def _check(items, family, dialect, kin, file) -> None:
    if kin.rtcp and not getattr(dialect, "tcp_on", ""):
        raise ReposError(Code.NOT_WRITABLE_IN_DIALECT,
                         f"dialect {dialect.name} has no tool-centre-point (RTCP) mode",
                         file=file, hint="set tcp_on/tcp_off in a --dialect-config file, or "
                                         "--machine-set kinematics.rtcp=false")
    for b in items:
        if isinstance(b, Block) and b.kind in (Kind.CURVE, Kind.CYCLE) and b.is_motion:
            raise ReposError(Code.NOT_WRITABLE_IN_DIALECT,
                             f"{b.kind.value} moves are not posted through 5-axis "
                             "kinematics yet", file=file, line=b.line, source_line=b.text,
                             hint="output the toolpath as GOTO points (linear) in the CAM system")


def transform(items: list, family, kin, dialect, *, tolerance_mm: float, file: str = "<input>"
              ) -> tuple[list, MultiAxisReport, CLPoints]:
    """Blocks of ``items`` posted through ``family`` (module docstring)."""
    from ..kinematics.solve import solve

    _check(items, family, dialect, kin, file)
    cl = cl_points(items)

    def where(k: int) -> dict:
        b = items[int(cl.index[k])]
        return dict(file=file, line=b.line, source_line=b.text)

    sol = solve(family, cl.vectors, where=where)
    ang = np.column_stack([sol.tilt_deg, sol.rot_deg])
    emitter = _Emitter(items, family, kin, dialect, cl, ang, tolerance_mm, file)
    emitter.plan(sol)
    return emitter.run(), emitter.report, cl


class _Emitter:
    """Builds the output blocks (one pass over the items)."""

    def __init__(self, items, family, kin, dialect, cl, ang, tol, file):
        self.items, self.f, self.kin, self.d = items, family, kin, dialect
        self.cl, self.ang, self.tol, self.file = cl, ang, tol, file
        self.report = MultiAxisReport(points=len(cl.index))
        self.letters = family.rotary
        self.last_rot: list = [None, None]
        self.inverse_time = False
        self.tcp = False
        self.out: list = []

    # -- planning (vectorised) ---------------------------------------------------------
    def plan(self, sol) -> None:
        cl, n = self.cl, len(self.cl.index)
        self.joints = self.f.joints(cl.tips, self.ang[:, 0], self.ang[:, 1])
        self.flips = dict(zip(sol.flips, sol.reentry))
        self.report.flips = len(sol.flips)
        start = self.ang.copy()                      # angles each segment starts from
        for k, re in self.flips.items():
            start[k - 1] = re
        self.start = start
        moving = np.zeros(n, dtype=bool)
        if n > 1:
            moving[1:] = np.abs(self.ang[1:] - start[:-1]).max(axis=1) > 1e-9
        self.moving = moving
        feed = np.array([k is Kind.FEED for k in cl.kinds], dtype=bool)
        self.parts = np.ones(n, dtype=np.int64)
        if not self.kin.rtcp:
            seg = np.flatnonzero(moving & feed)
            seg = seg[seg >= 1]
            if len(seg):
                self.parts[seg] = parts_needed(self.f, cl.tips[seg - 1], cl.tips[seg],
                                               start[seg - 1], self.ang[seg], self.tol)
        self.report.inserted = int((self.parts - 1).sum())
        if n:
            self.report.ranges = tuple((float(self.ang[:, i].min()), float(self.ang[:, i].max()))
                                       for i in range(2))
        self._plan_subpoints()
        runs = moving & feed
        self.report.runs = int(np.count_nonzero(runs[1:] & ~runs[:-1]) + (runs[:1].sum()))

    def _plan_subpoints(self) -> None:
        """Sub-points of every linearised segment at once, with each sub-move's length."""
        cl = self.cl
        seg = np.flatnonzero(self.parts > 1)
        self.sub_at = {int(k): i for i, k in enumerate(seg)}
        if not len(seg):
            return
        n = self.parts[seg]
        which, joints, tips, _ = sub_points(self.f, cl.tips[seg - 1], cl.tips[seg],
                                            self.start[seg - 1], self.ang[seg], n)
        last = np.cumsum(n) - 1
        joints[last] = self.joints[seg]
        tips[last] = cl.tips[seg]
        first = last - n + 1
        prev_t = np.empty_like(tips)
        prev_t[1:] = tips[:-1]
        prev_t[first] = cl.tips[seg - 1]
        prev_a = np.empty((len(tips), 2))
        prev_a[1:] = joints[:-1, 3:]
        prev_a[first] = self.start[seg - 1]
        length = np.linalg.norm(tips - prev_t, axis=1)
        step = np.abs(joints[:, 3:] - prev_a).max(axis=1)
        self.sub_len = np.where(length < 1e-6, np.maximum(step, 1e-6), length)
        self.sub_joints, self.sub_tips, self.sub_first, self.sub_n = joints, tips, first, n

    # -- output -------------------------------------------------------------------------
    def run(self) -> list:
        pos = {int(i): k for k, i in enumerate(self.cl.index)}
        for i, b in enumerate(self.items):
            k = pos.get(i)
            if k is None:
                self._other(b)
            else:
                self._motion(b, k)
        last = self.items[-1] if self.items else None
        if self.inverse_time and last is not None:
            self.out.append(Block(Kind.OTHER, last.line, "", last.modal,
                                  events=(Event("feed_mode", "per_min"),)))
        if self.tcp:
            self._tcp(False, last)
        return self.out

    def _other(self, b) -> None:
        kinds = {e.kind for e in b.events} if isinstance(b, Block) else set()
        if self.tcp and kinds & {"tool_change", "program_end", "stop"}:
            self._tcp(False, b)
        if self.inverse_time and isinstance(b, Block) and (
                b.is_motion or any(e.kind != "comment" for e in b.events)):
            b = self._per_min(b)           # G94 back before the next command
        self.out.append(b)

    def _tcp(self, on: bool, b) -> None:
        ev = tcp_words(self.d, on, b.modal.tool if b is not None else None)
        self.tcp = on
        if ev is not None:          # the modal of the block before: no motion code rides along
            prev = self.out[-1] if self.out and isinstance(self.out[-1], Block) else b
            self.out.append(Block(Kind.OTHER, b.line if b is not None else 0, "", prev.modal,
                                  events=(ev,)))

    def _per_min(self, b: Block) -> Block:
        self.inverse_time = False
        return replace(b, events=(Event("feed_mode", "per_min"),) + tuple(b.events))

    def _rotary(self, a) -> tuple:
        t, r = float(a[0]), float(a[1])
        qt, qr = round(t, 4), round(r, 4)
        last = self.last_rot
        if qt == last[0] and qr == last[1]:
            return ()
        out = ()
        if qt != last[0]:
            out = ((self.letters[0], t),)
        if qr != last[1]:
            out += ((self.letters[1], r),)
        last[0], last[1] = qt, qr
        return out

    def _target(self, tip, joints) -> tuple:
        v = tip if self.kin.rtcp else joints[:3]
        return (float(v[0]), float(v[1]), float(v[2]))

    def _put(self, b: Block, target, a, *, kind=None, feed_inv=None, events=(), arc=None):
        modal = b.modal
        ev = tuple(events)
        if feed_inv is not None:
            if not self.inverse_time:
                ev = (Event("feed_mode", "inverse_time"),) + ev
                self.inverse_time = True
            modal = _modal_with(modal, feed_mode="inverse_time", feed_mm_min=feed_inv)
        elif self.inverse_time:
            ev = (Event("feed_mode", "per_min"),) + ev
            self.inverse_time = False
        if modal.tool_vector is not None:
            modal = _modal_with(modal, tool_vector=None)
        self.out.append(Block(kind or b.kind, b.line, b.text, modal, target, ev, arc, b.cycle,
                              b.dwell_s, None, self._rotary(a), b.machine_move, b.via, b.curve,
                              b.block_delete))

    def _motion(self, b: Block, k: int) -> None:
        if self.kin.rtcp and not self.tcp:
            self._tcp(True, b)
        if k in self.flips:
            self._flip(b, k)
        cl = self.cl
        if b.kind is Kind.ARC and k >= 1:
            self._arc(b, k)
            return
        if self.parts[k] > 1:
            self._linearised(b, k)
            return
        inv = self._inverse_feed(b, k, cl.tips[k - 1] if k else None, cl.tips[k],
                                 self.start[k - 1] if k else None, self.ang[k])
        self._put(b, self._target(cl.tips[k], self.joints[k]), self.ang[k], feed_inv=inv,
                  events=b.events)

    def _inverse_feed(self, b, k, p0, p1, a0, a1) -> float | None:
        """``F`` in 1/min for a feed move turning a rotary without RTCP, else ``None``."""
        if self.kin.rtcp or b.kind is Kind.RAPID or k == 0 or not self.moving[k]:
            return None
        f = b.modal.feed_mm_min
        if not f:
            return None
        length = float(np.linalg.norm(np.asarray(p1) - np.asarray(p0)))
        if length < 1e-6:         # rotation in place: the angle step (deg) as the length
            length = max(float(np.abs(np.asarray(a1) - np.asarray(a0)).max()), 1e-6)
        return f / length

    def _linearised(self, b: Block, k: int) -> None:
        i = self.sub_at[k]
        lo = int(self.sub_first[i])
        hi = lo + int(self.sub_n[i])
        f = b.modal.feed_mm_min
        joints, tips, lengths = self.sub_joints, self.sub_tips, self.sub_len
        for r in range(lo, hi):
            inv = f / float(lengths[r]) if f else None
            self._put(b, self._target(tips[r], joints[r]), joints[r, 3:], feed_inv=inv,
                      events=b.events if r == lo else ())

    def _flip(self, b: Block, k: int) -> None:
        """Retract along the tool axis at point k-1, rotate, re-enter there (then cut to k)."""
        cl, f = self.cl, self.f
        p, v = cl.tips[k - 1], cl.vectors[k - 1]
        up = p + self.kin.retract_mm * v
        new = np.array(self.flips[k], dtype=float)
        rapid = replace(b, kind=Kind.RAPID)
        old_j = f.joints(up[None], self.ang[k - 1:k, 0], self.ang[k - 1:k, 1])[0]
        self._put(rapid, self._target(up, old_j), self.ang[k - 1], kind=Kind.RAPID,
                  events=(Event("comment", text="repost: retract, rotate, re-enter"),))
        new_j = f.joints(up[None], new[None, 0], new[None, 1])[0]
        self._put(rapid, self._target(up, new_j), new, kind=Kind.RAPID)
        down = f.joints(p[None], new[None, 0], new[None, 1])[0]
        self._put(replace(b, kind=Kind.FEED), self._target(p, down), new, kind=Kind.FEED)

    def _arc(self, b: Block, k: int) -> None:
        if self.moving[k]:
            raise ReposError(Code.NOT_WRITABLE_IN_DIALECT,
                             "a CIRCLE/ whose tool vector changes along it is not posted "
                             "through 5-axis kinematics yet", file=self.file, line=b.line,
                             source_line=b.text)
        arc = b.arc
        if self.kin.rtcp:
            self.report.arcs_kept += 1
            self._put(b, self._target(self.cl.tips[k], None), self.ang[k], events=b.events,
                      arc=arc)
            return
        a = self.ang[k]
        f = self.f
        e = np.zeros(3)
        e[PLANE_AXES[arc.plane][2]] = 1.0
        c = np.array(arc.center, dtype=float)
        pts = f.inverse(np.array([c, c + e]), np.full(2, a[0]), np.full(2, a[1]))
        d = pts[1] - pts[0]
        m = int(np.argmax(np.abs(d)))
        if abs(abs(d[m]) - 1.0) < 1e-9:
            self.report.arcs_kept += 1
            new = Arc(center=tuple(float(x) for x in pts[0]),
                      clockwise=arc.clockwise if d[m] > 0 else not arc.clockwise,
                      plane=_NORMAL_PLANE[m], turns=arc.turns, radius_mm=arc.radius_mm)
            self._put(b, self._target(None, self.joints[k]), a, events=b.events, arc=new)
            return
        self.report.arcs_linearised += 1
        chord = arc_points(self.cl.tips[k - 1], arc, self.cl.tips[k], self.tol)
        joints = f.joints(chord, np.full(len(chord), a[0]), np.full(len(chord), a[1]))
        for i, j in enumerate(joints):
            self._put(replace(b, kind=Kind.FEED, arc=None), self._target(None, j), a,
                      kind=Kind.FEED, events=b.events if i == 0 else ())
        self.report.inserted += len(chord) - 1


def arc_points(start, arc: Arc, end, tol_mm: float) -> np.ndarray:
    """Points after ``start`` along ``arc`` to ``end``, chords within ``tol_mm`` (sagitta)."""
    i, j, nrm = PLANE_AXES[arc.plane]
    c = np.asarray(arc.center, dtype=float)
    s, e = np.asarray(start, float), np.asarray(end, float)
    r = math.hypot(s[i] - c[i], s[j] - c[j])
    a0 = math.atan2(s[j] - c[j], s[i] - c[i])
    a1 = math.atan2(e[j] - c[j], e[i] - c[i])
    sweep = a1 - a0
    if arc.clockwise:
        sweep = -((-sweep) % (2 * math.pi)) or -2 * math.pi
    else:
        sweep = (sweep % (2 * math.pi)) or 2 * math.pi
    sweep += math.copysign(2 * math.pi * (max(arc.turns, 1) - 1), sweep)
    step = 2.0 * math.acos(max(-1.0, 1.0 - min(tol_mm, r) / r)) if r > 0 else abs(sweep)
    n = max(1, math.ceil(abs(sweep) / max(step, 1e-9)))
    t = np.arange(1, n + 1) / n
    ang = a0 + sweep * t
    pts = np.empty((n, 3))
    pts[:, i] = c[i] + r * np.cos(ang)
    pts[:, j] = c[j] + r * np.sin(ang)
    pts[:, nrm] = s[nrm] + (e[nrm] - s[nrm]) * t
    pts[-1] = e
    return pts
