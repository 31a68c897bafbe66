"""How much faster: CL point methods on every case and machine profile (issue 5).

For each case -- the S-shaped test piece sample (its iso-chord program at E =
0.01 mm) at F5000 and F15000, every 3-axis corpus program, a generated 3D
finishing program -- and each shipped machine profile (``NAME@ref``:
NAME with the issue's reference settings 2000 mm/s^2, G64 P0.005)
print the points and the predicted time (``postproc.sim.simulate``) of:

* ``input``      the program as it is,
* ``iso``        ``--points iso-chord``,
* ``paper``      ``--points corner-aware --objective paper`` (w = 0.5),
* ``cap2``       ``--objective angle-cap`` (farthest point with chord error <= E
                 and turning angle <= 2 deg),
* ``corner``     ``--points corner-aware`` (objective auto),

the lower bound ``LB`` (every refit piece replaced by the time-optimal traversal
of its fitted curve under the feed and acceleration limits:
LB = T_input - sum_pieces (T_input,piece - T_opt,piece), with T_input,piece the
time the input program spends on the piece's own moves, as the program runs
them, and T_opt,piece (at most T_input,piece) the curve's traversal from rest
where the program is at rest before the piece -- a rapid, a stopping block: every
output stops there too -- else entered at the profile's corner speed (blocks as
long as the model likes) for the smallest angle any first segment with chord
error <= E makes with the program's previous move, and the same at its end; the
neighbouring moves are credited with what a faster joint can gain them), each
time's ratio to LB, and the largest chord error and deviation of the corner-aware
output.  (Both terms are taken as the program runs the piece: a piece that the
program enters at speed gains nothing from the start-up it would pay rest to rest.)
With ``--linuxcnc`` the programs are also run on the real LinuxCNC 2.9 planner
(``bench/linuxcnc.py``) for the linuxcnc profiles.

Usage::

    python bench/quality.py [--quick] [--linuxcnc] [--profiles a,b] [--json OUT]
    python bench/quality.py --write-finishing 1000000 big.nc   # the speed-test program
    python bench/quality.py --time-regen big.nc [--profiles a,b]  # CPU s per 100k lines
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(HERE))
CORPUS = REPO.parent / "shared" / "corpus"
SAMPLE = REPO / "samples" / "s_lower_baseline_isochord_F5000.nc"

METHODS = {
    "input": None,
    "iso": dict(points="iso-chord"),
    "paper": dict(points="corner-aware", objective="paper", weight=0.5),
    "cap2": dict(points="corner-aware", objective="angle-cap", angle_cap_deg=2.0),
    "corner": dict(points="corner-aware"),
}
REF_OVERRIDES = ["max_accel_mm_s2=2000", "corner_accel_mm_s2=2000", "corner_tolerance_mm=0.005"]
#: --quick: the corpus programs whose corners limit the speed (the others run within
#: 0.1 % of their bound with every method; the full run covers them)
QUICK_CORPUS = ["blendercam_fabex_Waterline_OCL.gcode", "swcam_Interface-glue.apt"]


def finishing_program(passes: int, *, length_mm: float = 100.0, step_mm: float = 0.25,
                      stepover_mm: float = 0.5, feed_mm_min: float = 6000.0) -> str:
    """A 3D raster finishing program on z = 4 exp(-r^2/800) + 1.5 sin(x/12) cos(y/17):
    zig-zag passes along x, one G1 line per 0.25 mm (like a CAM drop-cutter finish)."""
    n = int(round(length_mm / step_mm))
    x = np.linspace(0.0, length_mm, n + 1)
    out = ["(generated 3D finishing program, bench/quality.py)", "G21 G90 G17 G94",
           "G0 X0 Y0 Z10", f"G1 Z5 F{feed_mm_min:g}"]
    for k in range(passes):
        y = k * stepover_mm
        xs = x if k % 2 == 0 else x[::-1]
        z = 4.0 * np.exp(-((xs - 50) ** 2 + (y - 40) ** 2) / 800.0) + 1.5 * np.sin(xs / 12) * np.cos(y / 17)
        out.extend(f"G1 X{a:.4f} Y{y:.4f} Z{b:.4f}" for a, b in zip(xs, z))
    out += ["G0 Z10", "M30"]
    return "\n".join(out) + "\n"


def s_curve_program(feed_mm_min: float) -> str:
    """The sample's iso-chord moves alone (no plunge / retract), as the issue measured them."""
    text = SAMPLE.read_text().replace("F5000", f"F{feed_mm_min:g}")
    text = text.replace("G0 X0 Y0 Z5\nG1 Z0 F1000\n", "G0 X0 Y0 Z0\n").replace("G0 Z5\n", "")
    return text


