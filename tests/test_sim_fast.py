"""The cheap judging paths of the motion model equal the general ones.

* ``scurve.rest_to_rest_time`` (closed form) equals the bisection it replaced
  (``rest_to_rest_time_bisect``) within 1e-11 relative over a grid of lengths
  (1e-5 .. 1e4 mm) and limits, including the degenerate cases (zero length, zero
  speed cap, trapezoid); the scalar form equals the vectorised one within 1e-12;
  below the bisection's resolution (``vmax 2^-60``: the bisection, not the closed form,
  is off there) the closed form solves its defining equation within 1e-12.
* ``polyline_time_s`` (lean polyline path) equals ``simulate_polyline(...).total_time_s``
  within 1e-12 relative on random polylines for every shipped profile and variants.
"""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np
import pytest

from postproc.sim import load_profile, polyline_time_s, scurve, simulate_polyline
from postproc.sim.profiles import builtin_names

REL = 1e-12

LENGTHS = np.concatenate([[0.0], np.geomspace(1e-5, 1e4, 120)])
VMAX = [0.0, 1.0, 50.0, 250.0, 400.0, 1e4]
ACCEL = [10.0, 500.0, 2500.0, 1e5]
JERK = [100.0, 5e4, 1e6, 1e9, np.inf]


@pytest.mark.parametrize("j", JERK)
def test_closed_form_equals_bisection(j):
    for vmax, a in itertools.product(VMAX, ACCEL):
        fast = scurve.rest_to_rest_time(LENGTHS, vmax, a, j)
        ref = scurve.rest_to_rest_time_bisect(LENGTHS, vmax, a, j)
        assert fast == pytest.approx(ref, rel=1e-11, abs=1e-15), (vmax, a, j)
        one = [scurve.rest_to_rest_time_1(float(L), vmax, a, float(j)) for L in LENGTHS[::7]]
        assert one == pytest.approx(fast[::7], rel=REL, abs=1e-15)


def test_closed_form_phase_cases():
    """The 7-phase cases: a and v_max reached; a reached, v_max not; neither (triangular)."""
    a, j, v = 2000.0, 40000.0, 100.0                    # Tj = 0.05 s, a^2/j = 100 mm/s
    assert float(scurve.rest_to_rest_time(100.0, v, a, j)) == pytest.approx(100 / v + v / a + a / j)
    L = 2 * a ** 3 / j ** 2                              # boundary: peak accel just reaches a
    vp = (L * L * j / 4) ** (1 / 3)
    assert vp == pytest.approx(a * a / j)
    assert float(scurve.rest_to_rest_time(L, 1e9, a, j)) == pytest.approx(2 * 2 * np.sqrt(vp / j))
    L = 3.0                                              # triangular: T = 4 sqrt(vp / j)
    vp = (L * L * j / 4) ** (1 / 3)
    assert float(scurve.rest_to_rest_time(L, 1e9, a, j)) == pytest.approx(4 * np.sqrt(vp / j), rel=1e-13)
    L = 20.0                                             # a reached, v_max not: vp^2/a + vp a/j = L
    t = float(scurve.rest_to_rest_time(L, 1e9, a, j))
    vp = (-a / j + np.sqrt((a / j) ** 2 + 4 * L / a)) * a / 2
    assert t == pytest.approx(2 * (vp / a + a / j), rel=1e-13)
    assert float(scurve.rest_to_rest_time(0.0, v, a, j)) == 0.0
    assert float(scurve.rest_to_rest_time(5.0, 0.0, a, j)) == 0.0
    assert float(scurve.rest_to_rest_time(5.0, 1e9, a, np.inf)) == pytest.approx(2 * np.sqrt(5.0 / a))


def test_closed_form_tiny_lengths_solve_the_equation():
    """Below the bisection's resolution (vmax 2^-60) the closed form is the exact root."""
    L = np.geomspace(1e-12, 1e-6, 13)
    for a, j in itertools.product(ACCEL, JERK[:-1]):
        vp = scurve._r2r_peak(L, a, j)
        assert 2 * scurve.change_dist(0.0, vp, a, j) == pytest.approx(L, rel=1e-12)


