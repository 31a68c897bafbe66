"""Refit of runs (postproc.fit.fit_run): tolerance, exact ends, no wiggles, export."""

import json

import numpy as np
import pytest

from _regen_helpers import dense_distance_to_curve, s_curve
from postproc.errors import ReposError
from postproc.fit import FitSettings, dump_curve, fit_polyline, fit_run, polyline_deviation
from postproc.model import Modal, Run


def _run(poly, feed=5000.0):
    return Run(start=poly[0], points=poly[1:], lines=np.arange(2, len(poly) + 1),
               modal=Modal(feed_mm_min=feed, motion="G1"))


def test_fit_within_tolerance_exact_ends_and_no_wiggles():
    sp = s_curve()
    rng = np.random.default_rng(7)
    # ~0.7 mm spacing, jittered: the input chords' own error stays below E
    u = np.linspace(0, 1, 601)
    u[1:-1] += rng.uniform(-0.3, 0.3, 599) / 600
    poly = sp(u)
    poly[1:-1, :2] += rng.normal(0, 2e-4, (len(poly) - 2, 2))     # CAM rounding noise
    res = fit_run(_run(poly), FitSettings(fit_tolerance_mm=0.001, chord_tolerance_mm=0.011))
    fitted = res.spline
    a, b = fitted.domain
    assert np.array_equal(fitted(np.array([a]))[0], poly[0])
    assert np.abs(fitted(np.array([b]))[0] - poly[-1]).max() < 1e-12
    d = dense_distance_to_curve(fitted, poly)
    assert d.max() <= 0.001 + 1e-6
    assert res.max_error_mm <= 0.001
    # no wiggles: the curve stays within the chord tolerance of the input polyline
    assert polyline_deviation(fitted, poly, res.params, per_segment=32) <= 0.011
    # and it is close to the true curve it was sampled from
    assert dense_distance_to_curve(sp, fitted(np.linspace(a, b, 2001))).max() < 0.002
    assert type(res.curve).__name__ == "Curve" and res.curve.degree == 3
    assert len(res.params) == len(poly) and np.all(np.diff(res.params) >= 0)


def test_sharp_corner_cannot_be_refit():
    t = np.linspace(0, 10, 21)
    poly = np.vstack([np.c_[t, 0 * t, 0 * t], np.c_[10 + 0 * t[1:], t[1:], 0 * t[1:]]])
    with pytest.raises(ReposError) as e:
        fit_run(_run(poly), FitSettings(chord_tolerance_mm=0.011))
    assert e.value.code == 301
    assert e.value.line == 2


def test_straight_polyline_gives_a_line():
    poly = np.c_[np.linspace(0, 50, 26), np.zeros(26), np.linspace(0, -5, 26)]
    res = fit_polyline(poly)
    u = np.linspace(*res.spline.domain, 101)
    pts = res.spline(u)
    assert np.abs(pts[:, 1]).max() < 1e-9
    assert np.abs(pts[:, 2] + pts[:, 0] / 10).max() < 1e-6


def test_dump_curve_round_trips_through_geomdl(tmp_path):
    from geomdl import exchange

    sp = s_curve()
    path = dump_curve(sp, tmp_path, "s")
    crv = exchange.import_json(str(path))[0]
    u = np.linspace(0, 1, 51)
    assert np.abs(np.array(crv.evaluate_list(list(u))) - sp(u)).max() < 1e-9
    assert json.loads(path.read_text())["shape"]["type"] == "curve"


def test_polyline_deviation_is_a_certified_upper_bound():
    # the bound (vertex errors + du^2/8 max|C''|, subdivided where loose) is never below
    # the curve's densely sampled distance to the polyline, and not far above the larger
    # of that and the fit's own vertex-error bound
    from postproc.fit import _sampled_deviation

    sp = s_curve()
    rng = np.random.default_rng(11)
    for spacing, noise in ((601, 2e-4), (121, 1e-3), (2001, 0.0)):
        u = np.linspace(0, 1, spacing)
        poly = sp(u)
        poly[1:-1, :2] += rng.normal(0, noise, (spacing - 2, 2)) if noise else 0.0
        res = fit_polyline(poly, FitSettings(fit_tolerance_mm=0.001, chord_tolerance_mm=0.5))
        bound = polyline_deviation(res.spline, poly, res.params)
        dense = _sampled_deviation(res.spline, poly, res.params, 64)
        assert bound >= dense - 1e-12
        assert bound <= max(1.25 * res.max_error_mm, 1.02 * dense) + 1e-6


#: a relief-raster stretch as CAM wrote it (camotics_example_bear_3d_raster.nc lines
#: 17-29 at Y1.001): 0.3-0.8 mm moves turning by up to 12 degrees
BEAR_ROW = np.array([(23.36, -17.368), (23.68, -17.336), (24.16, -17.24), (24.64, -17.096),
                     (24.96, -16.984), (25.44, -16.92), (26.24, -16.92), (26.56, -16.952),
                     (26.88, -17.032), (27.2, -17.144), (27.68, -17.288), (28.0, -17.336),
                     (28.48, -17.368)])


def test_coarse_raster_row_is_refit_with_more_spans_than_points():
    """Knot insertion may go past one span per point (the second-difference penalty keeps
    the system regular): this row needs 17 control points for 13 points; capped at
    m + p control points the refit stopped at 0.0097 mm and the row was kept."""
    poly = np.c_[BEAR_ROW[:, 0], np.full(len(BEAR_ROW), 1.001), BEAR_ROW[:, 1]]
    res = fit_polyline(poly, FitSettings(fit_tolerance_mm=0.001, chord_tolerance_mm=0.011))
    assert len(res.spline.ctrl) > len(poly) + 3
    assert res.max_error_mm <= 0.001
    assert dense_distance_to_curve(res.spline, poly).max() <= 0.001 + 1e-6
    assert polyline_deviation(res.spline, poly, res.params, per_segment=32) <= 0.011