def three_axis_corpus() -> list[Path]:
    """Corpus programs without changing tool vectors (5-axis CL files are skipped)."""
    from postproc.model import Run
    from postproc.parse import read_program
    from postproc.runs import group_runs

    out = []
    for sub in ("cl", "fanuc", "gcode_cam", "linuxcnc"):
        for p in sorted((CORPUS / sub).glob("*")):
            if not p.is_file():
                continue
            try:
                items = list(group_runs(read_program(p).items))
            except Exception:
                continue
            tvs = {b.tool_vector for it in items if not isinstance(it, Run) for b in [it]
                   if b.tool_vector is not None}
            tvs |= {it.blocks[0].tool_vector for it in items if isinstance(it, Run) and it.blocks
                    and it.blocks[0].tool_vector is not None}
            if len(tvs) <= 1:
                out.append(p)
    return out


def count_points(items) -> int:
    from postproc.model import Run
    return sum(len(it) if isinstance(it, Run) else int(it.is_motion) for it in items)


def evaluate(name: str, items_in: list, profile, *, linuxcnc: bool, tmp: Path) -> dict:
    from postproc.regen import RegenSettings, RegenStats, process
    from postproc.sim import simulate

    row = {"case": name, "profile": profile.name, "methods": {}}
    outputs = {}
    log_stats = None
    for m, kw in METHODS.items():
        t0 = time.perf_counter()
        if kw is None:
            items = items_in
            st = None
        else:
            st = RegenStats(log=[] if m == "corner" else None)
            items = list(process(items_in, RegenSettings(**kw), profile, st))
            if m == "corner":
                log_stats = st
        wall = time.perf_counter() - t0
        sim = simulate(items, profile)
        row["methods"][m] = {"points": count_points(items), "time_s": sim.total_time_s, "wall_s": wall,
                             "max_chord_error_mm": st.max_chord_error_mm if st else 0.0,
                             "max_deviation_mm": st.max_deviation_mm if st else 0.0}
        outputs[m] = items
    t_in = row["methods"]["input"]["time_s"]
    row["lower_bound_s"] = t_in - lower_bound_saving_s(items_in, log_stats.log if log_stats else [],
                                                       profile, RegenSettings().tolerance_mm)
    if linuxcnc and profile.planner == "linuxcnc":
        row["linuxcnc"] = run_linuxcnc(name, outputs, profile, tmp)
    return row


