"""The 5-axis branch of a post (issue 13): kinematics, writing, verification.

``prepare`` decides: a CL program whose tool vectors leave (0, 0, 1), posted
for a machine whose profile has ``[kinematics]`` rotary axes, is posted
through them (``postproc.emit.multiaxis.transform``); any other program takes
the ordinary path (``None``).  ``write`` writes the blocks and verifies the
text with ``postproc.verify_multiaxis`` before the post commits.
Regeneration (``--points``) passes 5-axis runs through unchanged (a note in
the summary says how many).
"""

from __future__ import annotations

from dataclasses import dataclass

from .emit.multiaxis import CLPoints, MultiAxisReport, needs_kinematics, transform
from .errors import Code, ReposError
from .model import Kind


@dataclass
class MultiAxisPost:
    """A prepared 5-axis post."""

    items: list                 # output blocks for the writer
    source: list                # the input blocks (CL frame already applied)
    cl: CLPoints
    family: object
    kin: object
    report: MultiAxisReport
    counts: tuple[int, int]     # input blocks, input motion blocks

    def notes(self, regen_points: str) -> tuple[str, ...]:
        r = self.report
        a, c = self.family.rotary
        kind = "RTCP" if self.kin.rtcp else "machine coordinates"
        span = "".join(f", {ax} {lo:.3f}..{hi:.3f} deg" for ax, (lo, hi) in zip((a, c), r.ranges))
        out = [f"5-axis {self.family.name} ({kind}): {r.points} CL points"
               + (f", {r.inserted} points inserted" if r.inserted else "")
               + (f", {r.flips} retract-rotate flips" if r.flips else "") + span]
        if regen_points != "original":
            out.append(f"{r.runs} 5-axis runs passed through")
        return tuple(out)


def prepare(program, profile, dialect, *, tolerance_mm: float) -> MultiAxisPost | None:
    """The 5-axis post of ``program`` or ``None`` (module docstring); a CL program's items
    are held in a list (the solver looks ahead; CL files are CAM output, not streams)."""
    kin = profile.kinematics if profile is not None else None
    if kin is None or not kin.has_rotary or program.info.format != "apt":
        return None                # G-code streams on untouched (never held in memory)
    items = list(program.items)
    program.items = items
    if needs_kinematics(items) is None:
        return None
    from .kinematics import family_for

    family = family_for(kin, source=f"<machine profile {profile.name}>")
    out, rep, cl = transform(items, family, kin, dialect, tolerance_mm=tolerance_mm,
                             file=program.info.file)
    motion = sum(1 for b in items if b.kind is not Kind.OTHER)
    return MultiAxisPost(out, items, cl, family, kin, rep, (len(items), motion))


def write(post: MultiAxisPost, chunks, out, dialect, *, verify: bool, tolerance_mm: float,
          names: tuple[str, str]):
    """Write ``chunks`` to ``out``; verify the text (RP701 on a mismatch); the report or None."""
    lines: list[str] = []

    def tee():
        for chunk in chunks:
            if verify:
                lines.extend(chunk)
            yield chunk

    out.write_chunks(tee())
    out.close_temp()
    if not verify:
        return None
    from .verify_multiaxis import verify_multiaxis

    report = verify_multiaxis(post.cl, post.source, lines, post.family, post.kin, dialect,
                              tol_mm=tolerance_mm, names=names)
    if not report.ok:
        fail = report.failures()[0]
        raise ReposError(Code.VERIFY_FAILED, f"the posted 5-axis program does not match its input: "
                              f"{fail.name}: {fail.detail}", file=names[0],
                         hint="nothing was written; --no-verify skips the check")
    return report


def _tcp_dialect(lines: list[str], detected: str) -> str:
    """The dialect whose tool-centre-point block (``tcp_on``: Fanuc ``G43.4``, LinuxCNC
    ``M428``) the posted lines use, else ``detected``: a LinuxCNC post named ``.nc`` has
    nothing else that tells it from generic RS274 (whose ``tcp_on`` is none)."""
    import re

    from .dialects import available, get_dialect

    def uses(d) -> bool:
        word = (d.tcp_on or "").split()[:1]
        if not word:
            return False
        pat = re.compile(rf"(?<![A-Z0-9.]){re.escape(word[0])}(?![0-9.])", re.IGNORECASE)
        return any(pat.search(ln) for ln in lines)

    if uses(get_dialect(detected)):
        return detected
    return next((n for n, _ in available() if uses(get_dialect(n))), detected)


def verify_files(in_path, out_path, *, machine: str, machine_set=(), output_dialect="auto",
                 tolerance_mm: float = 0.01, read_settings=None):
    """``repost verify IN OUT --machine M``: the 5-axis check of a posted file, or ``None``
    when the machine has no rotary axes or the input no tool vector off (0, 0, 1)."""
    from .dialects import get_dialect
    from .parse import read_program
    from .parse.gcode import detect_dialect
    from .parse.settings import ReadSettings
    from .sim.profiles import load_profile
    from .verify_multiaxis import verify_multiaxis

    profile = load_profile(machine, tuple(machine_set))
    kin = profile.kinematics
    if not kin.has_rotary:
        return None
    program = read_program(in_path, read_settings or ReadSettings())
    items = list(program.items)
    if program.info.format != "apt" or needs_kinematics(items) is None:
        return None
    from .kinematics import family_for
    from .emit.multiaxis import cl_points

    try:
        with open(out_path, encoding="ascii", errors="replace", newline="") as fh:
            lines = fh.read().splitlines()
    except OSError as exc:
        raise ReposError(Code.NOT_A_PROGRAM, f"output cannot be read: {exc.strerror}", file=str(out_path)) from None
    name = output_dialect if output_dialect != "auto" else _tcp_dialect(
        lines, detect_dialect("\n".join(lines[:200]), str(out_path)))
    family = family_for(kin, source=f"<machine profile {profile.name}>")
    return verify_multiaxis(cl_points(items), items, lines, family, kin,
                            get_dialect(name), tol_mm=tolerance_mm,
                            names=(str(in_path), str(out_path)))