def _polylines(rng):
    out = []
    for n in (1, 2, 3, 6, 25, 120):
        turn = np.radians(rng.uniform(0.2, 60, n)) * rng.choice([-1, 1], n)
        head = np.cumsum(turn)
        step = rng.uniform(0.01, 5.0, n) * rng.choice([0.1, 1.0, 10.0])
        p = np.zeros((n + 1, 3))
        p[1:, 0] = np.cumsum(step * np.cos(head))
        p[1:, 1] = np.cumsum(step * np.sin(head))
        p[1:, 2] = np.cumsum(rng.normal(0, 0.05, n))
        out.append(p)
        if n > 3:
            q = p.copy()
            q[2] = q[1]                                  # a zero-length move
            out.append(q)
            line = np.zeros((n + 1, 3))                  # collinear (naive-CAM merge)
            line[:, 0] = np.cumsum(rng.uniform(0.0, 1.0, n + 1))
            out.append(line)
            r = p.copy()
            r[n // 2:] = r[n // 2:][::-1]                # a reversal
            out.append(r)
    return out


def _variants(p):
    return [p, replace(p, velocity_profile="trapezoid"),
            replace(p, axis_max_accel_mm_s2=(800.0, 1200.0, 500.0)),
            replace(p, lookahead_blocks=3, lookahead_counts_blends=True),
            replace(p, stop_overhead_s=0.01, min_block_time_s=0.0, blend_overhead_s=0.003)]


@pytest.mark.parametrize("name", builtin_names())
def test_lean_polyline_time_equals_simulate(name):
    rng = np.random.default_rng(5)
    polys = _polylines(rng)
    for prof in _variants(load_profile(name)):
        for pts in polys:
            for feed in (300.0, 6000.0, 60000.0):
                want = simulate_polyline(pts, feed, prof).total_time_s
                assert polyline_time_s(pts, feed, prof) == pytest.approx(want, rel=REL), \
                    (prof.name, len(pts), feed)


def test_lean_polyline_degenerate():
    prof = load_profile("fanuc-aicc")
    assert polyline_time_s(np.zeros((1, 3)), 6000.0, prof) == 0.0
    assert polyline_time_s(np.zeros((4, 3)), 6000.0, prof) == 0.0
    pts2d = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 5.0]])
    assert polyline_time_s(pts2d, 6000.0, prof) == pytest.approx(
        simulate_polyline(pts2d, 6000.0, prof).total_time_s, rel=REL)


def test_judging_uses_the_lean_path():
    from postproc.regen import predicted_time_s, straight_bound_s
    rng = np.random.default_rng(2)
    for name in builtin_names():
        prof = load_profile(name)
        for pts in _polylines(rng)[:8]:
            t = simulate_polyline(pts, 6000.0, prof).total_time_s
            assert predicted_time_s(pts, 6000.0, prof) == pytest.approx(t, rel=REL)
            d = pts[-1] - pts[0]
            length = np.linalg.norm(np.diff(pts, axis=0), axis=1).sum()
            if prof.planner == "generic" and not prof.axis_max_accel_mm_s2 and length > 0:
                line = np.vstack([pts[:1], pts[:1] + length * d / np.linalg.norm(d)])
                assert straight_bound_s(pts, 6000.0, prof) == pytest.approx(
                    simulate_polyline(line, 6000.0, prof).total_time_s, rel=REL)


@pytest.mark.parametrize("name", builtin_names())
def test_lean_piece_time_equals_simulate_path(name):
    """The judged piece between its neighbouring moves (regen.timing.piece_time_s) takes
    the lean path; it equals the general model run of the same moves."""
    from postproc.regen.timing import _line_path, piece_time_s, with_context
    from postproc.sim import simulate_path

    prof = load_profile(name)
    rng = np.random.default_rng(11)
    polys = _polylines(rng)
    for k, pts in enumerate(p for p in polys if len(p) > 8):
        before, poly, after = pts[:4], pts[3:-3], pts[-4:]
        for b, a in ((before, after), (None, after), (before, None)):
            q = with_context(poly, b, a)
            lead = 3 if b is not None else 0
            owner = np.zeros(len(q) - 1, np.int64)
            owner[lead:lead + len(poly) - 1] = 1
            owner[lead + len(poly) - 1:] = 2
            stop = np.zeros(len(q) - 1, bool)
            stop[0] = True
            sim = simulate_path(_line_path(q[:-1], q[1:], owner, stop, 6000.0), prof)
            want = float(sim.seg_time_s[sim.path.line == 1].sum())
            assert piece_time_s(poly, 6000.0, prof, b, a) == pytest.approx(want, rel=REL, abs=1e-15)
