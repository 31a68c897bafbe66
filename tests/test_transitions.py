"""Corner-transition formulas: hand-computed values, vectorisation, monotonicity.  Each model
is a ``repost.corner_models.v1`` plugin chosen by the profile's ``transition`` key."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from postproc.sim import transitions as tr
from postproc.sim.profile import MachineProfile

P = MachineProfile(interpolation_period_s=0.002, corner_accel_mm_s2=1000.0, max_accel_mm_s2=1000.0,
                   corner_tolerance_mm=0.01, max_feed_mm_min=6000.0, blend_fraction=0.5)
LCNC = MachineProfile(planner="linuxcnc", interpolation_period_s=0.001, max_accel_mm_s2=1000.0,
                      corner_accel_mm_s2=1000.0, corner_tolerance_mm=0.01, max_feed_mm_min=6000.0,
                      arc_normal_accel_fraction=math.sqrt(0.75), kink_ratio=0.1, blend_fraction=0.5)
RIGHT = math.pi / 2


def _model(name: str):
    """The corner speed of model ``name``: the profile's ``transition`` chooses it."""
    def speed(l1, l2, alpha, prof, feed_mm_s=None):
        return tr.corner_speed_mm_s(l1, l2, alpha, replace(prof, transition=name), feed_mm_s)
    return speed


def test_direct_hand_value():
    # v = A T / (2 sin(45 deg)) = 1000 * 0.002 / 1.41421
    assert _model("direct")(10.0, 10.0, RIGHT, P) == pytest.approx(1.414214, rel=1e-6)


def test_line_hand_value():
    # d = 0.01 / cos45 = 0.014142, chord = 0.02 -> chord / T = 10; A T / (2 sin 22.5) = 2.613126
    assert _model("line")(10.0, 10.0, RIGHT, P) == pytest.approx(2.613126, rel=1e-6)
    # short neighbours: d = l/2 = 0.001 -> chord = 2 * 0.001 * cos45 = 0.0014142 -> v = 0.70711
    assert _model("line")(0.002, 0.002, RIGHT, P) == pytest.approx(0.0014142 / 0.002, rel=1e-4)


def test_arc_hand_value():
    # R = eps cos45 / (1 - cos45) = 0.0241421; sqrt(A R) = 4.913466
    assert _model("arc")(10.0, 10.0, RIGHT, P) == pytest.approx(4.913466, rel=1e-6)
    # length-limited: R = 0.5 * 0.02 / tan45 = 0.01 -> sqrt(1000 * 0.01) = 3.1623,
    # chord-height limit 2 sqrt(2 R eps - eps^2) / T = 10, two points: R alpha / 2T = 3.927
    assert _model("arc")(0.02, 5.0, RIGHT, P) == pytest.approx(math.sqrt(10.0), rel=1e-6)


def _bezier_kappa_max(alpha: float, d: float) -> float:
    """Independent check: dense sampling of B(t) with control points P-d u1, P, P, P+d u2."""
    u1 = np.array([1.0, 0.0])
    u2 = np.array([math.cos(alpha), math.sin(alpha)])
    b = np.array([-d * u1, [0, 0], [0, 0], d * u2])
    t = np.linspace(0, 1, 20001)[:, None]
    pts = ((1 - t) ** 3) * b[0] + 3 * (1 - t) ** 2 * t * b[1] + 3 * (1 - t) * t ** 2 * b[2] + t ** 3 * b[3]
    d1 = np.gradient(pts, t[:, 0], axis=0)
    d2 = np.gradient(d1, t[:, 0], axis=0)
    k = np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / np.linalg.norm(d1, axis=1) ** 3
    dev = np.min(np.linalg.norm(pts, axis=1))
    return float(k[5:-5].max()), float(dev)


def test_spline_hand_value():
    d = 4 * 0.01 / math.sin(RIGHT / 2)            # deviation d sin(alpha/2) / 4 = eps
    kmax, dev = _bezier_kappa_max(RIGHT, d)
    assert dev == pytest.approx(0.01, rel=1e-3)
    expect = math.sqrt(1000.0 / kmax)
    assert _model("spline")(10.0, 10.0, RIGHT, P) == pytest.approx(expect, rel=2e-3)


