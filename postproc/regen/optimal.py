"""Global corner-aware CL points: dynamic programming over the candidate graph.

Minimises the predicted machining time of the whole run plus a penalty p per
point.  The time of a chain is modelled junction by junction: each segment
contributes half its length at the speed of each of its end junctions,

    T = sum_j (l_in(j) + l_out(j)) / (2 min(F, v_c(l_in, l_out, alpha_j))) + p * n,

v_c the profile's corner speed (the motion model's transition model).  A
junction's cost depends on three consecutive points, so the DP state is the
last segment (node j, offset d of the previous node): cost[j + e, e] =
min_d cost[j, d] + junction(j - d, j, j + e), processed in node order
(edges only go forward), O(M D^2) with D the largest offset.
"""

from __future__ import annotations

import numpy as np

from ..jit import clip, kernel

from .candidates import Candidates


def _junction_costs(c: Candidates, j0: int, j1: int, F: float, profile, corner,
                    penalty_s: float) -> np.ndarray:
    """J[j - j0, d - 1, e - 1]: cost of the junction at node j between edges (j-d, j) and
    (j, j+e), for nodes j0..j1-1 at once (inf where an edge is missing or infeasible)."""
    m, D = c.m, c.D
    js = np.arange(j0, j1)
    off = np.arange(1, D + 1)
    prev = js[:, None] - off[None, :]                       # (n, D)
    nxt = js[:, None] + off[None, :]
    okp = prev >= 0
    okn = nxt < m
    pv = np.where(okp, prev, 0)
    nx = np.where(okn, nxt, 0)
    fin = okp & c.feas[pv, off[None, :] - 1]
    fout = okn & c.feas[js[:, None], off[None, :] - 1]
    lin = np.where(fin, c.length[pv, off[None, :] - 1], np.nan)
    lout = np.where(fout, c.length[js[:, None], off[None, :] - 1], np.nan)
    p = c.sm.p
    a = p[js][:, None, :] - p[pv]                           # (n, D, 3)
    b = p[nx] - p[js][:, None, :]
    valid = fin[:, :, None] & fout[:, None, :]
    J = np.full(valid.shape, np.inf)
    if not valid.any():
        return J
    ni, di, ei = np.nonzero(valid)
    l1, l2 = lin[ni, di], lout[ni, ei]
    cosv = np.einsum("ij,ij->i", a[ni, di], b[ni, ei]) / np.maximum(l1 * l2, 1e-300)
    al = np.arccos(clip(cosv, -1.0, 1.0))
    v = np.minimum(F, corner(l1, l2, al, profile))
    J[ni, di, ei] = (l1 + l2) / (2 * np.maximum(v, 1e-9)) + penalty_s
    return J


def _dp_step_loop(cost, back, J, j0, j1):
    """Compiled form of the relaxation loop of :func:`optimal_chain` over nodes j0..j1-1
    (per target offset e the first d of least cost, as ``np.argmin``: a NaN wins)."""
    D = cost.shape[1]
    for j in range(j0, j1):
        for e in range(D):
            k = 0
            best = cost[j, 0] + J[j - j0, 0, e]
            if best == best:
                for d in range(1, D):
                    t = cost[j, d] + J[j - j0, d, e]
                    if t != t:
                        k, best = d, t
                        break
                    if t < best:
                        k, best = d, t
            if best - best == 0.0 and best < cost[j + e + 1, e]:   # finite and better
                cost[j + e + 1, e] = best
                back[j + e + 1, e] = k + 1


_DP_STEP = kernel(_dp_step_loop)


