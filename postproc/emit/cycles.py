"""Canned cycles in G-code form, from G-code input (as read) or APT ``CYCLE/`` statements.

G-code cycles keep their code and parameters (``R`` and ``Z`` absolute mm,
``Q`` mm, ``P`` dwell in seconds: the reader converts it by the input
dialect's ``dwell_p_unit``, and the writer writes it in the output's).  APT cycles are translated
from the NX keyword form ``CYCLE/DRILL[,DEEP|,BRKCHP],RAPTO,r,FEDTO,d,MMPM,f
[,STEP,q][,DWELL,s][,RTRCTO,c]`` (SolidWorks CAM ``DEEP2`` with
``1STPECK`` / ``SUBPECK``): the reader puts the hole at ``target`` with Z at
the return plane, hole top + ``RTRCTO`` (else ``RAPTO``, else 0), so with
``top = target.z - that``: ``R = top + RAPTO``, ``Z = top - FEDTO``.  A
variable peck (``1STPECK`` != ``SUBPECK``) is written as the constant
smaller one, with a warning.  Positional APT parameters (``P1``, ``P2``
as CATIA writes them) have no documented meaning and are refused (RP501).
The same translation is used by ``postproc.verify``, so a cycle is compared
in one form.
"""

from __future__ import annotations

from ..errors import Code, ReposError
from ..model import MM_PER_INCH, Cycle

#: APT cycle name (with its first modifier) -> G code; a dialect can override it.
APT_CYCLES = {"DRILL": "G81", "DRILL,DEEP": "G83", "DRILL,BRKCHP": "G73", "DEEP": "G83",
              "DEEP2": "G83",
              "BRKCHP": "G73", "FACE": "G82", "TAP": "G84", "BORE": "G85", "REAM": "G85"}


def gcode_cycle(cycle: Cycle, target, *, input_dialect: object = None, apt_map=None,
                where: dict | None = None, warn=None) -> tuple[str, list[tuple[str, float]],
                                                               float | None]:
    """``(code, params, feed_mm_min)``: lengths absolute mm, ``P`` in seconds.

    ``input_dialect`` is accepted for existing callers and not needed: a model
    cycle's ``P`` is already seconds (the G-code reader converts it)."""
    code = cycle.code.upper()
    if code.startswith("G") and code[1:].replace(".", "").isdigit():
        return code, [(a.upper(), float(v)) for a, v in cycle.params], None
    table = {**APT_CYCLES, **(apt_map or {})}
    parts = [p.strip() for p in code.split(",") if p.strip()]
    g = table.get(",".join(parts[:2])) or table.get(parts[0]) if parts else None
    where = where or {}
    if g is None:
        raise ReposError(Code.NOT_WRITABLE_IN_DIALECT,
                         f"APT cycle {cycle.code} has no G-code cycle", **where,
                         hint="map it with apt_cycles in a --dialect-config file")
    p = {a.upper(): float(v) for a, v in cycle.params}
    unknown = [a for a in p if a not in ("RAPTO", "FEDTO", "MMPM", "IPM", "STEP", "DWELL",
                                         "RTRCTO", "1STPECK", "SUBPECK")]
    if unknown or "FEDTO" not in p:
        raise ReposError(Code.NOT_WRITABLE_IN_DIALECT,
                         f"APT cycle {cycle.code} parameters {', '.join(unknown) or '-'} "
                         "have no known meaning (expected RAPTO, FEDTO, MMPM, STEP, DWELL)",
                         **where, hint="expand the cycle into moves in the CAM system")
    z_top = float(target[2]) - p.get("RTRCTO", p.get("RAPTO", 0.0))
    params = [("R", z_top + p.get("RAPTO", 0.0)), ("Z", z_top - p["FEDTO"])]
    if g in ("G83", "G73"):
        pecks = [p[k] for k in ("STEP", "1STPECK", "SUBPECK") if k in p]
        if not pecks:
            raise ReposError(Code.NOT_WRITABLE_IN_DIALECT,
                             f"APT cycle {cycle.code} is a peck cycle without STEP",
                             **where)
        if len(set(pecks)) > 1 and warn is not None:
            warn(f"variable peck {'/'.join(f'{v:g}' for v in pecks)} mm written as constant "
                 f"Q{min(pecks):g}")
        params.append(("Q", min(pecks)))
    if "DWELL" in p:
        params.append(("P", p["DWELL"]))
    feed = p.get("MMPM")
    if feed is None and "IPM" in p:
        feed = p["IPM"] * MM_PER_INCH
    return g, params, feed
