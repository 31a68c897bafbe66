"""The compiled kernels (postproc.jit, numba) and their pure-numpy fallbacks give the
same output, bit for bit: B-spline evaluation, the refit, and a whole regeneration."""

import numpy as np
import pytest

from _regen_helpers import s_curve
from postproc import jit
from postproc.fit import FitSettings, fit_polyline
from postproc.fit.bspline import basis_columns, find_spans

numba_missing = not jit._numba()
needs_numba = pytest.mark.skipif(numba_missing, reason="numba not installed (the fallback is tested)")


def _raster_row(n=60, seed=1):
    rng = np.random.default_rng(seed)
    t = np.linspace(0, 3, n)
    return np.c_[10 * np.cos(t), 10 * np.sin(t), 0.3 * np.sin(5 * t)] + rng.normal(0, 1e-4, (n, 3))


def test_use_turns_compilation_off():
    with jit.use(False):
        assert not jit.enabled()
        assert jit.kernel(lambda x: x).get() is None


def test_env_turns_compilation_off():
    assert not jit.env_enabled({"REPOST_NUMBA": "0"})
    assert not jit.env_enabled({"REPOST_NUMBA": "off"})
    assert jit.env_enabled({})


@needs_numba
def test_basis_and_derivatives_identical():
    sp = s_curve()
    u = np.concatenate([np.linspace(0, 1, 1001), sp.knots[3:-3]])
    spans = find_spans(sp.knots, 3, u)
    with jit.use(False):
        ref = basis_columns(sp.knots, 3, u, spans, (1, 2, 3))
        dref = sp.derivs(u, 2)
    with jit.use(True):
        got = basis_columns(sp.knots, 3, u, spans, (1, 2, 3))
        dgot = sp.derivs(u, 2)
    for j in (1, 2, 3):
        assert np.array_equal(ref[j], got[j])
    for a, b in zip(dref, dgot):
        assert np.array_equal(a, b)


@needs_numba
def test_refit_identical():
    q = _raster_row()
    with jit.use(False):
        a = fit_polyline(q, FitSettings())
    with jit.use(True):
        b = fit_polyline(q, FitSettings())
    assert np.array_equal(a.spline.ctrl, b.spline.ctrl)
    assert np.array_equal(a.spline.knots, b.spline.knots)
    assert np.array_equal(a.params, b.params)
    assert a.max_polyline_dev_mm == b.max_polyline_dev_mm


@needs_numba
def test_regeneration_identical_on_both_paths():
    from postproc.parse import read_text
    from postproc.regen import RegenSettings, process
    from postproc.runs import group_runs
    from postproc.sim import load_profile

    q = _raster_row(80)
    text = "G21 G90 G17\nG0 X10 Y0 Z0\nG1 F6000\n" + "".join(
        f"G1 X{x:.4f} Y{y:.4f} Z{z:.4f}\n" for x, y, z in q[1:]) + "M2\n"
    prof = load_profile("linuxcnc-2.9")
    outs = []
    for on in (False, True):
        with jit.use(on):
            items = list(group_runs(read_text(text).items))
            outs.append([np.asarray(r.points) for r in process(items, RegenSettings(points="corner-aware"),
                                                                prof) if hasattr(r, "points")])
    assert len(outs[0]) == len(outs[1])
    for a, b in zip(*outs):
        assert np.array_equal(a, b)


