"""Geometry of APT/CL statements: MSYS frames, CIRCLE arcs, NX NURBS knot vectors.

* :class:`Frame` -- ``MSYS/x0,y0,z0, xi,xj,xk, yi,yj,yk``: origin O and the frame's
  X and Y axes (Z = X x Y).  A CL point p written in that frame is
  ``O + p_x X + p_y Y + p_z Z`` (``O + R^T p`` with R's rows X, Y, Z); vectors
  rotate without the origin.
* :func:`circle_arc` -- ``CIRCLE/xc,yc,zc,i,j,k[,r]`` + end point: plane from the
  axis (+-X, +-Y or +-Z; ``None`` for any other axis), direction from the axis sign
  (right-hand rule: the tool moves counter-clockwise about (i,j,k); NX CLSF writes the opposite
  sense, see docs/input-apt.md), radius from the start point, checked against
  the end point and the written radius (RP202).
* :func:`tilted_arc_points` -- a CIRCLE about any other axis, linearised: with
  u = the unit start offset from the centre perpendicular to the axis a and
  w = a x u, p(t) = c + h(t) a + r (cos t u + sin t w), sampled at equal angle
  steps no larger than 2 acos(1 - E / r) (chord sagitta r (1 - cos(step / 2)) <= E).
* :func:`nx_knot_vector` -- NX CLSF ``NURBS/`` blocks list the knots after the
  clamped start (the p+1 zeros are implicit) ending with the end knot once, and
  list the control points after the first, which is the current tool position.
  For n written control points and k written knots the degree is
  p = n - k + 1 (cubic, p = 3, in every NX file seen).
"""

from __future__ import annotations

import math
from typing import Sequence

from ..model import Arc, Plane

Vec = tuple[float, float, float]

#: |axis component| at least this close to 1 puts a circle in a principal plane
AXIS_TOL = 1e-6
#: absolute radius mismatch allowed (mm), see arc_radius_tol
RADIUS_ABS_TOL_MM = 2e-3
RADIUS_REL_TOL = 1e-5
#: end this close to the start (projected on the circle's plane, mm): a full turn
FULL_TURN_MM = 1e-6
#: allowed deviation of |CIRCLE/ axis| from 1 (CL files print 4 to 7 decimals)
AXIS_UNIT_TOL = 1e-3


class Frame:
    """An MSYS coordinate frame (origin + orthonormal axes)."""

    __slots__ = ("origin", "x", "y", "z", "identity")

    def __init__(self, origin: Vec, x: Vec, y: Vec):
        self.origin = origin
        self.x, self.y = x, y
        self.z = _cross(x, y)
        self.identity = (origin == (0.0, 0.0, 0.0) and x == (1.0, 0.0, 0.0) and y == (0.0, 1.0,
                                                                                      0.0))

    @staticmethod
    def check(x: Vec, y: Vec, tol: float = 1e-4) -> str | None:
        """Why (x, y) are not orthonormal axes, or ``None`` when they are."""
        nx, ny, d = _norm(x), _norm(y), _dot(x, y)
        if abs(nx - 1) > tol or abs(ny - 1) > tol:
            return f"MSYS axes must be unit vectors (|X| = {nx:.6g}, |Y| = {ny:.6g})"
        if abs(d) > tol:
            return f"MSYS X and Y axes are not perpendicular (X.Y = {d:.6g})"
        return None

    def point(self, p: Sequence[float]) -> Vec:
        o, x, y, z = self.origin, self.x, self.y, self.z
        a, b, c = p[0], p[1], p[2]
        return (o[0] + a * x[0] + b * y[0] + c * z[0],
                o[1] + a * x[1] + b * y[1] + c * z[1],
                o[2] + a * x[2] + b * y[2] + c * z[2])

    def vector(self, v: Sequence[float]) -> Vec:
        x, y, z = self.x, self.y, self.z
        a, b, c = v[0], v[1], v[2]
        return (a * x[0] + b * y[0] + c * z[0],
                a * x[1] + b * y[1] + c * z[1],
                a * x[2] + b * y[2] + c * z[2])


