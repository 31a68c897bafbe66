"""The lower bound LB of ``bench/quality.py``: each refit piece replaced by the
time-optimal traversal of its curve, taken as the program runs the piece."""

from __future__ import annotations

import importlib.util
import math
import sys

import numpy as np
import pytest

from conftest import REPO
from postproc.parse import read_text
from postproc.regen import RegenSettings, RegenStats, process
from postproc.regen.timing import curve_lower_bound_s
from postproc.runs import group_runs
from postproc.sim import load_profile, simulate, simulate_polyline

_spec = importlib.util.spec_from_file_location("bench_quality", REPO / "bench" / "quality.py")
quality = importlib.util.module_from_spec(_spec)
sys.modules["bench_quality"] = quality
_spec.loader.exec_module(quality)

FEED = 15000.0


def _wave(x0: float) -> list[tuple[float, float]]:
    """A smooth wave sampled every 0.5 mm (chord error ~ 0.01 mm at its crests)."""
    xs = np.arange(0.0, 40.0001, 0.5)
    return [(x0 + x, 1.5 * math.sin(x / 4.0) * math.sin(math.pi * x / 40.0)) for x in xs]


def _program(lead_mm: float) -> str:
    """The wave alone after a rapid (``lead_mm`` 0), or between two straight moves of
    ``lead_mm`` along its end tangents (the wave then runs at speed)."""
    pts = _wave(lead_mm)
    lines = ["G21 G90 G17", "G0 X0 Y0 Z0"]
    if lead_mm == 0:
        lines.append(f"G1 X{pts[1][0]:.4f} Y{pts[1][1]:.4f} F{FEED:.0f}")
        pts = pts[2:]
    else:
        lines.append(f"G1 X{lead_mm:.4f} Y0 F{FEED:.0f}")
        pts = pts[1:]
    lines += [f"X{x:.4f} Y{y:.4f}" for x, y in pts]
    if lead_mm:
        lines.append(f"X{pts[-1][0] + lead_mm:.4f} Y0")
    lines += ["G0 Z10", "M30"]
    return "\n".join(lines) + "\n"


def _lb(text: str, profile):
    items = list(group_runs(read_text(text, file="wave.nc").items))
    st = RegenStats(log=[])
    out = list(process(items, RegenSettings(points="corner-aware"), profile, st))
    t_in = simulate(items, profile).total_time_s
    return items, st.log, t_in, quality.lower_bound_saving_s(items, st.log, profile), out


@pytest.mark.parametrize("name", ["fanuc-aicc", "linuxcnc-2.9"])
def test_a_piece_between_stops_is_bounded_rest_to_rest(name):
    prof = load_profile(name)
    items, log, t_in, saved, out = _lb(_program(0.0), prof)
    assert len(log) == 1
    _src, sp, _o, feed, _lines = log[0]
    t_opt = curve_lower_bound_s(sp, feed, prof)              # from rest to rest
    sim = simulate(items, prof)
    t_piece = float(sim.seg_time_s[sim.path.kind != 2].sum())  # every feed move is the piece
    assert saved == pytest.approx(t_piece - min(t_piece, t_opt), abs=1e-9)
    lb = t_in - saved
    assert 0 < saved and lb <= simulate(out, prof).total_time_s + 1e-9


@pytest.mark.parametrize("name", ["fanuc-aicc", "linuxcnc-2.9"])
def test_a_piece_run_at_speed_saves_no_start_up(name):
    """Between two straight moves the wave is entered near the feed: the bound must
    not credit it with the start-up and the stop that rest-to-rest timing has."""
    prof = load_profile(name)
    items, log, t_in, saved, out = _lb(_program(30.0), prof)
    assert len(log) == 1
    _src, sp, _o, feed, lines = log[0]
    sim = simulate(items, prof)
    own = np.isin(sim.path.line, lines)
    t_piece = float(sim.seg_time_s[own].sum())
    # entered faster than from rest (the joints turn by a few degrees) ...
    from_rest = t_piece - min(t_piece, curve_lower_bound_s(sp, feed, prof))
    assert from_rest < saved
    # ... and less than rest-to-rest timing of both (the old bound) claimed
    old = simulate_polyline(_src, feed, prof).total_time_s - curve_lower_bound_s(sp, feed, prof)
    assert saved < old
    # a bound: the output's own moves, as the program runs them, take no less than the
    # curve's traversal; and under feed and acceleration limits alone (the trapezoid
    # profile; an S-curve also pays jerk phases the bound leaves out) the whole output
    so = simulate(out, prof)
    t_out_piece = float(so.seg_time_s[np.isin(so.path.line, lines)].sum())
    assert t_piece - saved <= t_out_piece + 1e-9 or prof.velocity_profile == "scurve"
    v0 = quality._joint_speed(sp, sim.path.t_out[np.flatnonzero(own)[0] - 1], True, feed / 60.0, prof, 0.01)
    assert curve_lower_bound_s(sp, feed, prof, v_start=v0, v_end=feed / 60.0) <= t_out_piece
    if prof.velocity_profile != "scurve":
        assert t_in - saved <= so.total_time_s + 1e-9


def test_joint_speed_takes_the_flattest_feasible_first_segment():
    """An arc of radius 5 mm leaving the joint along +x and bending to +y: a chord
    with chord error <= E turns by up to ~sqrt(2 E / R) = 3.6 deg towards the bend,
    so a neighbour 10 deg off on that side meets some output at a smaller angle than
    the tangent's, and one 10 deg off on the other side at a larger one."""
    from postproc.fit import fit_polyline
    from postproc.sim.transitions import corner_speed_mm_s

    prof = load_profile("fanuc-aicc")
    F = 250.0
    th = np.linspace(0.0, math.pi / 2, 181)
    sp = fit_polyline(np.c_[5 * np.sin(th), 5 - 5 * np.cos(th), 0 * th]).spline

    def corner(deg):
        return float(np.ravel(corner_speed_mm_s(np.array([1e3]), np.array([1e3]),
                                                np.array([math.radians(deg)]), prof, feed_mm_s=F))[0])

    def nb(deg):            # direction of the move before the joint
        return np.array([math.cos(math.radians(deg)), math.sin(math.radians(deg)), 0.0])

    v_bend = quality._joint_speed(sp, nb(10.0), True, F, prof, 0.01)
    v_away = quality._joint_speed(sp, nb(-10.0), True, F, prof, 0.01)
    assert corner(6.38) <= v_bend <= corner(5.8) < F      # never below the exact 6.38 deg
    assert v_away == pytest.approx(corner(10.0), rel=1e-3)  # the tangent: 10 deg
    # at the end the same arc leaves along +y: a neighbour continuing along +y is tangent
    v_end = quality._joint_speed(sp, nb(90.0), False, F, prof, 0.01)
    assert v_end == F
