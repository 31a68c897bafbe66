"""What a verification compares with: :class:`VerifySettings` (tolerances, what to
leave out), its result (:class:`Check`, :class:`VerifyReport`), and the rules tying
the path limit to the output resolution and the tolerance."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from ..errors import Code


@dataclass(frozen=True)
class VerifySettings:
    """Tolerances (mm, mm/min) and what to leave out of the event comparison."""

    max_distance_mm: float = 0.01
    position_tolerance_mm: float = 0.001
    feed_tolerance_mm_min: float = 0.01
    arc_sagitta_mm: float = 1e-4
    max_arc_samples: int = 20000
    max_total_arc_samples: int = 5_000_000    # per compared piece: bounds what crafted input costs
    stream_chunk_moves: int = 16384           # feed moves per streamed piece (memory bound)
    stream_max_moves: int = 1 << 20           # buffered moves before a forced cut
    rotary_tolerance_deg: float = 0.001       # rotary / auxiliary axis words (A B C)
    ignore_kinds: tuple[str, ...] = ("program_number",)
    ignore_codes: tuple[str, ...] = ()
    #: the end code the writer added to an input without one ("" = none): the output
    #: must end with exactly that event group more than the input
    added_end_code: str = ""
    #: event groups the post adds to the output (a blend block): each must be there once,
    #: before the output's first move (the post writes it in the header)
    added_groups: tuple = ()
    #: event kinds the post drops from its input (smoothing where it writes its own, or
    #: where the dialect has none): left out of the input side only, so one in the
    #: output is a difference
    input_ignore_kinds: tuple[str, ...] = ()
    #: ``(on, off)``: the smoothing blocks the post writes of its own (``--smoothing``), as
    #: the reader gives their text (``G5.1 Q1``): left out of the output side where the
    #: writer places them (postproc.verify.declared); any other is compared
    declared_smoothing: tuple[str, ...] = ()


@dataclass(frozen=True)
class Check:
    """One check's result; ``lines`` are the first differing block of each program
    (``0`` where unknown or absent)."""

    name: str
    ok: bool
    detail: str
    lines: tuple[int, int] = (0, 0)


@dataclass
class VerifyReport:
    checks: list[Check] = field(default_factory=list)
    max_distance_mm: float = 0.0

    @property
    def ok(self) -> bool:
        return all(c.ok for c in self.checks)

    def failures(self) -> list[Check]:
        return [c for c in self.checks if not c.ok]

    def format(self) -> str:
        lines = [f"{'ok  ' if c.ok else 'FAIL'} {c.name:<7} {c.detail}" for c in self.checks]
        lines.append("verified: programs match" if self.ok else "verification FAILED")
        return "\n".join(lines)


# -- output resolution against the tolerance ------------------------------------------------
#: the coordinate words whose rounding moves the path (X Y Z, arc centres and radii)
ROUNDED = "XYZIJKR"


def rounding_bound_mm(dialect, units: str) -> float:
    """How far rounding to the output resolution can move a point, in mm: sqrt(3) h for
    h half a step of the coarsest of X Y Z I J K R (each axis moves by at most h)."""
    table = dialect.decimals_inch if units == "inch" else dialect.decimals
    d = min(table.get(a, 4) for a in ROUNDED)
    h = 10.0 ** -d * (25.4 if units == "inch" else 1.0) / 2.0
    return math.sqrt(3.0) * h


def path_limit_mm(dialect, regen, units: str) -> float:
    """The path distance a post is verified with: ``min(10 h, E)`` for original points
    (rounding only), ``E + fit tolerance + min(2 h, E / 2)`` for regenerated points (E =
    ``--tolerance``).  Never more than the tolerance allows, whatever the resolution:
    :func:`check_resolution` refuses a resolution that does not fit inside it."""
    h = dialect.resolution_mm(units)
    e = regen.tolerance_mm
    if regen.points == "original":
        return min(10 * h, e)
    return e + regen.fit_tolerance_mm + min(2 * h, e / 2)


def check_resolution(dialect, regen, units=("mm", "inch"), config: str | None = None) -> None:
    """Refuse (RP602, before anything is written) an output resolution whose rounding
    alone would use more than half the tolerance E: ``sqrt(3) h <= E / 2``.  Located at
    the ``decimals`` key of the dialect config file when one sets it."""
    from ..errors import ReposError

    e = regen.tolerance_mm
    for u in units:
        r = rounding_bound_mm(dialect, u)
        if r <= e / 2 * (1 + 1e-9):
            continue
        table = dialect.decimals_inch if u == "inch" else dialect.decimals
        coarse = min(ROUNDED, key=lambda a: table.get(a, 4))
        key = "decimals_inch" if u == "inch" else "decimals"
        loc: dict = {"file": "<settings>"}
        if isinstance(config, (str, os.PathLike)):      # a --dialect-config file
            from ..settings_toml import locate

            loc = locate(str(config), (key,))
        raise ReposError(Code.INVALID_SETTINGS_VALUE, f"output resolution of dialect {dialect.name} ({key} "
                              f"{coarse} = {table.get(coarse, 4)}, {u}) can move a point by "
                              f"{r:.4g} mm, more than half the tolerance {e:g} mm",
                         hint="write more decimals, or raise --tolerance to at least "
                              f"{2 * r:.4g} mm", **loc)


# -- report text -------------------------------------------------------------------------------
def _p(p) -> str:
    return "(" + ", ".join("?" if math.isnan(v) else f"{v:.4f}" for v in p) + ")"


def _cycle(c) -> str:
    code, params, x, y, z, retract, feed, mode = c
    words = " ".join(f"{a}{v:g}" for a, v in params)
    f = "F?" if math.isnan(feed) else f"F{feed:g}"
    return f"{retract} {code} {words} {f} at {_p((x, y, z))}" + ("" if mode == "per_min" else f" {mode}")


def _axes(p) -> str:
    return " ".join(f"{a}{v:g}" for a, v in p)


def _turn(t) -> str:
    plane, c, sweep, r = t
    return (f"{'G2' if sweep < 0 else 'G3'} {abs(sweep) / (2 * math.pi):.4g} turns about "
            f"({c[0]:.4f}, {c[1]:.4f}) "
            f"r {r:.4f} in {plane}")
