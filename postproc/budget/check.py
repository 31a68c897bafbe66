"""Verification of the executed-path bound (issue 17).

The file check (:mod:`postproc.verify`) bounds the posted points: their CL
deviation from the input.  What the part sees is the path the controller
executes, so this check bounds that too, with the blend rule of the target
planner:

* LinuxCNC (``planner = "linuxcnc"``, a dialect writing ``G64 P``): the posted
  program is read back, merged with ``Q`` (= P) and blended with the model's
  tangent arcs (:mod:`postproc.budget.lcnc`); the bound is the largest distance
  of that executed path from the input plus the calibrated margin
  (:func:`~postproc.budget.lcnc.executed_bound_mm`), and never more than the
  additive ``CL deviation + P + Q``.
* A profile whose transition rounds corners (``arc``, ``line``, ``spline``):
  the same with the profile's blend rule and no merge.
* ``transition = "direct"`` (fanuc-aicc) or no profile: ``CL deviation + P``
  (the controller's own blending stays within its tolerance of the corner).

:func:`executed_bound` computes it, :func:`check_executed` fails the post when it
exceeds ``--tolerance`` (RP702): nothing is written.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from ..errors import Code


@dataclass(frozen=True)
class ExecutedBound:
    """The figures the summary prints."""

    cl_deviation_mm: float
    blend_mm: float | None           # controller tolerance written (None: not written)
    naivecam_mm: float | None        # LinuxCNC Q in effect (= P unless written)
    bound_mm: float
    rule: str                        # "linuxcnc model" | "additive"
    tolerance_mm: float | None = None
    slack_mm: float = 0.0            # the output resolution (rounding of any posted point)
    #: the symmetric distance of the posted path from the input, measured on samples every
    #: 0.05 mm where the certified ``cl_deviation_mm`` (refined by the verifier only until it
    #: is below its limit, E + fit + rounding) is above the executed-path bound
    measured_cl_mm: float | None = None
    program_blend_mm: float | None = None  # the largest G64 P the input itself sets (kept)
    own_bound_mm: float | None = None  # the bound of repost's part: CL deviation + P + Q written
    points_kept: bool = False        # over T with the points as programmed: the writing's own

    @property
    def ok(self) -> bool:
        """Within ``T + slack``; where the input's own ``G64 P`` already exceeds ``T``
        (the programmer's choice, kept as written) only repost's part is held to ``T``."""
        if self.tolerance_mm is None:
            return True
        limit = self.tolerance_mm + self.slack_mm + 1e-9
        if self.bound_mm <= limit:
            return True
        return (self.program_blend_mm is not None and self.program_blend_mm > self.tolerance_mm
                and self.own_bound_mm is not None and self.own_bound_mm <= limit)

    @property
    def warning(self) -> str | None:
        """Said when the bound exceeds ``T`` because of the input's own ``G64 P``, or by
        the output's own rounding with the CL points kept as programmed."""
        if self.points_kept:
            return (f"the executed-path bound {self.bound_mm:.6f} mm is over --tolerance "
                    f"{self.tolerance_mm:g} with the CL points as programmed: the excess is the "
                    f"written program's own (CL deviation {self.cl_deviation_mm:.6f} mm: output "
                    f"rounding, arcs split per turn), as --points original writes it")
        if self.tolerance_mm is None or self.program_blend_mm is None or not self.ok \
                or self.bound_mm <= self.tolerance_mm + self.slack_mm + 1e-9:
            return None
        return (f"the input sets its own {self._own_g64()} (kept as written): the "
                f"executed path may leave the input by {self.bound_mm:.4f} mm there, above "
                f"--tolerance {self.tolerance_mm:g}; repost's own part stays within it")

    def summary(self) -> str:
        if self.blend_mm is None:
            ctl = "no controller tolerance written (profile's used)"
        else:
            ctl = f"controller tolerance P {self.blend_mm:g} mm"
            if self.naivecam_mm is not None:
                ctl += f" (Q {self.naivecam_mm:g})"
        own = ("" if self.measured_cl_mm is None else
               f" (certified bound; measured {self.measured_cl_mm:.6f} mm)")
        return (f"CL deviation {self.cl_deviation_mm:.6f} mm{own}, {ctl}, executed-path bound "
                f"{self.bound_mm:.6f} mm{self._limit()} ({self.rule})")

    def _own_g64(self) -> str:
        p = self.program_blend_mm
        return "G64 without a tolerance (G64 alone or P0)" if p == float("inf") else f"G64 P{p:g}"

    def _limit(self) -> str:
        """The comparison actually checked: ``<= T``, or ``<= T + s output rounding``
        when the bound passes only with the output-resolution slack (a true statement,
        or ``> T``: the check fails)."""
        if self.tolerance_mm is None:
            return ""
        t = self.tolerance_mm
        if self.bound_mm <= t + 1e-9:
            return f" <= {t:g}"
        if self.points_kept:
            return f" > {t:g} (points as programmed)"
        if self.ok and self.bound_mm > t + self.slack_mm + 1e-9:
            return f" > {t:g} by the input's own {self._own_g64()}"
        if self.ok:
            return f" <= {t:g} + {self.slack_mm:.6f} output rounding"
        return f" > {t:g}"


def executed_bound(input_path: Path, output_path: Path, *, read_settings, profile, blend_mm,
                   cl_deviation_mm: float, tolerance_mm: float | None,
                   slack_mm: float = 0.0) -> ExecutedBound:
    """The executed-path bound of a posted program (module docstring); it passes when
    within ``tolerance_mm + slack_mm`` (``slack_mm``: the output resolution)."""
    from ..parse import read_program
    from ..parse.settings import ReadSettings
    from ..sim.path import from_items
    from .distance import feed_segments
    from .lcnc import G64, executed_bound_mm

    from .split import model_bounds

    if profile is None:
        p = 0.0 if blend_mm is None else float(blend_mm)
        return ExecutedBound(cl_deviation_mm, blend_mm, None, cl_deviation_mm + p, "additive",
                             tolerance_mm, slack_mm)
    p = float(profile.corner_tolerance_mm if blend_mm is None else blend_mm)
    lcnc = profile.planner == "linuxcnc"
    g = G64(p)
    q = g.naivecam_mm if lcnc and profile.naivecam else None
    additive = cl_deviation_mm + p + (q or 0.0)
    if not model_bounds(profile):
        return ExecutedBound(cl_deviation_mm, blend_mm, q, additive, "additive", tolerance_mm, slack_mm)
    inp = from_items(read_program(input_path, read_settings).items)
    own_part = additive                 # repost's own part: CL deviation + P + Q written
    prog = _program_blend_mm(inp, profile)
    if prog is not None:
        additive = cl_deviation_mm + max(p, prog) + (max(q, prog) if q is not None else 0.0)
    ref = feed_segments(inp)
    out = from_items(read_program(output_path, ReadSettings()).items)
    model = executed_bound_mm(out, replace(profile, corner_tolerance_mm=p), g, ref)
    rule = "linuxcnc model" if lcnc else f"{profile.transition} model"
    bound = min(model, additive)
    # the certified CL figure above the executed bound asks why: measure it (not otherwise,
    # it costs about as much as the model's path)
    measured = measured_cl_mm(feed_segments(out), ref) if cl_deviation_mm > bound else None
    if model < additive:
        return ExecutedBound(cl_deviation_mm, blend_mm, q, model, rule, tolerance_mm, slack_mm,
                             measured, program_blend_mm=prog, own_bound_mm=own_part)
    return ExecutedBound(cl_deviation_mm, blend_mm, q, additive, "additive", tolerance_mm, slack_mm,
                         measured, program_blend_mm=prog, own_bound_mm=own_part)


def measured_cl_mm(out, reference, *, step_mm: float = 0.05) -> float:
    """The symmetric distance of two feed paths, ``(a, b)`` segments each, on samples every
    ``step_mm`` (vertices included): what the verifier's certified bound bounds."""
    return max(_sampled_distance_mm(out, reference, step_mm), _sampled_distance_mm(reference, out, step_mm))


def _sampled_distance_mm(segments, reference, step_mm: float) -> float:
    """Largest distance of ``segments`` sampled every ``step_mm`` from ``reference``."""
    import numpy as np

    from .distance import max_distance_mm

    a, b = segments
    if a.shape[0] == 0:
        return 0.0
    n = np.maximum(1, np.ceil(np.linalg.norm(b - a, axis=1) / step_mm).astype(np.int64))
    seg = np.repeat(np.arange(a.shape[0]), n)
    t = (np.arange(seg.shape[0]) - np.repeat(np.cumsum(n) - n, n)) / np.repeat(n, n)
    pts = np.vstack([a[seg] + t[:, None] * (b - a)[seg], b[-1:]])
    return max_distance_mm(pts, *reference)


def _program_blend_mm(path, profile) -> float | None:
    """The largest ``G64 P`` the program itself sets over its feed moves (None: none; inf:
    LinuxCNC's bare ``G64`` / ``P0``, no tolerance)."""
    import numpy as np

    from ..sim.path import RAPID, no_tolerance_as_profile

    tol = path.tolerance_mm[path.kind != RAPID] if len(path) else path.tolerance_mm
    tol = no_tolerance_as_profile(tol, profile)
    tol = tol[~np.isnan(tol)]
    return float(tol.max()) if tol.size else None


def check_executed(bound: ExecutedBound, file: str) -> None:
    """Raise RP702 when the executed-path bound exceeds the tolerance."""
    from ..errors import ReposError

    if not bound.ok:
        raise ReposError(Code.TOLERANCE_EXCEEDED, f"the executed path may leave the tolerance: bound "
                              f"{bound.bound_mm:.6f} mm > --tolerance {bound.tolerance_mm:g} mm",
                         file=file, hint="lower --cl-tolerance or --blend-tolerance, or raise "
                                         "--tolerance; --no-verify skips the check")
