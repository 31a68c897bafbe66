"""Settings of the split / refit / regenerate stages (``--points`` and friends)."""

from __future__ import annotations

from dataclasses import dataclass
from ..errors import Code

POINTS_MODES = ("original", "iso-chord", "corner-aware")
JUDGE_MODES = ("context", "alone")


@dataclass(frozen=True)
class RegenSettings:
    """How runs are refit and their CL points regenerated.

    ``points``: ``original`` keeps every CL point (pure re-post), ``iso-chord``
    is the classic baseline, ``corner-aware`` the paper's method (objective
    chosen by ``objective``).  Lengths in mm, angles in degrees.
    """

    points: str = "original"
    tolerance_mm: float = 0.01          # E: chord error bound of every output segment
    fit_tolerance_mm: float = 0.001     # refit curve within this of every input CL point
    corner_angle_deg: float | None = None   # None: the documented default of postproc.regen
    #: corner-aware objective: a ``repost.objectives.v1`` name (postproc.regen.objectives);
    #: auto = the measured best
    objective: str = "auto"
    weight: float = 0.5                 # w of the reconstructed paper objective
    max_segment_mm: float | None = None
    point_penalty_s: float | None = None    # per-point time penalty of the global optimiser
    dump_curves_dir: str | None = None  # --dump-curves DIR
    # --- added by the regeneration stage (issue 5) ---
    angle_cap_deg: float = 2.0          # turning-angle cap of the angle-cap baseline objective
    samples_per_segment: int = 16       # candidate density: samples per iso-chord segment
    min_run_moves: int = 4              # shorter pieces pass through unchanged
    keep_curves: bool = True            # attach the fitted geomdl curve to regenerated runs
    #: objective auto judges a piece "alone" (rest to rest) or in "context" (between the
    #: neighbouring moves of its run, as the program runs it; --judge)
    judge: str = "context"
    #: objective auto keeps a piece as programmed, without refitting it, when it is
    #: predicted within 0.5 % of the straight-line bound (--no-fast-path: refit every
    #: piece; slower, and on short-piece rasters a little faster to run)
    fast_path: bool = True
    #: directory of the content-addressed cache of regenerated groups
    #: (:mod:`postproc.regen.cache`); None: no cache
    cache_dir: str | None = None

    def validate(self) -> "RegenSettings":
        """Raise RP402 on an impossible combination."""
        from ..errors import ReposError

        if self.points not in POINTS_MODES:
            raise ReposError(Code.INVALID_REGEN_SETTINGS, f"unknown --points {self.points!r}", hint="use " + "|".join(POINTS_MODES))
        from .objectives import get_objective

        get_objective(self.objective)       # RP402 naming the registered objectives
        if not (self.tolerance_mm > 0 and self.fit_tolerance_mm > 0):
            raise ReposError(Code.INVALID_REGEN_SETTINGS, "--tolerance and --fit-tolerance must be > 0")
        if self.fit_tolerance_mm >= self.tolerance_mm:
            raise ReposError(Code.INVALID_REGEN_SETTINGS, f"--fit-tolerance {self.fit_tolerance_mm} must be below --tolerance {self.tolerance_mm}")
        if not 0.0 <= self.weight <= 1.0:
            raise ReposError(Code.INVALID_REGEN_SETTINGS, f"--weight {self.weight} must be in [0, 1]")
        if self.max_segment_mm is not None and self.max_segment_mm <= 0:
            raise ReposError(Code.INVALID_REGEN_SETTINGS, "--max-segment must be > 0")
        if self.corner_angle_deg is not None and not 0 < self.corner_angle_deg <= 180:
            raise ReposError(Code.INVALID_REGEN_SETTINGS, "--corner-angle must be in (0, 180]")
        if self.point_penalty_s is not None and self.point_penalty_s < 0:
            raise ReposError(Code.INVALID_REGEN_SETTINGS, "point penalty must be >= 0")
        if self.judge not in JUDGE_MODES:
            raise ReposError(Code.INVALID_REGEN_SETTINGS, f"unknown --judge {self.judge!r}", hint="use " + "|".join(JUDGE_MODES))
        if not 4 <= self.samples_per_segment <= 64:
            raise ReposError(Code.INVALID_REGEN_SETTINGS, "samples_per_segment must be in [4, 64]")
        return self
