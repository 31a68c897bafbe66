"""What the prediction after a post costs: ``python bench/predict.py [--baseline DIR]``.

Issue 16: "the prediction after a post reuses the simulation ... so it adds little
wall time".  Each case runs the real command line (``python -m postproc.cli``) with and
without ``--no-predict``, alternating, ``--repeat`` times (default 3), in the same run,
with ``REPOST_CACHE=off``; the figure is the ratio of the median wall times
predicted / ``--no-predict`` (1.00: the prediction is free).  ``--baseline DIR`` runs
the same commands from another checkout (e.g. ``git archive`` of an older commit)
alternating with this one, for a before / after in one run.

Cases: the bear raster (``camotics_example_bear_3d_raster.nc``, fanuc, ``--points
original``) and the batch of the 11 G-code corpus programs (fanuc, ``--jobs 2``).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
CORPUS = REPO.parent / "shared" / "corpus"
BEAR = CORPUS / "gcode_cam" / "camotics_example_bear_3d_raster.nc"


def cases(out: Path) -> dict[str, list[str]]:
    gcode = sorted(str(p) for sub in ("gcode_cam", "linuxcnc", "fanuc")
                   for p in (CORPUS / sub).iterdir())
    return {"bear": [str(BEAR), "--dialect", "fanuc", "-o", str(out / "bear.nc"), "--force"],
            "batch11": [*gcode, "--dialect", "fanuc", "--jobs", "2", "-o", str(out / "b"),
                        "--force"]}


def wall_s(tree: Path, args: list[str]) -> float:
    env = dict(os.environ, REPOST_CACHE="off", PYTHONPATH=str(tree))
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "postproc.cli", *args], cwd=tree, env=env,
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--baseline", type=Path, default=None,
                    help="another checkout to run alternately (before / after)")
    args = ap.parse_args(argv)
    if not BEAR.is_file():
        print(f"corpus not found at {CORPUS}", file=sys.stderr)
        return 2
    trees = {"this": REPO} | ({"baseline": args.baseline} if args.baseline else {})
    with tempfile.TemporaryDirectory() as tmp:
        runs: dict[tuple[str, str, str], list[float]] = {}
        for name, cmd in cases(Path(tmp)).items():
            for _ in range(args.repeat):
                for label, tree in trees.items():
                    for mode, extra in (("predict", []), ("no-predict", ["--no-predict"])):
                        runs.setdefault((name, label, mode), []).append(wall_s(tree, cmd + extra))
    print(f"{'case':<9} {'tree':<9} {'predict s':>10} {'--no-predict s':>15} {'ratio':>6}")
    for name in cases(Path(".")):
        for label in trees:
            p = statistics.median(runs[(name, label, "predict")])
            n = statistics.median(runs[(name, label, "no-predict")])
            print(f"{name:<9} {label:<9} {p:>10.2f} {n:>15.2f} {p / n:>6.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