def optimal_chain(c: Candidates, feed_mm_min: float, profile, corner, penalty_s: float,
                  v_start_mm_s: float | None = None, v_end_mm_s: float | None = None,
                  chunk: int = 128) -> list[int]:
    m, D = c.m, c.D
    F = min(feed_mm_min, profile.max_feed_mm_min) / 60.0
    vs = F if v_start_mm_s is None else max(1e-3, min(F, v_start_mm_s))
    ve = F if v_end_mm_s is None else max(1e-3, min(F, v_end_mm_s))
    if m <= 2:
        return list(range(m))
    INF = np.inf
    cost = np.full((m, D), INF)
    back = np.full((m, D), -1, dtype=np.int64)
    e0 = c.feasible_offsets(0)
    if e0.size == 0:
        e0 = np.array([1])
    cost[e0, e0 - 1] = c.length[0, e0 - 1] / (2 * vs) + penalty_s
    back[e0, e0 - 1] = 0
    offs = np.arange(1, D + 1)
    kern = _DP_STEP.get()
    for j0 in range(1, m - 1, chunk):
        j1 = min(m - 1, j0 + chunk)
        J = _junction_costs(c, j0, j1, F, profile, corner, penalty_s)
        if kern is not None:
            kern(cost, back, J, j0, j1)
            continue
        for j in range(j0, j1):
            tot = cost[j][:, None] + J[j - j0]              # (d, e)
            k = np.argmin(tot, axis=0)
            best = tot[k, offs - 1]
            ok = np.isfinite(best)
            if not ok.any():
                continue
            e = offs[ok]
            tgt = j + e
            cur = cost[tgt, e - 1]
            better = best[ok] < cur
            if better.any():
                eb = e[better]
                cost[j + eb, eb - 1] = best[ok][better]
                back[j + eb, eb - 1] = k[ok][better] + 1
    last = cost[m - 1]
    din = np.flatnonzero(last < INF) + 1
    if din.size == 0:
        raise ValueError("no feasible chain")
    total = last[din - 1] + c.length[m - 1 - din, din - 1] / (2 * ve)
    d = int(din[int(np.argmin(total))])
    idx = [m - 1]
    cur = m - 1
    while cur > 0:
        pd = int(back[cur, d - 1])
        cur -= d
        idx.append(cur)
        d = pd
        if cur > 0 and d <= 0:
            raise ValueError("broken back-pointer chain")
    return idx[::-1]


def zoned_optimal_chain(c: Candidates, feed_mm_min: float, profile, corner, penalty_s: float,
                        base: list[int]) -> list[int]:
    """The DP only where it can gain: over the stretches of the ``base`` chain (iso-chord)
    whose junctions are slower than the feed, each widened by one base point either side;
    elsewhere the base chain already runs at F with the fewest points and is kept."""
    from .candidates import sub_candidates

    F = min(feed_mm_min, profile.max_feed_mm_min) / 60.0
    if len(base) < 3:
        return base
    p = c.sm.p[np.asarray(base)]
    seg = np.diff(p, axis=0)
    L = np.linalg.norm(seg, axis=1)
    cosv = np.einsum("ij,ij->i", seg[:-1], seg[1:]) / np.maximum(L[:-1] * L[1:], 1e-300)
    al = np.arccos(clip(cosv, -1.0, 1.0))
    v = np.minimum(F, corner(L[:-1], L[1:], al, profile))
    slow = np.flatnonzero(v < F * (1 - 1e-9)) + 1          # indices into base
    if slow.size == 0:
        return base
    zones = []
    a = b = None
    for k in slow:
        lo, hi = max(0, k - 2), min(len(base) - 1, k + 2)
        if a is not None and lo <= b:
            b = max(b, hi)
        else:
            if a is not None:
                zones.append((a, b))
            a, b = lo, hi
    zones.append((a, b))
    out = list(base[:zones[0][0] + 1])
    for zi, (za, zb) in enumerate(zones):
        s0, s1 = base[za], base[zb]
        sub = sub_candidates(c, s0, s1)
        chain = optimal_chain(sub, feed_mm_min, profile, corner, penalty_s)
        out.extend(s0 + j for j in chain[1:])
        nxt = zones[zi + 1][0] if zi + 1 < len(zones) else len(base) - 1
        out.extend(base[zb + 1:nxt + 1])
    return out


# ---- local search against the full motion model --------------------------------------