def lower_bound_saving_s(items_in: list, log: list, profile, tol_mm: float = 0.01) -> float:
    """sum over the logged pieces of T_input,piece - T_opt,piece (module docstring):
    T_input,piece from one simulation of the input program (the time of the segments
    whose source line is one of the piece's), T_opt,piece the curve's time-optimal
    traversal (``curve_lower_bound_s``) entered at :func:`_joint_speed` and left at it
    (``tol_mm``: the chord tolerance E the outputs were regenerated with), plus what
    the neighbouring moves can gain from a faster joint (:func:`_neighbour_gain_s`)."""
    from postproc.regen.timing import curve_lower_bound_s
    from postproc.sim import simulate

    sim = simulate(items_in, profile)
    path = sim.path
    line = path.line.astype(np.int64)
    ok = line >= 0
    size = int(line.max(initial=0)) + 1
    per_line = np.bincount(line[ok], weights=sim.seg_time_s[ok], minlength=size)
    idx = np.arange(len(line))[ok]
    first = np.full(size, len(line))
    last = np.full(size, -1)
    np.minimum.at(first, line[ok], idx)
    np.maximum.at(last, line[ok], idx)
    stop = np.append(np.asarray(path.stop_before, bool), True)    # at rest before seg i
    vj = sim.plan.v_junction
    A = profile.max_accel_mm_s2
    saved = 0.0
    for _src, sp, _out, feed, lines in log:
        lines = np.unique(np.asarray(lines, dtype=np.int64))
        lines = lines[(lines >= 0) & (lines < size)]
        seen = lines[last[lines] >= 0]
        if not seen.size:
            continue
        t_piece = float(per_line[seen].sum())
        a, b = int(first[seen].min()), int(last[seen].max())
        F = min(feed, profile.max_feed_mm_min) / 60.0
        v0 = 0.0 if stop[a] else _joint_speed(sp, path.t_out[a - 1], True, F, profile, tol_mm)
        v1 = 0.0 if stop[b + 1] else _joint_speed(sp, path.t_in[b + 1], False, F, profile, tol_mm)
        saved += t_piece - min(t_piece, curve_lower_bound_s(sp, feed, profile, v_start=v0, v_end=v1))
        # the neighbouring moves gain too when a joint is passed faster than the input does
        saved += _neighbour_gain_s(float(vj[a]), v0, F, A) + _neighbour_gain_s(float(vj[b + 1]), v1, F, A)
    return saved


def _neighbour_gain_s(v_input: float, v_bound: float, feed_mm_s: float, accel_mm_s2: float) -> float:
    """The most a neighbouring move can gain when its joint with the piece is passed at
    ``v_bound`` instead of the input's ``v_input``: accelerating (or braking) at A
    between the joint and the feed F from v_b rather than v_a saves
    (v_b - v_a)(2F - v_a - v_b) / (2 A F)."""
    if v_bound <= v_input or accel_mm_s2 <= 0 or feed_mm_s <= 0:
        return 0.0
    return (v_bound - v_input) * (2 * feed_mm_s - v_input - v_bound) / (2 * accel_mm_s2 * feed_mm_s)


def _joint_speed(sp, t_nb: np.ndarray, at_start: bool, feed_mm_s: float, profile,
                 tol_mm: float, samples: int = 160) -> float:
    """An upper bound of the speed at which any output can pass the joint of a piece's
    curve ``sp`` with the program's neighbouring move (direction ``t_nb``, the move
    before the piece when ``at_start``): the profile's corner speed, with the corner's
    blocks as long as the model likes, for the smallest angle that the neighbour can
    make with a first (last) segment whose chord error on the curve is <= ``tol_mm``
    (every output's segments are: guarantee 1).  Candidate segments join the joint to
    ``samples`` points along the curve (chord errors by
    :func:`postproc.regen.chord.chord_error`, never above the true ones); the one
    after each feasible candidate and the tangent (the limit of the shortest ones)
    count too, so no feasible direction is missed."""
    from postproc.regen.chord import chord_error
    from postproc.sim.transitions import corner_speed_mm_s

    nb = float(np.linalg.norm(t_nb))
    if nb <= 0:
        return feed_mm_s
    a, b = sp.domain
    end = a if at_start else b
    u = np.linspace(end, b if at_start else a, samples + 1)[1:]
    joint = np.full(samples, end)
    err = chord_error(sp, joint, u) if at_start else chord_error(sp, u, joint)
    p0, d1 = sp.derivs(np.array([end]), 1)
    d = sp(u) - p0[0] if at_start else p0[0] - sp(u)      # travel direction of each segment
    L = np.linalg.norm(d, axis=1)
    ok = (err <= tol_mm) & (L > 0)
    ok[1:] |= ok[:-1] & (L[1:] > 0)         # the segment ending between two candidates: its
    dirs = [d[ok] / L[ok, None]]            # direction lies between theirs
    nt = float(np.linalg.norm(d1[0]))
    if nt > 0:
        dirs.append(d1[:1] / nt)            # the shortest segments: the tangent
    dirs = np.vstack(dirs)
    if not len(dirs):
        return feed_mm_s
    alpha = float(np.arccos(np.clip(dirs @ (t_nb / nb), -1.0, 1.0).max()))
    v = corner_speed_mm_s(np.array([1e3]), np.array([1e3]), np.array([alpha]), profile,
                          feed_mm_s=feed_mm_s)
    return float(min(feed_mm_s, float(np.asarray(v).ravel()[0])))


