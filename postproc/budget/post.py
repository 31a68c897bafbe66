"""The hooks of the executed-path budget into ``post_file`` (issue 17).

:func:`plan` turns ``--tolerance T`` into the regeneration's CL tolerance and the
blend tolerance written (:func:`postproc.budget.split.choose`);
:func:`certify` computes and checks the executed-path bound of the written file
(:mod:`postproc.budget.check`).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path


def plan(src: Path, settings, dialect, emit, profile):
    """``(regen, emit, profile, budget)`` for a post with ``settings.tolerance_mm`` set.

    ``budget`` is None (nothing changed) without a tolerance, for ``--points
    original`` or without a machine profile."""
    t = getattr(settings, "tolerance_mm", None)
    if t is None or settings.regen.points == "original" or profile is None:
        return settings.regen, emit, profile, None
    from ..parse import read_program
    from ..runs import group_runs
    from .split import choose

    writes = bool(dialect.blend)
    items = list(group_runs(read_program(src, settings.read).items))
    step = 10.0 ** -dialect.number_format("P", "mm").decimals if writes else None
    b = choose(items, settings.regen, profile, tolerance_mm=float(t), writes_blend=writes,
               fixed_blend_mm=settings.emit.blend_tolerance_mm, p_step_mm=step)
    regen = replace(settings.regen, tolerance_mm=b.cl_mm)
    if b.keep_points:
        regen = replace(settings.regen, points="original")
    profile = replace(profile, corner_tolerance_mm=b.blend_mm)
    if writes:
        emit = replace(emit, blend_tolerance_mm=b.blend_mm)
    return regen, emit, profile, b


def certify(src: Path, written: Path, settings, emit, profile, report, budget, *,
            slack_mm: float = 0.0):
    """The executed-path bound of the written file; raises RP702 when it exceeds T."""
    from .check import check_executed, executed_bound

    cl = report.max_distance_mm if report is not None else None
    if cl is None:
        return None
    bound = executed_bound(src, written, read_settings=settings.read, profile=profile,
                           blend_mm=emit.blend_tolerance_mm, cl_deviation_mm=float(cl),
                           tolerance_mm=None if budget is None else budget.tolerance_mm,
                           slack_mm=slack_mm)
    if budget is not None and budget.keep_points and not bound.ok:
        # the CL points are as programmed: what is over T is the writing's own (rounding,
        # an arc split per turn), which --points original writes too: said, not refused
        return replace(bound, points_kept=True)
    check_executed(bound, str(src))
    return bound
