"""Prototype (issue 17): G2/G3 biarcs through the middle of the input's chord-sag band.

Not repost's post path: a measurement of what the executed-path budget could
win with arcs, on the real planner, for single-run XY polyline programs (the
S-curve, ellipse and heart cases of ``bench/tolerance.py``).

No smooth path can come closer to a polyline input than half its own chord
sagitta (the polyline zigzags that much about the curve it samples), and the
only path that close is the middle of the band.  Chords cannot follow it
fast (section 7 of docs/method.md: fine chords cost the real planner 2-3 %),
tangent arcs can: LinuxCNC runs a G1-continuous chain of G2/G3 without blends.

1. the input run's points are refit with repost's fitter
   (:func:`postproc.fit.fit_polyline`, fit tolerance 0.001 mm);
2. the refit curve, sampled every ~0.01 mm, is moved towards each input chord
   by half that chord's own sagitta (measured on the samples between its
   ends; linear between chord middles, a moving average over ``--smooth-mm``,
   tapered to 0 over ``--ramp-mm`` at the run's ends, which stay in place);
3. that mid-band curve is cut into biarcs (two tangent arcs between samples
   with the curve's tangents, equal tangent lengths), each piece as long as
   its arcs stay within ``--arc-tol-mm`` of the mid-band samples;
4. the arcs are written as G2/G3 with ``G64 P<p>`` and timed on the real
   planner; the input with only ``G64 P`` tuned to the same executed deviation
   (within 0.0005 mm, :func:`tolerance.tune_input`) is the comparison.

Usage::

    python bench/midband_arcs.py [--cases S-curve] [--json OUT]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE))


def input_run(text: str) -> tuple[np.ndarray, float]:
    """The first feed run of ``text`` as points (start included) and its feed (mm/min)."""
    from postproc.model import Run
    from postproc.parse import read_text
    from postproc.runs import group_runs

    for it in group_runs(read_text(text).items):
        if isinstance(it, Run):
            return np.asarray(it.polyline, dtype=float), float(it.modal.feed_mm_min)
    raise ValueError("no feed run")


def midband(q: np.ndarray, *, smooth_mm: float, ramp_mm: float, step_mm: float = 0.01):
    """Samples (n, 2) of the refit curve moved half of each input chord's sagitta towards it."""
    from postproc.fit import FitSettings, fit_polyline

    fit = fit_polyline(q, FitSettings(fit_tolerance_mm=0.001, chord_tolerance_mm=0.02))
    sp, par = fit.spline, fit.params
    lo, hi = sp.domain
    length = float(np.sum(np.linalg.norm(np.diff(q, axis=0), axis=1)))
    u = np.linspace(lo, hi, max(1000, int(length / step_mm)))
    _, d1, _ = sp.derivs(u, 2)
    c = sp(u)[:, :2]
    t = d1[:, :2] / np.linalg.norm(d1[:, :2], axis=1)[:, None]
    left = np.c_[-t[:, 1], t[:, 0]]
    seg = np.clip(np.searchsorted(par, u, side="right") - 1, 0, len(q) - 2)
    a, b = q[seg, :2], q[seg + 1, :2]
    ab = b - a
    # signed distance of each sample from its own input chord (+: left of the chord)
    side = (ab[:, 0] * (c[:, 1] - a[:, 1]) - ab[:, 1] * (c[:, 0] - a[:, 0])) / np.linalg.norm(ab, axis=1)
    sag = np.zeros(len(q) - 1)
    np.maximum.at(sag, seg, np.abs(side))
    sgn = np.zeros(len(q) - 1)
    np.add.at(sgn, seg, side)
    sag *= np.sign(sgn)
    umid = 0.5 * (par[:-1] + par[1:])
    delta = -0.5 * np.interp(u, umid, sag)                   # towards the chord
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(c, axis=0), axis=1))])
    w = max(1, int(smooth_mm / (s[-1] / len(s))) | 1)
    for _ in range(3):
        delta = np.convolve(np.pad(delta, w // 2, mode="edge"), np.ones(w) / w, mode="valid")
    r = np.clip(np.minimum(s, s[-1] - s) / ramp_mm, 0.0, 1.0)
    return c + (delta * r * r * (3.0 - 2.0 * r))[:, None] * left


def _tangent_arc(p0, t0, p1):
    """Centre and signed radius (+: counter-clockwise) of the arc from ``p0`` with tangent
    ``t0`` to ``p1`` (None for a straight line)."""
    n0 = np.array([-t0[1], t0[0]])
    ch = p1 - p0
    den = 2.0 * float(ch @ n0)
    if abs(den) < 1e-12:
        return None, math.inf
    r = float(ch @ ch) / den
    return (None, math.inf) if abs(r) > 2e4 else (p0 + r * n0, r)


def biarc(m: np.ndarray, tan: np.ndarray, i: int, k: int):
    """The biarc from sample i to k with the samples' tangents: joint, (centre, r) twice."""
    p0, p1, t0, t1 = m[i], m[k], tan[i], tan[k]
    v = p1 - p0
    tt = t0 + t1
    den = 2.0 * (1.0 - float(t0 @ t1))
    if den < 1e-14:
        d = 0.5 * float(np.linalg.norm(v))
    else:
        d = (-float(v @ tt) + math.sqrt(float(v @ tt) ** 2 + den * float(v @ v))) / den
    joint = 0.5 * (p0 + d * t0 + p1 - d * t1)
    c1, r1 = _tangent_arc(p0, t0, joint)
    c2, r2 = _tangent_arc(p1, -t1, joint)
    return joint, (c1, r1), (c2, -r2)


def _dist(c, r, pts, a, b) -> np.ndarray:
    if c is None:
        ab = b - a
        t = np.clip(((pts - a) @ ab) / float(ab @ ab), 0.0, 1.0)
        return np.linalg.norm(pts - (a + t[:, None] * ab), axis=1)
    return np.abs(np.linalg.norm(pts - c, axis=1) - abs(r))


def fit_biarcs(m: np.ndarray, tol_mm: float) -> list[tuple[int, int]]:
    """Greedy pieces (i, k): each as long as its biarc stays within ``tol_mm`` of the
    samples between (doubling search, then one sample at a time)."""
    tan = np.gradient(m, axis=0)
    tan /= np.linalg.norm(tan, axis=1)[:, None]

    def ok(i, k):
        joint, (c1, r1), (c2, r2) = biarc(m, tan, i, k)
        pts = m[i:k + 1]
        return float(np.minimum(_dist(c1, r1, pts, m[i], joint),
                                _dist(c2, r2, pts, joint, m[k])).max()) <= tol_mm

    out, i, n = [], 0, len(m)
    while i < n - 1:
        best, step = i + 1, 16
        k = i + 1
        while k <= n - 1 and ok(i, k):
            best, k = k, k + step
        for kk in range(best + 1, min(best + step, n - 1) + 1):
            if not ok(i, kk):
                break
            best = kk
        out.append((i, best))
        i = best
    return out, tan


def program(parts, feed_mm_min: float, p_mm: float) -> str:
    """G-code of the biarcs of each part ``(samples, pieces, tangents)`` in turn (a part
    starts where the previous ended: a corner of the input, reached by G1)."""
    m0 = parts[0][0]
    out = ["(bench/midband_arcs.py: biarcs through the middle of the chord-sag band)",
           "G21 G90 G17 G94", f"G64 P{p_mm:g}", f"G0 X{m0[0, 0]:.5f} Y{m0[0, 1]:.5f} Z0"]
    first = True

    def move(a, b, c, r):
        nonlocal first
        f = f" F{feed_mm_min:g}" if first else ""
        first = False
        if c is None:
            return f"G1 X{b[0]:.5f} Y{b[1]:.5f}{f}"
        i, j = c - a
        return f"{'G3' if r > 0 else 'G2'} X{b[0]:.5f} Y{b[1]:.5f} I{i:.5f} J{j:.5f}{f}"

    for n, (m, pieces, tan) in enumerate(parts):
        if n:
            out.append(move(m[0], m[0], None, None))
        for i, k in pieces:
            joint, (c1, r1), (c2, r2) = biarc(m, tan, i, k)
            out += [move(m[i], joint, c1, r1), move(joint, m[k], c2, r2)]
    return "\n".join(out + ["M2"]) + "\n"


def corner_parts(q: np.ndarray, corner_deg: float = 30.0) -> list[np.ndarray]:
    """``q`` cut at vertices turning by more than ``corner_deg`` (the heart's cusps)."""
    u = np.diff(q, axis=0)
    u /= np.linalg.norm(u, axis=1)[:, None]
    turn = np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", u[:-1], u[1:]), -1.0, 1.0)))
    cuts = [0, *(np.flatnonzero(turn > corner_deg) + 1).tolist(), len(q) - 1]
    return [q[a:b + 1] for a, b in zip(cuts[:-1], cuts[1:]) if b - a >= 3]


def run_case(name: str, text: str, args, tmp: Path) -> dict:
    from postproc.budget.distance import program_segments
    from tolerance import run_real, tune_input

    segments = program_segments(text, file=name)
    q, feed = input_run(text)
    parts = []
    for part in corner_parts(q):
        m = midband(part, smooth_mm=args.smooth_mm, ramp_mm=args.ramp_mm)
        parts.append((m, *fit_biarcs(m, args.arc_tol_mm)))
    kw = dict(max_vel_mm_s=300.0, max_accel_mm_s2=2000.0)
    arcs = run_real([program(parts, feed, args.p_mm)], tmp, "arcs", kw, segments)[0]
    tuned = tune_input(text, arcs["exec_dev_mm"], tmp, "in", kw, segments, match_mm=0.0005)
    row = {"case": name, "arcs": {**arcs, "biarcs": sum(len(p[1]) for p in parts),
                                   "parts": len(parts), "P_mm": args.p_mm},
           "input_tuned": tuned}
    ref = tuned["match"] or tuned["best_below"]
    if ref is not None:
        row["saving_pct"] = round(100.0 * (ref["time_s"] - arcs["time_s"]) / ref["time_s"], 2)
    return row


def main(argv=None) -> int:
    from tolerance import cases

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cases", default="S-curve", help="comma-separated case-name substrings")
    ap.add_argument("--p-mm", type=float, default=0.001, help="G64 P written before the arcs")
    ap.add_argument("--arc-tol-mm", type=float, default=0.0004)
    ap.add_argument("--smooth-mm", type=float, default=1.5)
    ap.add_argument("--ramp-mm", type=float, default=0.7)
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    keys = args.cases.split(",")
    rows = []
    with tempfile.TemporaryDirectory(prefix="repost-arcs-") as d:
        for name, text in cases(True):
            if not any(k in name for k in keys):
                continue
            row = run_case(name, text, args, Path(d))
            rows.append(row)
            a, ref = row["arcs"], row["input_tuned"]["match"] or row["input_tuned"]["best_below"]
            print(f"{name}: biarcs {a['time_s']:.3f} s @ {a['exec_dev_mm']:.4f} mm ({a['biarcs']} "
                  f"biarcs, G64 P{a['P_mm']:g}); input G64 P{ref['P_mm']:g} {ref['time_s']:.3f} s @ "
                  f"{ref['exec_dev_mm']:.4f} mm -> {row['saving_pct']:+.2f} %", flush=True)
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