def run_linuxcnc(name: str, outputs: dict, profile, tmp: Path) -> dict:
    """Real planner times: every method's output written with the linuxcnc dialect."""
    from linuxcnc import LinuxcncSettings, time_programs
    from postproc.dialects import get_dialect
    from postproc.emit.settings import EmitSettings
    from postproc.model import ProgramInfo

    d = get_dialect("linuxcnc")
    paths = []
    for m, items in outputs.items():
        p = tmp / f"{_slug(name)}_{_slug(profile.name)}_{m}.ngc"
        with open(p, "w") as f:
            for line in d.emit(ProgramInfo(file=name), iter(items),
                               EmitSettings(blend_tolerance_mm=profile.corner_tolerance_mm)):
                f.write(line + "\n")
        paths.append(p)
    s = LinuxcncSettings(max_vel_mm_s=profile.max_feed_mm_min / 60.0,
                         max_accel_mm_s2=profile.max_accel_mm_s2,
                         blend_tol_mm=profile.corner_tolerance_mm)
    try:
        res = time_programs(paths, s)
    except Exception as exc:  # harness unavailable or the session failed
        return {"error": f"{type(exc).__name__}: {exc}"[:300]}
    return {m: r["time_s"] for m, r in zip(outputs, res)}


def _slug(s: str) -> str:
    return "".join(c if c.isalnum() else "_" for c in s)[:40]


def print_row(row: dict) -> None:
    lb = row["lower_bound_s"]
    ms = row["methods"]
    cells = []
    for m in METHODS:
        r = ms[m]
        cells.append(f"{m} {r['points']:6d} {r['time_s']:9.3f} ({r['time_s'] / lb:5.3f})")
    c = ms["corner"]
    print(f"{row['case'][:34]:34s} {row['profile'][:18]:18s} LB {lb:9.3f} | " + " | ".join(cells)
          + f" | chord {c['max_chord_error_mm']:.4f} dev {c['max_deviation_mm']:.4f}")
    lc = row.get("linuxcnc")
    if lc:
        if "error" in lc:
            print(f"{'':53s} LinuxCNC: {lc['error']}")
        else:
            print(f"{'':53s} LinuxCNC real: " + "  ".join(f"{m} {t:.3f}" for m, t in lc.items()))


def check_targets(rows: list[dict]) -> list[str]:
    """The issue's targets that the predicted times miss (the real planner's are printed)."""
    bad = []
    for r in rows:
        ms, lb = r["methods"], r["lower_bound_s"]
        tin, tc = ms["input"]["time_s"], ms["corner"]["time_s"]
        tag = f"{r['case']} / {r['profile']}"
        if tc > 1.005 * tin:
            bad.append(f"{tag}: corner-aware slower than the input ({tc:.3f} > {tin:.3f})")
        for base in ("cap2", "paper"):
            if tc > ms[base]["time_s"] * 1.0005 and ms[base]["time_s"] < tin * 0.9995:
                bad.append(f"{tag}: corner-aware ({tc:.3f}) does not beat {base} ({ms[base]['time_s']:.3f})")
        if tin > 1.10 * lb and tc > 1.05 * lb:
            bad.append(f"{tag}: corner-aware {tc / lb:.3f} x LB (> 1.05) while the input is {tin / lb:.3f} x")
    return bad


