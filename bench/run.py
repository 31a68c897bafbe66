"""Run every benchmark side by side and check the targets as same-run ratios.

    python bench/run.py [--quick] [--linuxcnc]

Runs, each in its own child process on the same machine in the same run:

* ``bench/parse.py``   reader throughput: repost vs pygcode vs gcodeparser vs a bare regex;
* ``bench/post.py``    full post throughput and peak RSS (``--points original`` and
  ``corner-aware``, ``--jobs 1`` and ``2``; 1M and 4M lines, or 200k in ``--quick``);
* ``bench/sim.py``     motion-model simulation speed (1M segments, 200k in ``--quick``);
* ``bench/quality.py`` the regeneration quality table (``--quick`` subset);
* ``bench/corpus.py``  regeneration speed on real CAM programs: the bear relief raster
  corner-aware against ``--points original``, and a corner-aware batch of the 11
  G-code corpus programs with ``--jobs 2`` (regeneration cache empty at the start).

Writes ``bench/results/<date>.json`` (every child's data) and
``bench/results/<date>.md`` (the tables and the target verdicts).  Targets are
ratios or bounds measured in this run, never absolute times from another
machine or day:

* reader >= 10x pygcode and >= 3x gcodeparser;
* pass-through post (``--points original``) >= 300k lines/s (checked on wall time
  and on the child's CPU time: the machine is shared);
* full corner-aware post of 1M lines <= 8 s with ``--jobs 2`` (and <= 20 s with
  ``--jobs 1``, the earlier target);
* RSS(4M lines) <= 1.2 x RSS(1M lines);
* corner-aware post of the bear raster <= 10 x its ``--points original`` post time;
* corner-aware batch of the 11 G-code corpus programs with ``--jobs 2`` <= 30 s.

``--quick`` posts 200k lines with ``--jobs 1``: the 1M-line targets are printed
as "not judged" there.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"


def _child(script: str, args: list[str], out_json: Path, timeout_s: float) -> tuple[dict | list | None, str, float]:
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, str(HERE / script), *args, "--json", str(out_json)],
                          capture_output=True, text=True, timeout=timeout_s)
    dt = time.perf_counter() - t0
    text = proc.stdout + (("\n" + proc.stderr) if proc.returncode else "")
    data = json.loads(out_json.read_text()) if out_json.exists() else None
    return data, text, dt


def corpus_targets(corpus: dict | None) -> list[tuple[str, bool | None, str]]:
    """The issue-16 rows from ``bench/corpus.py``."""
    rows: list[tuple[str, bool | None, str]] = []
    if not corpus:
        return rows
    o, c = corpus.get("bear original"), corpus.get("bear corner-aware")
    if o and c and o.get("post_s") and c.get("post_s"):
        r = c["post_s"] / o["post_s"]
        rows.append(("bear corner-aware post <= 10x its --points original post", r <= 10.0,
                     f"{r:.1f}x ({c['post_s']:.2f} s / {o['post_s']:.2f} s; predicted "
                     f"{c.get('predicted_out_s')} s)"))
    e = corpus.get("bear corner-aware --cl-tolerance 0.01")
    if o and e and o.get("post_s") and e.get("post_s"):
        r = e["post_s"] / o["post_s"]
        rows.append(("bear corner-aware --cl-tolerance (regeneration, no budget pilot) <= 10x",
                     r <= 10.0, f"{r:.1f}x ({e['post_s']:.2f} s / {o['post_s']:.2f} s; predicted "
                                f"{e.get('predicted_out_s')} s)"))
    if o and e and o.get("cpu_s") and e.get("cpu_s"):
        # the same ratio on CPU time (user + system of the whole command and its children):
        # on a shared machine the summary line's wall time carries the other load
        r = e["cpu_s"] / o["cpu_s"]
        rows.append(("bear corner-aware --cl-tolerance, whole command CPU <= 10x --points original",
                     r <= 10.0, f"{r:.1f}x ({e['cpu_s']:.2f} s / {o['cpu_s']:.2f} s CPU)"))
    batch = [v for k, v in corpus.items() if k.startswith("batch of")]
    if batch:
        b = batch[0]
        rows.append(("corner-aware batch of the G-code corpus, --jobs 2 <= 30 s",
                     b["wall_s"] <= 30.0 and b["status"] == 0,
                     f"{b['wall_s']:.1f} s wall, {b['cpu_s']:.1f} s CPU"))
    return rows


def targets(parse: dict | None, post: list | None) -> list[tuple[str, bool | None, str]]:
    """(target, met?, measured) rows; None where the figure was not measured."""
    rows: list[tuple[str, bool | None, str]] = []
    if parse:
        rp = parse["repost"]["lines_per_s"]
        for peer, want in (("pygcode", 10.0), ("gcodeparser", 3.0)):
            r = rp / parse[peer]["lines_per_s"]
            rows.append((f"reader >= {want:g}x {peer}", r >= want, f"{r:.1f}x"))
    if post:
        ok = [r for r in post if r["status"] == 0]
        orig = [r for r in ok if r["points"] == "original"]
        if orig:
            best = max(r["lines_per_s"] for r in orig)
            cpu = max((r.get("lines_per_cpu_s") or 0.0) for r in orig)
            # a throughput target: judged on >= 1M lines, where the ~0.7 s start-up
            # (interpreter, imports, the verification child) is not a third of the time
            big = max(r["lines"] for r in orig) >= 1_000_000
            note = "" if big else " (quick: 200k lines incl. start-up; not judged)"
            rows.append(("pass-through post >= 300k lines/s (wall)", (best >= 300_000) if big else None,
                         f"{best:,.0f} lines/s{note}"))
            if cpu:
                rows.append(("pass-through post >= 300k lines/s (CPU time, both processes)",
                             (cpu >= 300_000) if big else None, f"{cpu:,.0f} lines/s{note}"))
        ca = [r for r in ok if r["points"] == "corner-aware" and r["lines"] == 1_000_000]
        if ca:
            best = min(r["wall_s"] for r in ca)
            rows.append(("corner-aware post of 1M lines <= 20 s", best <= 20.0, f"{best:.1f} s"))
        ca2 = [r for r in ca if r["jobs"] == 2]
        rows.append(("corner-aware post of 1M lines, --jobs 2 <= 8 s",
                     (min(r["wall_s"] for r in ca2) <= 8.0) if ca2 else None,
                     f"{min(r['wall_s'] for r in ca2):.1f} s" if ca2 else "not measured (quick: 200k lines, --jobs 1)"))
        sizes = sorted({r["lines"] for r in ok})
        if 1_000_000 in sizes and 4_000_000 in sizes:
            for mode in ("original", "corner-aware"):
                a = [r for r in ok if r["lines"] == 1_000_000 and r["points"] == mode and r["jobs"] == 1]
                b = [r for r in ok if r["lines"] == 4_000_000 and r["points"] == mode and r["jobs"] == 1]
                if a and b:
                    q = b[0]["peak_rss_mib"] / a[0]["peak_rss_mib"]
                    rows.append((f"RSS(4M)/RSS(1M) <= 1.2 ({mode})", q <= 1.2, f"{q:.2f}"))
        failed = [r for r in post if r["status"] != 0]
        if failed:
            rows.append(("every post run succeeded", False, f"{len(failed)} failed"))
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="smaller inputs; about two minutes")
    ap.add_argument("--linuxcnc", action="store_true", help="quality table with real LinuxCNC times")
    ap.add_argument("--only", help="comma-separated subset of parse,post,sim,quality,corpus")
    a = ap.parse_args(argv)
    q = a.quick
    plan = {
        "parse": ("parse.py", ["--lines", "200000" if q else "1000000",
                               "--prefix", "20000" if q else "100000"], 900),
        "post": ("post.py", ["--sizes", "200000" if q else "1000000,4000000",
                             "--points", "original,corner-aware", "--jobs", "1" if q else "1,2"], 3600),
        "sim": ("sim.py", ["--segments", "200000" if q else "1000000"], 900),
        "quality": ("quality.py", (["--quick"] if q else []) + (["--linuxcnc"] if a.linuxcnc else []), 3600),
        "corpus": ("corpus.py", [], 3600),
    }
    only = set(a.only.split(",")) if a.only else set(plan)
    stamp = _dt.datetime.now().strftime("%Y-%m-%d")
    RESULTS.mkdir(exist_ok=True)
    data: dict[str, object] = {"date": stamp, "quick": q, "python": sys.version.split()[0]}
    md = [f"# repost benchmarks {stamp}{' (quick)' if q else ''}", ""]
    with tempfile.TemporaryDirectory() as tmp:
        for name, (script, args, limit) in plan.items():
            if name not in only:
                continue
            print(f"== {name}: python bench/{script} {' '.join(args)}", flush=True)
            try:
                res, text, dt = _child(script, args, Path(tmp) / f"{name}.json", limit)
            except subprocess.TimeoutExpired:
                res, text, dt = None, f"timed out after {limit} s", float(limit)
            print(text, flush=True)
            data[name] = res
            md += [f"## {name} ({dt:.0f} s)", "", "```", text.strip(), "```", ""]
    verdicts = targets(data.get("parse"), data.get("post"))  # type: ignore[arg-type]
    verdicts += corpus_targets(data.get("corpus"))  # type: ignore[arg-type]
    data["targets"] = [{"target": t, "met": m, "measured": v} for t, m, v in verdicts]
    md += ["## Targets", "", "| target | measured | met |", "| --- | --- | --- |"]
    md += [f"| {t} | {v} | {'yes' if m else 'NO' if m is False else '-'} |" for t, m, v in verdicts]
    out_json = RESULTS / f"{stamp}{'-quick' if q else ''}.json"
    out_json.write_text(json.dumps(data, indent=1, default=str))
    out_json.with_suffix(".md").write_text("\n".join(md) + "\n")
    print("\n".join(md[md.index("## Targets"):]))
    print(f"\nwrote {out_json} and {out_json.with_suffix('.md')}")
    return 0 if all(m is not False for _, m, _ in verdicts) else 1


if __name__ == "__main__":
    sys.exit(main())