def test_new_knots_match_the_median_loop():
    from postproc.fit.lsq import _new_knots

    rng = np.random.default_rng(7)
    for _ in range(300):
        u = np.sort(np.concatenate([[0.0, 1.0], rng.random(rng.integers(2, 60))]))
        if rng.random() < 0.3:                        # repeated parameters
            u = np.sort(np.concatenate([u, u[rng.integers(0, len(u), 5)]]))
        inner = np.sort(rng.random(rng.integers(0, 12)))
        knots = np.concatenate([np.zeros(4), inner, np.ones(4)])
        spans = np.unique(rng.integers(3, len(knots) - 4, rng.integers(1, 6)))
        width = 1e-12 if rng.random() < 0.8 else 0.05
        ref = []
        for s in spans:                               # the loop _new_knots replaced
            lo, hi = knots[s], knots[s + 1]
            inside = u[(u > lo) & (u < hi)]
            cand = float(np.median(inside)) if inside.size >= 2 else 0.5 * (lo + hi)
            if not (lo < cand < hi):
                cand = 0.5 * (lo + hi)
            if hi - lo > width:
                ref.append(cand)
        assert np.array_equal(_new_knots(knots, spans, u, width), np.array(ref))


@needs_numba
def test_optimal_chain_identical_on_both_paths():
    """The compiled relaxation of the corner-aware DP (regen.optimal._dp_step_loop) picks
    the same chain as the numpy loop, on several feeds (different slow zones)."""
    from _regen_helpers import s_curve_candidates
    from postproc.regen.optimal import optimal_chain
    from postproc.regen.timing import corner_speed_fn

    for feed in (3000.0, 9000.0, 15000.0):
        _sp, c, _s, prof, _l = s_curve_candidates(feed)
        corner = corner_speed_fn(min(feed, prof.max_feed_mm_min) / 60.0)
        chains = []
        for on in (False, True):
            with jit.use(on):
                chains.append(optimal_chain(c, feed, prof, corner, 1e-4, chunk=37))
        assert chains[0] == chains[1]
        assert len(chains[0]) > 2


@needs_numba
def test_fit_steps_identical_on_both_paths():
    """Normal equations, point projection and vertex distances of the refit: the
    compiled kernels (postproc.fit.lsq) give the numpy values bit for bit."""
    from postproc.fit.lsq import _vertex_dist, chord_params, initial_knots, project_params, solve_lsq
    from postproc.fit import Spline

    for seed in (1, 2, 3):
        q = _raster_row(45, seed)
        u = chord_params(q)
        knots = initial_knots(u, 6)
        got = []
        for on in (False, True):
            with jit.use(on):
                ctrl = solve_lsq(q, u, knots, 3, 45e-6)
                sp = Spline(3, knots, ctrl)
                got.append((ctrl, project_params(sp, q, u), _vertex_dist(sp, q, u), sp(u)))
        for a, b in zip(*got):
            assert np.array_equal(a, b)


def _twice_loop(x, out):
    for i in range(x.shape[0]):
        out[i] = 2.0 * x[i]


def _quad_loop(x, out):
    tmp = np.empty(x.shape[0])
    _twice_loop(x, tmp)
    _twice_loop(tmp, out)


@needs_numba
def test_kernel_calls_other_kernels():
    """A kernel built with ``uses`` calls the compiled form of the kernels it names."""
    k4 = jit.kernel(_quad_loop, uses=(jit.kernel(_twice_loop),))
    out = np.empty(3)
    k4.get()(np.array([1.0, 2.0, 3.0]), out)
    assert out.tolist() == [4.0, 8.0, 12.0]


@needs_numba
def test_hausdorff_bound_identical_on_both_paths():
    """The certified deviation bound of the guarantee check (regen.guarantees: vertex
    distances, the per-level end-point and chain bounds) is the same number compiled."""
    from postproc.regen.guarantees import hausdorff

    rng = np.random.default_rng(11)
    for n_in, n_out in ((60, 20), (15, 40), (200, 7)):
        t_in = np.sort(np.concatenate([[0, 1], rng.random(n_in - 2)]))
        t_out = np.sort(np.concatenate([[0, 1], rng.random(n_out - 2)]))
        curve = lambda t: np.c_[10 * np.cos(3 * t), 10 * np.sin(3 * t), np.sin(9 * t)]
        inp = curve(t_in) + rng.normal(0, 2e-3, (n_in, 3))
        out = curve(t_out)
        got = []
        for on in (False, True):
            with jit.use(on):
                got.append(hausdorff(out, t_out, inp, t_in))
        assert got[0] == got[1] and got[0] > 0


