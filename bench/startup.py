"""Start-up time of the command line: ``repost --help`` and ``repost --help-post``.

    python bench/startup.py [-n 21] [--baseline DIR]

Each figure is the median (and the minimum) wall time of ``n`` fresh interpreters running
``postproc.cli.main([...])`` (what the ``repost`` console script runs), the
tree under test first on ``sys.path``.  ``--baseline DIR`` times a second
checkout (e.g. ``git archive main | tar -x -C DIR``) in the same run,
interleaved run by run so machine load hits both alike, and prints the ratio.
``--help`` lists the commands only; ``--help-post`` also builds the post
command's parser, i.e. every option derived from the settings schema.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CASES = (("repost --help", ["--help"]), ("repost --help-post", ["--help-post"]))
_CODE = ("import sys; sys.path.insert(0, {tree!r}); import postproc; "
         "assert postproc.__file__.startswith({tree!r}), postproc.__file__; "
         "from postproc.cli import main; main({argv!r})")


def _once(tree: str, argv: list[str]) -> float:
    env = {**os.environ, "PYTHONPATH": tree}
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", _CODE.format(tree=tree, argv=argv)], cwd=tree,
                   env=env, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def measure(trees: dict[str, str], n: int) -> dict[tuple[str, str], list[float]]:
    """Seconds of each run per (tree label, case), runs interleaved across trees."""
    times: dict[tuple[str, str], list[float]] = {}
    for label, tree in trees.items():           # warm the file cache and .pyc files
        for _, argv in CASES:
            _once(tree, argv)
    for _ in range(n):
        for case, argv in CASES:
            for label, tree in trees.items():
                times.setdefault((label, case), []).append(_once(tree, argv))
    return times


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("-n", type=int, default=21, help="runs per figure (median)")
    ap.add_argument("--baseline", metavar="DIR", help="a second checkout to compare with")
    args = ap.parse_args()
    trees = {"this": ROOT}
    if args.baseline:
        trees["baseline"] = os.path.abspath(args.baseline)
    times = measure(trees, args.n)
    med = {k: statistics.median(v) for k, v in times.items()}
    low = {k: min(v) for k, v in times.items()}
    print(f"median (min) of {args.n} runs, {sys.executable}")
    for case, _ in CASES:
        this = ("this", case)
        row = f"{case:<20} this {med[this] * 1e3:7.1f} ({low[this] * 1e3:6.1f}) ms"
        if args.baseline:
            base = ("baseline", case)
            row += (f"   baseline {med[base] * 1e3:7.1f} ({low[base] * 1e3:6.1f}) ms"
                    f"   ratio {med[this] / med[base]:.3f} ({low[this] / low[base]:.3f})")
        print(row)
    return 0


if __name__ == "__main__":
    sys.exit(main())