def _cross(a: Sequence[float], b: Sequence[float]) -> Vec:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _dot(a: Sequence[float], b: Sequence[float]) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _norm(a: Sequence[float]) -> float:
    return math.sqrt(_dot(a, a))


def unit(v: Sequence[float]) -> Vec | None:
    """``v / |v|``, or ``None`` for a (near) zero vector."""
    n = _norm(v)
    if not n > 1e-12:
        return None
    return (v[0] / n, v[1] / n, v[2] / n)


def arc_radius_tol(radius_mm: float) -> float:
    """Allowed radius mismatch: CL files print 4 decimals (NX) to 6 (SolidWorks)."""
    return max(RADIUS_ABS_TOL_MM, RADIUS_REL_TOL * radius_mm)


def _check_radii(rs: float, re_: float, radius: float | None) -> None:
    """Start radius ``rs`` > 0 (RP201); end radius and written radius equal to it
    within :func:`arc_radius_tol` (RP202)."""
    if not rs > 1e-9:
        raise ArcError(201, "CIRCLE/ start point lies on the centre (radius 0)")
    tol = arc_radius_tol(rs)
    if abs(re_ - rs) > tol:
        raise ArcError(202,
                       f"CIRCLE/ end point is {re_:.6g} mm from the centre, start is {rs:.6g} mm",
                       f"tolerance {tol:.3g} mm")
    if radius is not None and abs(radius - rs) > tol:
        raise ArcError(202, f"CIRCLE/ radius {radius:.6g} mm does not match the start point "
                            f"({rs:.6g} mm from the centre)", f"tolerance {tol:.3g} mm")


class ArcError(Exception):
    def __init__(self, code: int, message: str, hint: str | None = None):
        super().__init__(message)
        self.code, self.message, self.hint = code, message, hint


def circle_arc(start: Vec, center: Vec, axis: Vec, end: Vec, radius: float | None,
               *, left_handed: bool) -> Arc | None:
    """The :class:`~postproc.model.Arc` of a CIRCLE from ``start`` to ``end``, or
    ``None`` when the axis is not along X, Y or Z (see :func:`tilted_arc_points`).

    ``axis`` is the written (transformed) circle axis; ``left_handed`` selects NX's
    sense (motion clockwise about the axis).  Raises :class:`ArcError`.
    """
    a = unit(axis)
    if a is None:
        raise ArcError(201, "CIRCLE/ axis vector is zero")
    if abs(a[2]) >= 1 - AXIS_TOL:
        plane, s = Plane.XY, a[2]
    elif abs(a[1]) >= 1 - AXIS_TOL:
        plane, s = Plane.ZX, a[1]
    elif abs(a[0]) >= 1 - AXIS_TOL:
        plane, s = Plane.YZ, a[0]
    else:
        return None
    n = {Plane.XY: 2, Plane.ZX: 1, Plane.YZ: 0}[plane]
    rs = math.sqrt(sum((start[i] - center[i]) ** 2 for i in range(3) if i != n))
    re_ = math.sqrt(sum((end[i] - center[i]) ** 2 for i in range(3) if i != n))
    _check_radii(rs, re_, radius)
    ccw_about_axis = not left_handed
    clockwise = (s > 0) != ccw_about_axis
    return Arc(center=center, clockwise=clockwise, plane=plane, turns=1,
               radius_mm=radius if radius is not None else rs)