@pytest.mark.parametrize("on", [False, True])
def test_leaves_polyline_is_a_lower_bound_of_the_deviation(on):
    """leaves_polyline (the early refusal of a refit, postproc.fit) says True only where the
    certified deviation bound is above the limit too, and catches a curve that bulges out."""
    from postproc.fit import leaves_polyline, polyline_deviation
    from postproc.fit.lsq import fit_points

    if on and numba_missing:
        pytest.skip("numba not installed")
    rng = np.random.default_rng(5)
    said = 0
    with jit.use(on):
        for _ in range(60):
            n = int(rng.integers(6, 30))
            q = np.cumsum(rng.normal(0, 1, (n, 3)) * [1.0, 1.0, 0.2], axis=0)   # rough rows
            try:
                sp, u, _e, _i, dist = fit_points(q, tol_mm=0.001)
            except ValueError:
                continue
            dev = polyline_deviation(sp, q, u, vertex_err=dist, tol_mm=0.011)
            for lim in (0.011, 0.05, 0.2):
                if leaves_polyline(sp, q, u, lim):
                    said += 1
                    assert dev > lim
        assert said > 0
        # a zigzag of two long moves and a short one: the cubic through it overshoots
        q = np.array([[0, 0, 0], [10, 0, 0], [10.2, 1, 0], [0.2, 1, 0]], float)
        sp, u, _e, _i, dist = fit_points(q, tol_mm=0.001)
        assert leaves_polyline(sp, q, u, 0.011)


@needs_numba
@pytest.mark.parametrize("jerk", ["scalar", "array", "inf"])
def test_phase_jerk_extra_identical_on_both_paths(jerk):
    """The jerk cost of the acceleration phases (postproc.sim.scurve.phase_jerk_extra_s)
    compiled: the same numbers, on token streams with runs across segments and cruises."""
    from postproc.sim.scurve import phase_jerk_extra_s

    rng = np.random.default_rng(3)
    n = 400
    vp = rng.uniform(0, 200, n) * (rng.random(n) > 0.05)
    dv_a = np.where(rng.random(n) < 0.6, rng.uniform(0, 50, n), 0.0)
    dv_d = np.where(rng.random(n) < 0.6, rng.uniform(0, 50, n), 0.0)
    tc = np.where(rng.random(n) < 0.4, rng.uniform(0, 0.1, n), 0.0)
    accel = rng.uniform(500, 3000, n)
    j = {"scalar": 5e4, "array": rng.uniform(1e4, 1e5, n), "inf": np.inf}[jerk]
    got = []
    for on in (False, True):
        with jit.use(on):
            got.append(phase_jerk_extra_s(vp, dv_a, dv_d, tc, accel, j))
    assert np.array_equal(got[0], got[1]) and (jerk == "inf" or got[0].sum() > 0)


def test_a_pass_through_post_does_not_import_numba(tmp_path):
    """The motion model's compiled phase cost is used only once a regeneration imported
    numba: a --points original post (budget bound and prediction included) never pays
    for the import (it tripled the bear's 0.26 s post)."""
    import subprocess
    import sys

    src = tmp_path / "in.nc"
    src.write_text("G21 G90 G17\nG0 X0 Y0 Z1\nG1 Z0 F1000\n" +
                   "".join(f"G1 X{i} Y{(i % 2) * 0.5}\n" for i in range(1, 40)) + "M30\n")
    code = ("import sys; from postproc.cli import main; "
            f"rc = main([{str(src)!r}, '--dialect', 'fanuc', '--points', 'original', "
            f"'-o', {str(tmp_path / 'out.nc')!r}, '--force']); "
            "print('NUMBA' if 'numba' in sys.modules else 'CLEAN', rc)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.stdout.split()[-2:] == ["CLEAN", "0"], out.stdout + out.stderr