def time_regen(path: Path, profiles: str | None) -> int:
    """CPU seconds of ``process`` (``--points corner-aware``, read and grouping excluded)
    per 100k input lines, for each profile."""
    import scipy.linalg  # noqa: F401  (imported before timing: the first fit would pay for it)
    from postproc.parse import read_program
    from postproc.regen import RegenSettings, RegenStats, process
    from postproc.runs import group_runs
    from postproc.sim import load_profile

    lines = sum(1 for _ in open(path, "rb"))
    items = list(group_runs(read_program(path).items))
    for name in (profiles.split(",") if profiles else ["linuxcnc-2.9", "fanuc-aicc", "gnc62-kmc400u"]):
        st = RegenStats()
        c0 = time.process_time()
        for _ in process(items, RegenSettings(points="corner-aware"), load_profile(name), st):
            pass
        cpu = time.process_time() - c0
        print(f"{path.name} {lines} lines {name}: {cpu:.2f} s CPU = {cpu / lines * 1e5:.2f} s per 100k lines; "
              + st.format())
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="S-curve, 2 corpus programs (where corners matter), a small finishing program")
    ap.add_argument("--linuxcnc", action="store_true", help="also time on the real LinuxCNC 2.9 planner")
    ap.add_argument("--profiles", help="comma-separated profile names (default: all shipped + linuxcnc-2.9@ref)")
    ap.add_argument("--cases", help="comma-separated case-name substrings to run")
    ap.add_argument("--json", type=Path)
    ap.add_argument("--write-finishing", nargs=2, metavar=("LINES", "OUT"))
    ap.add_argument("--time-regen", type=Path, metavar="PROGRAM",
                    help="CPU time of postproc.regen.process (corner-aware) per 100k lines of PROGRAM")
    args = ap.parse_args(argv)
    if args.time_regen:
        return time_regen(args.time_regen, args.profiles)
    if args.write_finishing:
        lines, out = int(args.write_finishing[0]), Path(args.write_finishing[1])
        out.write_text(finishing_program(max(1, lines // 401)))
        print(f"wrote {out}")
        return 0

    from postproc.parse import read_program, read_text
    from postproc.runs import group_runs
    from postproc.sim import load_profile
    from postproc.sim.profiles import builtin_names

    names = args.profiles.split(",") if args.profiles else builtin_names()
    profiles = []
    for n in names:
        if n.endswith("@ref"):
            p = load_profile(n[:-4], REF_OVERRIDES)
            from dataclasses import replace
            profiles.append(replace(p, name=n))
        else:
            profiles.append(load_profile(n))
    cases = [("S-curve F5000", s_curve_program(5000)), ("S-curve F15000", s_curve_program(15000))]
    corpus = three_axis_corpus()
    if args.quick:
        corpus = [p for p in corpus if p.name in QUICK_CORPUS]
    cases += [(p.name, p) for p in corpus]
    cases.append(("finishing 3D (generated)", finishing_program(8 if args.quick else 60)))
    if args.cases:
        keys = args.cases.split(",")
        cases = [c for c in cases if any(k in c[0] for k in keys)]
    rows = []
    with tempfile.TemporaryDirectory(prefix="repost-quality-") as tmp:
        tmpd = Path(tmp)
        tmpd.chmod(0o755)
        for name, src in cases:
            prog = read_program(src) if isinstance(src, Path) else read_text(src, file=name)
            items = list(group_runs(prog.items))
            for prof in profiles:
                row = evaluate(name, items, prof, linuxcnc=args.linuxcnc, tmp=tmpd)
                print_row(row)
                sys.stdout.flush()
                rows.append(row)
    bad = check_targets(rows)
    print()
    print("targets (predicted times):", "all met" if not bad else f"{len(bad)} missed")
    for b in bad:
        print("  " + b)
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