def tilted_arc_points(start: Vec, center: Vec, axis: Vec, end: Vec, radius: float | None,
                      *, left_handed: bool, tol_mm: float, max_points: int) -> list[Vec]:
    """Points after ``start`` along a CIRCLE about any unit ``axis`` to ``end``.

    Same rules as :func:`circle_arc`: counter-clockwise about the axis (clockwise
    for NX, ``left_handed``), start = end is a full turn, a change along the axis
    makes a helix; radius 0 is RP201, an end point or written radius off the start
    radius beyond :func:`arc_radius_tol` is RP202.  Every point but the last
    (``end`` as written) lies on the circle of the start radius; consecutive points
    are chords within ``tol_mm``.  More than ``max_points`` is RP105.
    """
    a = unit(axis)
    if a is None:
        raise ArcError(201, "CIRCLE/ axis vector is zero")
    c = center
    ds = (start[0] - c[0], start[1] - c[1], start[2] - c[2])
    de = (end[0] - c[0], end[1] - c[1], end[2] - c[2])
    hs, he = _dot(ds, a), _dot(de, a)
    ps = tuple(ds[i] - hs * a[i] for i in range(3))
    pe = tuple(de[i] - he * a[i] for i in range(3))
    rs, re_ = _norm(ps), _norm(pe)
    _check_radii(rs, re_, radius)
    u = (ps[0] / rs, ps[1] / rs, ps[2] / rs)
    w = _cross(a, u)
    sweep = math.atan2(_dot(pe, w), _dot(pe, u)) % (2 * math.pi)
    if left_handed:
        sweep = -((2 * math.pi - sweep) % (2 * math.pi))
    if _norm((pe[0] - ps[0], pe[1] - ps[1], pe[2] - ps[2])) <= FULL_TURN_MM:
        sweep = -2 * math.pi if left_handed else 2 * math.pi
    step = 2.0 * math.acos(max(-1.0, 1.0 - min(tol_mm, rs) / rs))
    n = max(1, math.ceil(abs(sweep) / step - 1e-12))
    if n > max_points:
        raise ArcError(105, f"CIRCLE/ of radius {rs:.6g} mm needs {n} chords within {tol_mm:g} mm",
                       f"at most {max_points} points per arc")
    pts: list[Vec] = []
    for k in range(1, n):
        t = sweep * k / n
        h = hs + (he - hs) * k / n
        ct, st = math.cos(t) * rs, math.sin(t) * rs
        pts.append(tuple(c[i] + h * a[i] + ct * u[i] + st * w[i] for i in range(3)))
    pts.append(end)
    return pts


def nx_knot_vector(knots: Sequence[float], n_written: int) -> tuple[int, list[float]]:
    """(degree, full clamped knot vector) of an NX ``NURBS/`` block.

    ``knots`` as written (interior knots then the end knot), ``n_written`` the
    number of ``CNTRL/`` points (the start point is implicit).  Raises ArcError
    (code 205) when the counts or the knots are inconsistent.
    """
    k = len(knots)
    if k < 1:
        raise ArcError(205, "NURBS/ block without KNOT/ values")
    degree = n_written - k + 1
    if degree != 3:
        raise ArcError(205, f"NURBS/ block has {n_written} CNTRL/ points and {k} knots; NX writes "
                            f"cubic curves with {k + 2} CNTRL/ points for {k} knots",
                       "the start point is the current position and the clamped start knots "
                       "are implicit (see docs/input-apt.md)")
    end = knots[-1]
    if not end > 0:
        raise ArcError(205, f"NURBS/ end knot {end:g} must be positive")
    prev = 0.0
    run = 0
    for u in knots[:-1]:
        if not (0.0 < u < end):
            raise ArcError(205, f"NURBS/ interior knot {u:g} outside (0, {end:g})")
        if u < prev:
            raise ArcError(205, "NURBS/ knots are not non-decreasing")
        run = run + 1 if u == prev else 1
        if run > degree:
            raise ArcError(205, f"NURBS/ knot {u:g} repeated more than {degree} times")
        prev = u
    full = [0.0] * (degree + 1) + [float(u) for u in knots[:-1]] + [float(end)] * (degree + 1)
    return degree, full
