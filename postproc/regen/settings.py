"""Settings of the split / refit / regenerate stages (``--points`` and friends)."""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import Code
from ..settings import check, declared, setting, show

POINTS_MODES = ("original", "iso-chord", "corner-aware")
JUDGE_MODES = ("context", "alone")


def _objective_names() -> tuple[str, ...]:
    """What ``--objective`` accepts: the ``repost.objectives.v1`` registry's names."""
    from .objectives import objective_names

    return objective_names()


@dataclass(frozen=True)
class RegenSettings:
    """How runs are refit and their CL points regenerated.

    ``points``: ``original`` keeps every CL point (pure re-post), ``iso-chord``
    is the classic baseline, ``corner-aware`` the paper's method (objective
    chosen by ``objective``).  Lengths in mm, angles in degrees.
    """

    points: str = setting("original", "original keeps every CL point (pure re-post)",
                          flag="--points", choices=POINTS_MODES)
    #: E: chord error bound of every output segment
    tolerance_mm: float = setting(
        0.01, "bound on the executed path's distance from the input: CL deviation + "
        "controller blending, mm (docs/method.md section 7)",
        flag="--tolerance", dest="tolerance", metavar="MM", gt=0)
    #: the refit curve is within this of every input CL point
    fit_tolerance_mm: float = setting(0.001, "refit tolerance, mm", flag="--fit-tolerance",
                                      dest="fit_tolerance", metavar="MM", gt=0)
    corner_angle_deg: float | None = setting(
        None, "corner detection angle (default: the regeneration stage's)",
        flag="--corner-angle", metavar="DEG", gt=0, le=180)
    #: a ``repost.objectives.v1`` name (postproc.regen.objectives); auto = the measured best
    objective: str = setting("auto", "corner-aware objective; auto = the measured best",
                             flag="--objective", choices=_objective_names)
    weight: float = setting(0.5, "objective weight w of the reconstructed paper objective",
                            flag="--weight", ge=0.0, le=1.0)
    max_segment_mm: float | None = setting(None, "longest regenerated segment",
                                           flag="--max-segment", metavar="MM", gt=0)
    point_penalty_s: float | None = setting(None, "per-point time penalty of the global "
                                            "optimiser", ge=0.0)
    dump_curves_dir: str | None = setting(None, "write the refit curves to DIR",
                                          flag="--dump-curves", metavar="DIR")
    # --- added by the regeneration stage (issue 5) ---
    angle_cap_deg: float = 2.0          # turning-angle cap of the angle-cap baseline objective
    samples_per_segment: int = setting(16, "candidate density: samples per iso-chord segment",
                                       ge=4, le=64)
    min_run_moves: int = 4              # shorter pieces pass through unchanged
    keep_curves: bool = True            # attach the fitted geomdl curve to regenerated runs
    judge: str = setting(
        "context", "objective auto judges each piece between its neighbouring moves "
        "(context, as the program runs it) or rest to rest (alone: faster to compute)",
        flag="--judge", choices=JUDGE_MODES)
    fast_path: bool = setting(
        True, "refit every piece, also those predicted within 0.5% of the straight-line "
        "bound (slower to post; on short-piece rasters a little faster to run)",
        flag="--no-fast-path", negate=True)
    #: directory of the content-addressed cache of regenerated groups
    #: (:mod:`postproc.regen.cache`); None: no cache
    cache_dir: str | None = None

    def validate(self) -> "RegenSettings":
        """Raise RP402 on a value outside its declaration or an impossible combination."""
        from ..errors import ReposError

        for s in declared(RegenSettings).values():   # type, range and choices
            value = getattr(self, s.name)
            try:
                check(s, value)
            except ValueError as exc:
                what = s.flag or s.name
                raise ReposError(Code.INVALID_REGEN_SETTINGS, f"{what} {show(value)}: {exc}",
                                 hint="use " + "|".join(s.allowed()) if s.choices else None
                                 ) from None
        from .objectives import get_objective

        get_objective(self.objective)       # RP403 for a plugin that fails to load
        if self.fit_tolerance_mm >= self.tolerance_mm:
            raise ReposError(Code.INVALID_REGEN_SETTINGS,
                             f"--fit-tolerance {self.fit_tolerance_mm} must be below "
                             f"--tolerance {self.tolerance_mm}")
        return self
