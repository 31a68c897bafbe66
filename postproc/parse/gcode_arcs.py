"""Arc centres for G2/G3 (RS274NGC / LinuxCNC ``interp_arc.cc`` rules).

* I J K: centre offsets from the start point (incremental, the default) or the
  absolute centre (``G90.1``); a missing in-plane offset is 0.
* R: the centre lies on the perpendicular bisector of the chord at distance
  ``sqrt(R^2 - (c/2)^2)``; it is to the right of the chord (start -> end) for
  a G2 with ``R > 0`` or a G3 with ``R < 0``, to the left otherwise, so ``R < 0``
  selects the arc longer than 180 degrees.  A full circle cannot be given by R.
* The start and end radii must agree within ``tol_abs_mm`` or within the
  relative tolerance ``tol_rel`` (LinuxCNC's radius and spiral tolerances).

Coordinates are in mm; ``plane_axes`` is ``(first, second, normal)`` from
:data:`postproc.model.PLANE_AXES`.
"""

from __future__ import annotations

import math

OFFSET_LETTER = ("I", "J", "K")


class ArcError(Exception):
    def __init__(self, code: int, message: str, hint: str | None = None):
        super().__init__(message)
        self.code, self.message, self.hint = code, message, hint


def center_from_offsets(start, offsets: dict[str, float], plane_axes, absolute: bool):
    """Centre from I/J/K (values in mm); raises ArcError(201) when none is given."""
    a0, a1, an = plane_axes
    l0, l1 = OFFSET_LETTER[a0], OFFSET_LETTER[a1]
    if l0 not in offsets and l1 not in offsets:
        raise ArcError(201, f"arc has neither {l0}/{l1} centre offsets nor an R radius",
                       hint=f"give the centre with {l0} and {l1} (or R) for this plane")
    c = [0.0, 0.0, 0.0]
    if absolute:
        c[a0] = offsets.get(l0, start[a0])
        c[a1] = offsets.get(l1, start[a1])
    else:
        c[a0] = start[a0] + offsets.get(l0, 0.0)
        c[a1] = start[a1] + offsets.get(l1, 0.0)
    c[an] = start[an]
    return (c[0], c[1], c[2])


def center_from_radius(start, end, radius: float, plane_axes, clockwise: bool,
                       tol_abs_mm: float):
    """Centre from a signed R (mm), LinuxCNC's construction."""
    a0, a1, an = plane_axes
    if radius == 0:
        raise ArcError(202, "arc radius R is zero")
    s0, s1, e0, e1 = start[a0], start[a1], end[a0], end[a1]
    if s0 == e0 and s1 == e1:
        raise ArcError(202, "an R-format arc cannot be a full circle (start equals end)",
                       hint="program a full circle with I/J/K centre offsets")
    abs_r = abs(radius)
    mid0, mid1 = (s0 + e0) / 2.0, (s1 + e1) / 2.0
    half = math.hypot(mid0 - e0, mid1 - e1)
    if half > abs_r + tol_abs_mm:
        raise ArcError(202, f"arc radius {abs_r:g} mm is too small to reach the end point "
                            f"(half chord {half:.6g} mm)")
    half = min(half, abs_r)
    theta = math.atan2(e1 - s1, e0 - s0)
    right = (clockwise and radius > 0) or (not clockwise and radius < 0)
    turn = theta - math.pi / 2 if right else theta + math.pi / 2
    off = math.sqrt(max(abs_r * abs_r - half * half, 0.0))
    c = [0.0, 0.0, 0.0]
    c[a0] = mid0 + off * math.cos(turn)
    c[a1] = mid1 + off * math.sin(turn)
    c[an] = start[an]
    return (c[0], c[1], c[2])


def check_radii(start, end, center, plane_axes, tol_abs_mm: float, tol_rel: float) -> float:
    """Start radius (mm) after checking it against the end radius (RP202)."""
    a0, a1, _ = plane_axes
    r1 = math.hypot(start[a0] - center[a0], start[a1] - center[a1])
    r2 = math.hypot(end[a0] - center[a0], end[a1] - center[a1])
    if r1 == 0.0:
        raise ArcError(202, "arc centre coincides with its start point (zero radius)")
    diff = abs(r1 - r2)
    if diff > tol_abs_mm and diff > tol_rel * r1:
        raise ArcError(202, f"arc start radius {r1:.6g} mm and end radius {r2:.6g} mm differ "
                            f"by {diff:.6g} mm",
                       hint="check the I/J/K centre offsets and G90.1/G91.1")
    return r1