#: refine_chain: at most this many model evaluations per piece ...
REFINE_MAX_EVALS = 3000
#: ... and one per this much predicted slack (s) of the piece above its straight bound
REFINE_SLACK_PER_EVAL_S = 2.4e-5
#: ... and it stops after a round that gained less than this (s)
REFINE_MIN_GAIN_S = 2e-4
#: bevel moves: the new point this share of the way from a vertex to the next one
REFINE_BEVELS = (0.1, 0.2, 0.35)
#: shift moves: samples a vertex moves by
REFINE_SHIFTS = (-2, -1, 1, 2)


def refine_budget(t_s: float, bound_s: float) -> int:
    """Model evaluations :func:`refine_chain` may spend on a piece predicted ``t_s`` whose
    straight-line bound is ``bound_s``: proportional to what can still be gained."""
    return int(min(REFINE_MAX_EVALS, max(0.0, t_s - bound_s) / REFINE_SLACK_PER_EVAL_S))


def _moves(ch: list[int], k: int, feas, max_points: int) -> list[tuple[int, int, list[int]]]:
    """Local moves at vertex k of ``ch`` as (lo, hi, nodes): ch[lo:hi] becomes nodes."""
    a, b, e = ch[k - 1], ch[k], ch[k + 1]
    out = []
    if len(ch) < max_points:
        for share in REFINE_BEVELS:
            q = b + max(1, int(round(share * (e - b))))
            if b < q < e and feas(b, q) and feas(q, e):
                out.append((k + 1, k + 1, [q]))
    for dj in REFINE_SHIFTS:
        j = b + dj
        if a < j < e and feas(a, j) and feas(j, e):
            out.append((k, k + 1, [j]))
    if k + 2 < len(ch):                             # b and c together (a pair or bevel)
        g0 = ch[k + 2]
        for dj in REFINE_SHIFTS:
            j, g = b + dj, e + dj
            if a < j and g < g0 and feas(a, j) and feas(j, g) and feas(g, g0):
                out.append((k, k + 2, [j, g]))
    if feas(a, e):
        out.append((k, k + 1, []))
    return out


def _apply(ch: list[int], moves) -> list[int]:
    out = list(ch)
    for lo, hi, nodes in sorted(moves, key=lambda mv: -mv[0]):
        out[lo:hi] = nodes
    return out


def refine_chain(c: Candidates, idx: list[int], feed_mm_min: float, profile, budget: int,
                 max_points: int, min_len_mm: float, t_idx: float | None = None,
                 before: np.ndarray | None = None,
                 after: np.ndarray | None = None) -> tuple[list[int], float]:
    """Local search on the chain ``idx`` judged by the full motion model (rest to rest, as
    ``postproc.sim.simulate_polyline``; many chains per model run,
    :func:`postproc.regen.timing.batch_times_s`) -- the planner's real rules, which the
    junction costs of :func:`optimal_chain` leave out (LinuxCNC: blend arcs at half
    tangential acceleration, lines at full, the block into the stop at half).

    Only vertices next to a junction slower than the feed are touched (elsewhere the
    chain already cruises at F).  Moves at vertex k (a, b, c = points k-1, k, k+1): a
    *bevel* -- a new point ``REFINE_BEVELS`` of the way from b to c: the short block caps
    the blend arcs at both its ends (tp.c: a blend uses at most half of each neighbour),
    so the long blocks keep more straight line at full acceleration where the speed is
    limited by acceleration rather than by the corners --, a shift of b, or of b and c
    together, by ``REFINE_SHIFTS`` samples, and the removal of b.  Every move keeps each
    edge feasible (chord error <= E, length within the candidate bounds) and the chain
    within ``max_points``.  Each round predicts every move on the current chain in one
    model run, applies the improving moves that do not touch each other (or the best
    one alone when together they are slower) and stops when a round gains less than
    ``REFINE_MIN_GAIN_S`` or ``budget`` chains have been predicted.  With ``before`` /
    ``after`` (the program's moves around the piece, :func:`postproc.regen.timing.
    with_context`) every chain is judged between them.  Returns the chain and its
    predicted time (``t_idx``: that of ``idx``, when known)."""
    from ..sim import simulate_polyline
    from .timing import with_context

    def poly(ch):
        return with_context(c.sm.p[ch], before, after)

    ch = list(idx)
    best = float(simulate_polyline(poly(ch), feed_mm_min, profile).total_time_s) if t_idx is None else t_idx
    zone = _slow_zone(c, ch, poly(ch), feed_mm_min, profile,
                      len(before) - 1 if before is not None and len(before) > 1 else 0)
    feas = _edge_test(c, min_len_mm)
    n_eval = 1
    while n_eval < budget and len(ch) > 2:
        moves = [mv for k in range(1, len(ch) - 1) if zone[ch[k]]
                 for mv in _moves(ch, k, feas, max_points)]
        moves = moves[:max(0, budget - n_eval)]
        if not moves:
            break
        step = _refine_round(ch, best, moves, poly, feed_mm_min, profile, max_points)
        n_eval += len(moves) + 1
        if step is None:
            break
        prev = best
        ch, best = step
        if prev - best < REFINE_MIN_GAIN_S:
            break
    return ch, best


