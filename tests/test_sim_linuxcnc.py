"""The linuxcnc-2.9 profile: tp.c rules and the calibration against the real planner."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from postproc.sim import simulate_polyline
from postproc.sim.profiles import load_profile

REPO = Path(__file__).resolve().parents[1]
RESULTS = sorted((REPO / "bench" / "results").glob("linuxcnc_*.json"))
LC = load_profile("linuxcnc-2.9")


def _entries(path):
    """Result rows of a bench/linuxcnc.py JSON (a list, or a dict holding one)."""
    data = json.loads(path.read_text())
    if isinstance(data, dict):
        data = data.get("results") or data.get("programs") or []
    return [r for r in data if isinstance(r, dict) and r.get("time_s") and r.get("program")]


def test_single_line_half_acceleration():
    # a lone move ends parabolic (program end): a/2 = 1000 mm/s^2 -> L/V + V/(a/2)
    r = simulate_polyline(np.array([[0, 0, 0], [100.0, 0, 0]]), 15000.0, LC)
    assert r.total_time_s == pytest.approx(100 / 250 + 250 / 1000, rel=1e-9)


def test_directional_line_acceleration():
    # a 45 deg line: no axis above A -> a = A / max|u_i| = 2000 sqrt 2, halved at the end
    d = 50 / math.sqrt(2)
    r = simulate_polyline(np.array([[0, 0, 0], [d, d, 0]]), 15000.0, LC)
    a = 2000 * math.sqrt(2) / 2
    assert r.total_time_s == pytest.approx(50 / 250 + 250 / a, rel=1e-9)


def test_blended_corner_faster_than_stop_and_kink_tangent():
    sq = np.array([[0, 0, 0], [50, 0, 0], [50, 50, 0]], float)
    r = simulate_polyline(sq, 15000.0, LC)
    v = r.plan.v_junction[1]
    # G64 P0.005 at 90 deg: R = 0.0120711 mm, v = sqrt(0.866 * 2000 * R)
    assert v == pytest.approx(math.sqrt(math.sqrt(0.75) * 2000 * 0.005 * math.cos(math.pi / 4)
                                        / (1 - math.sin(math.pi / 4))), rel=1e-6)
    line = simulate_polyline(np.c_[np.linspace(0, 100, 101), np.zeros(101), np.zeros(101)], 15000.0, LC)
    assert line.total_time_s == pytest.approx(0.65, rel=1e-6)     # collinear: like one move


@pytest.mark.skipif(not RESULTS, reason="no bench/results/linuxcnc_*.json (bench/linuxcnc.py)")
@pytest.mark.parametrize("results", RESULTS, ids=lambda p: p.name)
def test_calibrated_against_real_planner(results):
    from dataclasses import replace

    from postproc.parse import read_program
    from postproc.sim import simulate
    from postproc.sim.path import RAPID

    rows = []
    for r in _entries(results):
        prog = REPO / r["program"]
        if not prog.exists():
            continue
        p = replace(LC, corner_tolerance_mm=r.get("blend_tol_mm") or LC.corner_tolerance_mm,
                    max_accel_mm_s2=r.get("max_accel_mm_s2", LC.max_accel_mm_s2),
                    corner_accel_mm_s2=r.get("max_accel_mm_s2", LC.corner_accel_mm_s2))
        sim = simulate(read_program(prog).items, p)
        feed = np.flatnonzero(sim.path.kind != RAPID)            # timed from the first feed move
        lead_in = float(sim.seg_start_s[feed[0]]) if feed.size else 0.0
        rows.append((prog.stem, r["time_s"], sim.total_time_s - lead_in))
    assert rows
    worst = max(rows, key=lambda x: abs(x[2] / x[1] - 1))
    assert abs(worst[2] / worst[1] - 1) <= 0.03, worst
    for a in rows:
        for b in rows:
            if a[1] < b[1]:
                assert a[2] < b[2], (a, b)


def test_no_blend_at_a_stop_between_two_lines():
    # tp.c blends only into a move that ends in a blend: at a stop (here a coolant word)
    # the corner takes no line length, so both lines keep full acceleration
    from postproc.parse import read_text
    from postproc.sim import simulate

    text = "G21 G90 G64 P0.005\nG0 X0 Y0 Z0\nG1 X20 F6000\nM8\nG1 X40 Y5\nM30\n"
    sim = simulate(read_text(text, file="stop.ngc").items, LC)
    feed = np.flatnonzero(sim.path.kind != 2)
    j = feed[1]                                  # junction before the second line
    assert sim.path.stop_before[j]
    assert sim.plan.blend_mm[j] == 0.0 and sim.plan.v_junction[j] == 0.0
    # the second line accelerates at full rate from the stop (no blend share taken off)
    assert sim.plan.accel[j] == pytest.approx(2000 / max(abs(sim.path.t_in[j][:2])) * 0.5, rel=1e-9)
