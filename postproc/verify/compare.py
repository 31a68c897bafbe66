"""The streaming comparison of two record streams (:func:`verify_records`).

Checks (each reported with what it compared):

1. **events** -- the sequence of non-motion event groups is equal, and each group
   happens at the same tool position (within ``position_tolerance_mm``) and after the
   same number of full-turn arcs;
2. **rapids** -- the same rapid / machine moves to the same points;
3. **cycles** -- the same canned cycles, every word, hole, return height, retract mode
   and feed;
4. **rotary** -- the same rotary / auxiliary axis words;
5. **arcs** -- the same full-turn arcs, in direction and turns;
6. **feeds** -- the feed rate is equal along the path;
7. **path** -- the symmetric Hausdorff distance between the feed paths
   (:mod:`postproc.verify.hausdorff`) is at most ``max_distance_mm``, and compared
   pieces are as long as each other within what that distance allows
   (:mod:`postproc.verify.passes`: a pass dropped or repeated).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import replace

import numpy as np

from ..model import PLANE_AXES, Program
from .hausdorff import _arc_total, _one_way, _paired, _polylines
from .declared import record_kw, strip_declared
from .passes import length_failure
from .passes import sweep as _sweep
from .records import CYCLE, EVENT, FEED, RAPID, ROTARY, TURN, Extract, FeedChunk, records
from .settings import Check, VerifyReport, VerifySettings, _axes, _cycle, _p, _turn


def _same_pos(p, q, tol: float) -> bool:
    for u, v in zip(p, q):
        nu, nv = math.isnan(u), math.isnan(v)
        if nu != nv:
            return False
        if not nu and abs(u - v) > tol:
            return False
    return True


def _show(keys) -> str:
    return "[" + ", ".join(" ".join(str(v) for v in k if v not in (None, "")) for k in keys) + "]"




# -- streaming comparison ----------------------------------------------------------------------
DISCRETE = (EVENT, RAPID, CYCLE, ROTARY, TURN)
TWO_PI = 2 * math.pi   # (the sweep of one arc move: postproc.verify.passes.sweep)


class _Turns:
    """Full turns of a side's arcs: consecutive arc moves about the same centre, in the
    same plane and direction, are summed; a sum of at least one turn is a
    ``(TURN, (plane, centre in the plane, signed sweep, radius), line)`` record.  A full circle has
    the same points whichever way and however often it is run, so the path distance
    cannot see its direction or its turns (``G2`` -> ``G3``, ``P2``); this can, and it
    also holds when a writer splits a multi-turn helix into one arc per turn."""

    CENTRE_TOL_MM = 1e-3

    def __init__(self) -> None:
        self.open: list | None = None       # [plane, centre, cw, sweep, radius, line]
        self.out: list = []

    def close(self) -> None:
        g, self.open = self.open, None
        if g is not None and abs(g[3]) >= TWO_PI - 1e-6:
            self.out.append((TURN, (g[0].value, g[1], g[3], g[4]), g[5]))

    def chunk(self, ch: FeedChunk) -> None:
        last = -2
        for i in sorted(ch.arcs):
            arc = ch.arcs[i]
            if np.isnan(ch.start[i]).any():
                self.close()
                continue
            sw, r = _sweep(ch.start[i], ch.end[i], arc)
            i0, i1, _ = PLANE_AXES[arc.plane]
            centre = (float(arc.center[i0]), float(arc.center[i1]))    # in the plane: a
            g = self.open                                            # helix's axis point moves
            follows = i == last + 1 or (i == 0 and last == -2)
            if g is not None and not (follows and g[0] == arc.plane and g[2] == arc.clockwise
                                      and max(abs(u - v) for u, v in zip(g[1], centre))
                                      <= self.CENTRE_TOL_MM):
                self.close()
                g = None
            if g is None:
                self.open = [arc.plane, centre, arc.clockwise, sw, r, int(ch.line[i])]
            else:
                g[3] += sw
            last = i
        if last != len(ch) - 1:
            self.close()


class _Side:
    """One program's record stream and what is pulled from it but not yet compared.

    The feed buffer is a deque of *groups*: the chunks up to the next barrier (a rapid
    or cycle point both paths pass through); its move counts are kept per group, so
    :meth:`pending` costs O(1) however many chunks a group holds (a program with an
    event on every feed line gives one chunk per line)."""

    def __init__(self, recs, name: str) -> None:
        self.recs = iter(recs)
        self.name = name
        self.done = False
        self.q = {k: deque() for k in DISCRETE}
        self.count = {k: 0 for k in DISCRETE}
        self.first_line = {k: 0 for k in DISCRETE}
        self.n_events = 0
        self.groups: deque = deque([[]])    # lists of FeedChunk, split at barriers
        self.group_moves: deque = deque([0])
        self.n_disc = 0
        self.length = 0.0               # chord length of every feed move pulled so far
        self.moves = 0                  # feed moves compared so far (global index offset)
        self.turns = _Turns()

    def _add(self, r, keep) -> None:
        kind = r[0]
        self.count[kind] += 1
        if keep[kind]:
            self.q[kind].append(r)

    def pull(self, keep) -> None:
        r = next(self.recs, None)
        if r is None:
            self.done = True
            self.turns.close()
            self._flush_turns(keep)
            return
        kind = r[0]
        if kind == FEED:
            ch = r[1]
            self.groups[-1].append(ch)
            self.group_moves[-1] += len(ch)
            self.length += float(ch.length.sum())
            if ch.arcs or self.turns.open is not None:
                self.turns.chunk(ch)
                self._flush_turns(keep)
            return
        if kind == EVENT:                # an event ends a run of arcs: count the turns
            self.turns.close()          # before it, so it is placed relative to them
            self._flush_turns(keep)
            r = (*r, self.count[TURN], bool(self.n_disc or self.length))   # after a move?
        self._add(r, keep)
        if kind == EVENT:
            self.n_events += len(r[1])
        elif kind in (RAPID, CYCLE):    # both paths pass through a rapid / cycle point
            self.n_disc += 1
            self.groups.append([])
            self.group_moves.append(0)
            self.turns.close()
            self._flush_turns(keep)

    def _flush_turns(self, keep) -> None:
        for r in self.turns.out:
            self._add(r, keep)
        self.turns.out.clear()

    def pending(self) -> tuple[list, bool, int]:
        """Feed chunks before the first barrier, whether a barrier follows, their moves."""
        return self.groups[0], len(self.groups) > 1, self.group_moves[0]

    def take_group(self) -> None:
        """Drop the first group and the barrier after it (both compared)."""
        self.groups.popleft()
        self.group_moves.popleft()

    def replace_head(self, rest: FeedChunk) -> None:
        """The first group becomes ``rest`` (what is left after a cut)."""
        self.groups[0] = [rest] if len(rest) else []
        self.group_moves[0] = len(rest)

    def all_chunks(self) -> list:
        out = [c for g in self.groups for c in g]
        self.groups, self.group_moves = deque([[]]), deque([0])
        return out


_NAMES = {EVENT: "events", RAPID: "rapids", CYCLE: "cycles", ROTARY: "rotary", TURN: "arcs"}


class _Stream:
    """The streaming comparison of two record streams (see :func:`verify_records`)."""

    def __init__(self, a: _Side, b: _Side, s: VerifySettings) -> None:
        self.a, self.b, self.s = a, b, s
        self.fail = {k: None for k in DISCRETE}
        self.keep = {k: True for k in DISCRETE}
        self.dmax = 0.0
        self.worst = (0.0, 0, 0)         # largest distance found, line in a, line in b
        self.paired_only = True
        self.feed_fail: tuple[str, tuple[int, int]] | None = None
        self.feed_bad_general = 0
        self.feed_bad_paired = 0
        self.segments = [0, 0]
        self.notes: set[str] = set()
        self.last_try = 0
        self.max_buffer = 0
        self.end_added = False           # the added end code was found at b's end
        self.added_left = list(s.added_groups)
        self.added_late: tuple | None = None    # an added group found after b's first move
        self.length_fail: tuple | None = None   # the first piece pair of unequal length

    # discrete records: compared as soon as both sides have one
    def _discrete(self) -> None:
        a, b, s = self.a, self.b, self.s
        tol = s.position_tolerance_mm
        for kind in DISCRETE:
            qa, qb = a.q[kind], b.q[kind]
            while kind == EVENT and qb and qb[0][1] in self.added_left:
                r = qb.popleft()
                self.added_left.remove(r[1])
                if r[5] and self.added_late is None:
                    self.added_late = (f"the block {_show(r[1])} the post writes before the "
                                       f"first move is at {b.name}:{r[2]}, after moves",
                                       (0, r[2]))
            while qa and qb:
                ra, rb = qa.popleft(), qb.popleft()
                if self.fail[kind] is None:
                    msg = self._differ(kind, ra, rb, tol)
                    if msg is not None:
                        self.fail[kind] = (msg, (ra[2], rb[2]))
                        self.keep[kind] = False
                        qa.clear(); qb.clear()
            if kind == EVENT and s.added_end_code and qb and a.done and not self.end_added \
                    and qb[0][1] == (("program_end", s.added_end_code),):
                qb.popleft()                # the end code written for an input without one
                self.end_added = True
            for side, q, other in ((a, qa, b), (b, qb, a)):
                if q and other.done and self.fail[kind] is None:
                    self.fail[kind] = self._unmatched(kind, q[0], side)
                    self.keep[kind] = False
                    qa.clear(); qb.clear()

    def _differ(self, kind, ra, rb, tol):
        na, nb = self.a.name, self.b.name
        i = self.a.count[kind] - len(self.a.q[kind])
        if kind == EVENT:
            if ra[1] != rb[1]:
                return (f"event group {i} differs: {na}:{ra[2]} {_show(ra[1])} "
                        f"vs {nb}:{rb[2]} {_show(rb[1])}")
            if not _same_pos(ra[3], rb[3], tol):
                return (f"event group {i} {_show(ra[1])} happens at {_p(ra[3])} ({na}:{ra[2]}) "
                        f"but at {_p(rb[3])} ({nb}:{rb[2]})")
            if ra[4] != rb[4]:              # a full circle ends where it starts
                return (f"event group {i} {_show(ra[1])} comes after {ra[4]} full-turn arcs "
                        f"in {na}:{ra[2]} but after {rb[4]} in {nb}:{rb[2]}")
        elif kind == RAPID:
            p, q = ra[1], rb[1]
            if len(p) != len(q) or not _same_pos(p, q, tol):
                return f"rapid {i} goes to {_p(p)} in {na}:{ra[2]} but to {_p(q)} in {nb}:{rb[2]}"
        elif kind == CYCLE:
            if not self._same_cycle(ra[1], rb[1], tol):
                return f"cycle {i} differs: {na}:{ra[2]} {_cycle(ra[1])} vs {nb}:{rb[2]} {_cycle(rb[1])}"
        elif kind == ROTARY:
            p, q = ra[1], rb[1]
            rt = self.s.rotary_tolerance_deg
            if [x for x, _ in p] != [x for x, _ in q] or not _same_pos(
                    [v for _, v in p], [v for _, v in q], rt) or not _same_pos(ra[3], rb[3], tol):
                return (f"rotary move {i} differs: {na}:{ra[2]} {_axes(p)} at {_p(ra[3])} "
                        f"vs {nb}:{rb[2]} {_axes(q)} at {_p(rb[3])}")
        else:
            (pa, ca, sa, r), (pb, cb, sb, _) = ra[1], rb[1]
            if pa != pb or not _same_pos(ca, cb, tol) or \
                    abs(sa - sb) > 1e-4 + 2 * tol / max(r, tol):
                return (f"full-turn arc {i} differs: {na}:{ra[2]} {_turn(ra[1])} "
                        f"vs {nb}:{rb[2]} {_turn(rb[1])}")
        return None

    def _same_cycle(self, p, q, tol) -> bool:
        ft = self.s.feed_tolerance_mm_min
        fa, fb = p[6], q[6]
        feed_ok = (math.isnan(fa) and math.isnan(fb)) or abs(fa - fb) <= ft
        return (p[0] == q[0] and [x for x, _ in p[1]] == [x for x, _ in q[1]]
                and all(abs(u - v) <= max(tol, 1e-3) for (_, u), (_, v) in zip(p[1], q[1]))
                and _same_pos(p[2:5], q[2:5], tol) and p[5] == q[5] and feed_ok
                and p[7] == q[7])

    def _unmatched(self, kind, r, side):
        lines = (r[2], 0) if side is self.a else (0, r[2])
        if kind == EVENT:
            return (f"event groups differ in number; first unmatched: {side.name}:{r[2]} "
                    f"{_show(r[1])}", lines)
        what = {RAPID: "rapid moves", CYCLE: "canned cycles", ROTARY: "rotary moves",
                TURN: "full-turn arcs"}[kind]
        return f"{what} differ in number; first unmatched: {side.name}:{r[2]}", lines

    # feed path: compared piece by piece
    def _compare(self, ca: FeedChunk, cb: FeedChunk) -> None:
        """Compare piece ``ca`` of one path with piece ``cb`` of the other."""
        s = self.s
        if self.length_fail is None:           # a pass dropped or repeated (verify.passes)
            self.length_fail = length_failure(ca, cb, s.max_distance_mm,
                                              (self.a.name, self.b.name))
        fa = (ca.start, ca.end, ca.feed, ca.line, ca.arcs)
        fb = (cb.start, cb.end, cb.feed, cb.line, cb.arcs)
        total = max(_arc_total(fa, s), _arc_total(fb, s))
        if total > s.max_total_arc_samples:          # sample count ~ 1/sqrt(sagitta)
            s = replace(s, arc_sagitta_mm=s.arc_sagitta_mm * (total / s.max_total_arc_samples) ** 2)
            self.notes.add(f"; arcs sampled to {s.arc_sagitta_mm:.2g} mm to bound the cost")
        paired = _paired(fa, fb, s)
        if paired is not None and paired[0] > s.max_distance_mm:
            # one-for-one distance is only an upper bound: regenerated points that happen
            # to be as many as the input's do not correspond; certify the Hausdorff bound
            paired = None
        if paired is not None:
            d, bad, where = paired
            worst = (d, *where)
            if len(bad):
                self.feed_bad_paired += len(bad)
                if self.feed_fail is None:
                    i = int(bad[0])
                    self.feed_fail = (f"feed differs at move {self.a.moves + i + 1}: "
                                      f"F{fa[2][i]:g} ({self.a.name}:{fa[3][i]}) vs "
                                      f"F{fb[2][i]:g} ({self.b.name}:{fb[3][i]})",
                                      (int(fa[3][i]), int(fb[3][i])))
            self.segments[0] += len(ca)
            self.segments[1] += len(cb)
        else:
            self.paired_only = False
            A = _polylines(*fa[:3], fa[4], s, line=fa[3])[:4]
            B = _polylines(*fb[:3], fb[4], s, line=fb[3])[:4]
            ft = s.feed_tolerance_mm_min
            hab, wab, fab, (la, lb) = _one_way(A, B, s.max_distance_mm, ft)
            hba, wba, fba, (lb2, la2) = _one_way(B, A, s.max_distance_mm, ft)
            d = max(hab, hba)
            worst = (wab, la, lb) if wab >= wba else (wba, la2, lb2)
            self.feed_bad_general += fab + fba
            self.segments[0] += len(A[0])
            self.segments[1] += len(B[0])
        self.dmax = max(self.dmax, d)
        if worst[0] > self.worst[0]:
            self.worst = worst
        self.a.moves += len(ca)
        self.b.moves += len(cb)
    def _sync_cut(self, A: FeedChunk, B: FeedChunk) -> tuple[int, int] | None:
        """Move counts ``(i, j)`` such that ``A[:i]`` and ``B[:j]`` end at the same point:
        the same index when the ends agree (a re-post), else the last vertex of ``A``
        that some ``B`` vertex matches in position (``position_tolerance_mm`` per axis)
        and in arc length from the last cut (within 1 % + 10 ``max_distance_mm``:
        regenerated chords are slightly shorter than the polyline they replace)."""
        tol = self.s.position_tolerance_mm
        n, m = len(A), len(B)
        k = min(n, m)
        if k and np.all(np.abs(A.end[k - 1] - B.end[k - 1]) <= tol):
            return k, k
        sA, sB = np.cumsum(A.length), np.cumsum(B.length)
        j0 = np.searchsorted(sB, sA)
        best_i, best_j, best_gap = -1, -1, math.inf
        win = 0.01 * sA + 10 * self.s.max_distance_mm
        for off in range(-4, 5):
            j = np.clip(j0 + off, 0, m - 1)
            gap = np.abs(sB[j] - sA)
            ok = np.all(np.abs(A.end - B.end[j]) <= tol, axis=1) & (gap <= win)
            hit = np.flatnonzero(ok)
            if hit.size:
                i = int(hit[-1])
                if i > best_i or (i == best_i and gap[i] < best_gap):
                    best_i, best_j, best_gap = i, int(j[i]), float(gap[i])
        if best_i < 0:
            return None
        return best_i + 1, best_j + 1

    def _forced(self, A: FeedChunk, B: FeedChunk) -> tuple[FeedChunk, FeedChunk]:
        """Cut without a common vertex: at the ``A`` vertex ``q`` halfway along the shorter
        buffer, and on ``B`` at the point ``P`` nearest to ``q`` on the straight moves of ``B``
        within the arc-length window of :meth:`_sync_cut` (the move through ``P`` is split in
        two: the path as a set is unchanged).  Every point is still compared with a subset
        of the other path, so the result stays an upper bound.  Returns the remainders."""
        sA, sB = np.cumsum(A.length), np.cumsum(B.length)
        i = int(min(np.searchsorted(sA, 0.5 * min(sA[-1], sB[-1])), len(A) - 1))
        q = A.end[i]
        w = 0.01 * float(sA[i]) + 10 * self.s.max_distance_mm
        lo = sB - B.length
        cand = np.flatnonzero((sB >= sA[i] - w) & (lo <= sA[i] + w)
                              & ~np.isnan(B.start).any(axis=1))
        cand = np.array([k for k in cand.tolist() if k not in B.arcs], dtype=np.int64)
        if cand.size == 0:                  # no straight move near: cut at the nearest vertex
            j = int(min(np.searchsorted(sB, sA[i]), len(B) - 1))
            (ca, ra), (cb, rb) = A.split(i + 1), B.split(j + 1)
            self._compare(ca, cb)
            return ra, rb
        d = B.end[cand] - B.start[cand]
        L2 = np.einsum("ij,ij->i", d, d)
        t = np.clip(np.einsum("ij,ij->i", q - B.start[cand], d) / np.where(L2 > 0, L2, 1), 0, 1)
        P = B.start[cand] + d * t[:, None]
        best = int(np.argmin(np.linalg.norm(P - q, axis=1)))
        k, p = int(cand[best]), P[best]
        head, tail = B.split(k)
        mid, rest = tail.split(1)
        first = FeedChunk(mid.start, p[None, :].copy(), mid.feed, mid.line)
        second = FeedChunk(p[None, :].copy(), mid.end, mid.feed, mid.line)
        ca, ra = A.split(i + 1)
        self._compare(ca, FeedChunk.join([head, first]))
        return ra, FeedChunk.join([second, rest])

    def _feeds(self, final: bool = False) -> None:
        a, b = self.a, self.b
        while True:
            pa, bar_a, na = a.pending()
            pb, bar_b, nb = b.pending()
            self.max_buffer = max(self.max_buffer, na, nb)
            if bar_a and bar_b:
                self._compare(FeedChunk.join(pa), FeedChunk.join(pb))
                a.take_group()
                b.take_group()
                continue
            if final and a.done and b.done:
                rest_a, rest_b = a.all_chunks(), b.all_chunks()
                if rest_a or rest_b:
                    self._compare(FeedChunk.join(rest_a), FeedChunk.join(rest_b))
                return
            lim = self.s.stream_chunk_moves
            if min(na, nb) >= lim and min(na, nb) >= self.last_try + lim // 4:
                A, B = FeedChunk.join(pa), FeedChunk.join(pb)
                cut = self._sync_cut(A, B)
                if cut is not None:
                    (ca, ra), (cb, rb) = A.split(cut[0]), B.split(cut[1])
                    self._compare(ca, cb)
                    a.replace_head(ra)
                    b.replace_head(rb)
                    self.last_try = 0
                    continue
                a.replace_head(A)           # joined once: the next try does not join again
                b.replace_head(B)
                self.last_try = min(na, nb)
                if max(na, nb) >= self.s.stream_max_moves:
                    ra, rb = self._forced(A, B)
                    a.replace_head(ra)
                    b.replace_head(rb)
                    self.last_try = 0
                    continue
            return

    def run(self) -> None:
        a, b = self.a, self.b
        while not (a.done and b.done):
            if a.done:
                side = b
            elif b.done:
                side = a
            elif a.n_disc != b.n_disc:
                side = a if a.n_disc < b.n_disc else b
            else:
                side = a if a.length <= b.length else b
            side.pull(self.keep)
            self._discrete()
            self._feeds()
        self._discrete()
        self._feeds(final=True)

    def _discrete_check(self, kind, ok_text: str) -> Check:
        a, b = self.a, self.b
        fail = self.fail[kind]
        nb = b.count[kind] - (1 if kind == EVENT and self.end_added else 0)
        if kind == EVENT:
            nb -= len(self.s.added_groups) - len(self.added_left)
            if fail is None and self.added_late is not None:
                fail = self.added_late
            if fail is None and self.added_left:
                fail = (f"the block {_show(self.added_left[0])} the post writes is missing "
                        f"from {b.name}", (0, 0))
        if fail is None and kind == EVENT and self.s.added_end_code and not self.end_added:
            fail = (f"the end code {self.s.added_end_code} written for an input without one "
                    f"is missing from {b.name}", (0, 0))
        if fail is None and a.count[kind] != nb:
            fail = (f"{a.count[kind]} vs {nb} {_NAMES[kind]}", (0, 0))
        if fail is None:
            return Check(_NAMES[kind], True, ok_text)
        return Check(_NAMES[kind], False, fail[0], fail[1])

    def _feed_check(self) -> Check:
        a, s = self.a, self.s
        if self.feed_fail is not None or self.feed_bad_general:
            parts, lines = [], (0, 0)
            if self.feed_fail is not None:
                parts.append(f"{self.feed_fail[0]}; {self.feed_bad_paired} moves differ")
                lines = self.feed_fail[1]
            if self.feed_bad_general:
                parts.append(f"feed differs along the path on {self.feed_bad_general} pieces "
                             "(compared with the other program's nearest segment)")
            return Check("feeds", False, "; ".join(parts), lines)
        if self.paired_only:
            return Check("feeds", True, f"{a.moves} feed moves, equal feeds one for "
                         f"one (tol {s.feed_tolerance_mm_min:g} mm/min)")
        return Check("feeds", True, f"{self.segments[0]} + {self.segments[1]} "
                     "path segments: feed equal to the other program's segment along the path")

    def _path_check(self) -> Check:
        s = self.s
        how = "moves one for one" if self.paired_only else "certified bound, KD-tree"
        note = "".join(sorted(self.notes))
        limit = s.max_distance_mm
        if self.dmax <= limit and self.length_fail is not None:
            return Check("path", False, *self.length_fail)
        if self.dmax <= limit:
            return Check("path", True, f"symmetric Hausdorff distance of the feed paths <= "
                         f"{self.dmax:.6f} mm ({how}, piecewise; limit {limit:g} mm{note})")
        w, la, lb = self.worst
        where = f"between {self.a.name}:{la} and {self.b.name}:{lb}"
        if w > limit:
            text = (f"the feed paths are {w:.6f} mm apart {where} (limit {limit:g} mm{note})")
        else:
            text = (f"distance not certified within the limit {limit:g} mm: largest found "
                    f"{w:.6f} mm {where}, certified bound {self.dmax:.6f} mm ({how}{note})")
        return Check("path", False, text, (la, lb))

    def report(self) -> VerifyReport:
        a, s = self.a, self.s
        rep = VerifyReport()
        tol = s.position_tolerance_mm
        rep.checks.append(self._discrete_check(EVENT, (
            f"{a.count[EVENT]} event groups ({a.n_events} events) equal, in order, "
            f"at the same positions (tol {tol:g} mm)")))
        rep.checks.append(self._discrete_check(RAPID, (
            f"{a.count[RAPID]} rapid moves to equal points (tol {tol:g} mm)")))
        rep.checks.append(self._discrete_check(CYCLE, (
            f"{a.count[CYCLE]} canned cycles equal (every word, hole, return height, "
            "retract mode, feed)")))
        rep.checks.append(self._discrete_check(ROTARY, (
            f"{a.count[ROTARY]} rotary / auxiliary axis moves equal "
            f"(tol {s.rotary_tolerance_deg:g} deg)")))
        rep.checks.append(self._discrete_check(TURN, (
            f"{a.count[TURN]} full-turn arcs equal in direction and turns")))
        rep.checks.append(self._feed_check())
        rep.max_distance_mm = self.dmax
        rep.checks.append(self._path_check())
        return rep


def verify_records(ra, rb, settings: VerifySettings = VerifySettings(),
                   names=("a", "b")) -> VerifyReport:
    """Compare two record streams (:func:`postproc.verify.records.records`) in lockstep.

    Events, rapids and cycles are compared one for one as soon as both sides have
    the next one; after the first difference of a kind only counts are kept.
    The side pulled next is the one behind (fewer rapids and cycles, then less
    feed arc length), so both advance together.  The feed paths are compared
    piece by piece between *cuts*: every rapid or cycle (both paths pass through
    its point), else, every ``stream_chunk_moves`` moves, a
    common vertex found by :meth:`_Stream._sync_cut` (run end points are kept
    by regeneration).  The maximum over pieces is an upper bound of the
    symmetric Hausdorff distance of the whole paths (a point of piece ``A_k``
    is no farther from ``B`` than from ``B_k``).  A side buffering more than
    ``stream_max_moves`` moves without a common vertex is cut at the point of
    the other path nearest to one of its vertices (:meth:`_Stream._forced`;
    still an upper bound).  Memory is
    bounded by the buffers, not by the program length.
    """
    st = _Stream(_Side(ra, names[0]), _Side(rb, names[1]), settings)
    st.run()
    return st.report()


def verify_extracts(xa: Extract, xb: Extract, settings: VerifySettings = VerifySettings(),
                    names=("a", "b")) -> VerifyReport:
    """:func:`verify_records` of two in-memory extracts."""
    return verify_records(iter(xa), iter(xb), settings, names)


def verify_programs(a: Program, b: Program, settings: VerifySettings = VerifySettings(),
                    output_dialect=None) -> VerifyReport:
    """Compare two programs, streaming (each item stream is consumed once).

    ``a``'s canned cycles that ``output_dialect`` (default: ``b``'s registered
    dialect) lacks are compared as the moves the writer expands them into."""
    if output_dialect is None:
        from ..dialects import get_dialect
        from ..errors import ReposError

        try:
            output_dialect = get_dialect(b.info.dialect)
        except ReposError:
            output_dialect = None
    ra = records(a.items, input_dialect=a.info.dialect, expand_cycles_for=output_dialect,
                 **record_kw(settings, "input"))
    rb = records(strip_declared(b.items, settings.declared_smoothing, b.info.file),
                 input_dialect=b.info.dialect, file=b.info.file, **record_kw(settings, "output"))
    return verify_records(ra, rb, settings, names=(a.info.file, b.info.file))