def _slow_zone(c: Candidates, ch: list[int], q: np.ndarray, feed_mm_min: float, profile,
               lead: int) -> np.ndarray:
    """Per sample of ``c``: True between the neighbours of every junction of the chain
    ``ch`` (judged as the polyline ``q``, its own vertices from ``lead`` on) slower than
    0.98 F (junction speeds per vertex: without the naive-CAM merge)."""
    from dataclasses import replace

    from ..sim import simulate_polyline

    F = min(feed_mm_min, profile.max_feed_mm_min) / 60.0
    v = simulate_polyline(q, feed_mm_min, replace(profile, naivecam=False)).plan.v_junction
    v = v[lead:lead + len(ch)]
    zone = np.zeros(c.m + 1, np.int64)
    for k in np.flatnonzero(v < 0.98 * F):
        zone[ch[max(k - 1, 0)]] += 1
        zone[ch[min(k + 1, len(ch) - 1)] + 1] -= 1
    return np.cumsum(zone)[:-1] > 0


def _edge_test(c: Candidates, min_len_mm: float):
    """``feas(a, b)``: the edge from sample a to b is in the graph and at least
    ``min_len_mm`` long (each edge computed once: rounds ask about the same edges)."""
    p, D = c.sm.p, c.D
    known: dict[tuple[int, int], bool] = {}

    def feas(a: int, b: int) -> bool:
        ok = known.get((a, b))
        if ok is None:
            d = b - a
            ok = known[(a, b)] = 1 <= d <= D and bool(c.feas[a, d - 1]) and \
                float(np.linalg.norm(p[b] - p[a])) >= min_len_mm * (1 - 1e-9)
        return ok
    return feas


def _refine_round(ch: list[int], best: float, moves: list, poly, feed_mm_min: float, profile,
                  max_points: int) -> tuple[list[int], float] | None:
    """One round of :func:`refine_chain`: every move on ``ch`` predicted in one model run;
    the improving moves that do not touch each other applied together, or the best one
    alone when together they are slower.  None when no move improves on ``best``."""
    from .timing import batch_times_s

    trials = [_apply(ch, [mv]) for mv in moves]
    t = batch_times_s([poly(tr) for tr in trials], feed_mm_min, profile)
    order = np.argsort(t, kind="stable")
    if not t[order[0]] < best - 1e-7:
        return None
    chosen, used = [], np.zeros(len(ch) + 2, bool)
    for i in order:
        if not t[i] < best - 1e-7:
            break
        lo, hi, _ = moves[i]
        if not used[max(lo - 1, 0):hi + 2].any():
            chosen.append(moves[i])
            used[max(lo - 1, 0):hi + 2] = True
    comp = _apply(ch, chosen)
    t_comp = float(batch_times_s([poly(comp)], feed_mm_min, profile)[0]) if len(chosen) > 1 else np.inf
    if len(comp) <= max_points and t_comp < t[order[0]]:
        return comp, t_comp
    return trials[order[0]], float(t[order[0]])