def test_linuxcnc_hand_values():
    # tol 0.01, theta 45 deg: d = cos45 * 0.01 / (1 - sin45) = 0.0241421 = R;
    # v = sqrt(0.866 * 1000 * R) = 4.572490
    assert _model("linuxcnc")(10.0, 10.0, RIGHT, LCNC) == pytest.approx(4.572490, rel=1e-5)
    # nearly tangent: 2 sin(a/2) F / (T A) = 0.05 < kink ratio 0.1 -> full feed
    assert _model("linuxcnc")(1.0, 1.0, 0.0005, LCNC) == pytest.approx(100.0)
    # reversal beyond 178 deg stops
    assert _model("linuxcnc")(10.0, 10.0, math.radians(179.0), LCNC) == 0.0
    # tolerance limited to a quarter of a short neighbour: l = 0.02 -> T_b = 0.005,
    # then d = min(l/2, cos45 * 0.005 / (1 - sin45)) = min(0.01, 0.01207) = 0.01
    assert _model("linuxcnc")(0.02, 10.0, RIGHT, LCNC) == pytest.approx(math.sqrt(math.sqrt(0.75) * 1000 * 0.01),
                                                                 rel=1e-5)


MODELS = [("direct", P), ("line", P), ("arc", P), ("spline", P), ("linuxcnc", LCNC)]


@pytest.mark.parametrize("name,prof", MODELS)
def test_free_joint_and_cap(name, prof):
    f = _model(name)
    assert f(1.0, 1.0, 0.0, prof) == pytest.approx(prof.max_feed_mm_s)
    assert f(1.0, 1.0, 0.3, prof, feed_mm_s=5.0) <= 5.0


@pytest.mark.parametrize("name,prof", MODELS)
def test_monotone_in_angle_and_length(name, prof):
    f = _model(name)
    a = np.linspace(0.0, math.radians(177.0), 2000)
    for l in (0.01, 0.1, 1.0, 10.0):
        v = f(np.full_like(a, l), np.full_like(a, l), a, prof)
        assert v.shape == a.shape
        assert np.all(np.diff(v) <= 1e-9 * np.maximum(v[:-1], 1.0)), f"{name} rises with angle at l={l}"
    lens = np.geomspace(1e-3, 100.0, 500)
    for ang in (0.01, 0.3, 1.0, 2.5):
        v1 = f(lens, np.full_like(lens, 5.0), ang, prof)
        v2 = f(np.full_like(lens, 5.0), lens, ang, prof)
        assert np.all(np.diff(v1) >= -1e-9) and np.all(np.diff(v2) >= -1e-9), f"{name} slows with length"


def test_dispatch_and_vectorised_large():
    n = 200_000
    rng = np.random.default_rng(1)
    l1, l2, a = rng.uniform(0.01, 5, n), rng.uniform(0.01, 5, n), rng.uniform(0, 3, n)
    for t in ("direct", "line", "arc", "spline"):
        prof = replace(P, transition=t)
        v = tr.corner_speed_mm_s(l1, l2, a, prof)
        assert v.shape == (n,)
        # vectorised = one corner at a time
        np.testing.assert_allclose(v[:50], [tr.corner_speed_mm_s(*x, prof)
                                            for x in zip(l1[:50], l2[:50], a[:50])], rtol=1e-12)
    # the LinuxCNC planner uses the linuxcnc model whatever the transition key says
    np.testing.assert_array_equal(tr.corner_speed_mm_s(l1, l2, a, LCNC),
                                  tr.corner_speed_mm_s(l1, l2, a, replace(LCNC, transition="direct")))
    assert not np.array_equal(tr.corner_speed_mm_s(l1, l2, a, replace(LCNC, planner="generic", transition="direct")),
                              tr.corner_speed_mm_s(l1, l2, a, LCNC))


def test_blend_distance_within_half_segment():
    a = np.linspace(0.01, 3.0, 50)
    for t in ("direct", "line", "arc", "spline"):
        d = tr.blend_distance_mm(0.2, 0.1, a, replace(P, transition=t))
        assert np.all(d <= 0.05 + 1e-12)
        assert (t == "direct") == bool(np.all(d == 0))
