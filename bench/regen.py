"""The regeneration stage alone, in-process: CPU time, counts and a hash of the output.

    python bench/regen.py [FILE] [--dialect fanuc] [--tolerance 0.01] [--json OUT]

Reads and groups ``FILE`` (default: the bear relief raster of the corpus) first,
then times ``postproc.regen.process`` with ``--points corner-aware`` at
``--tolerance`` (what ``repost FILE --dialect D --points corner-aware
--cl-tolerance E`` regenerates) on the dialect's default machine profile, with no
regeneration cache.  CPU time (``time.process_time``) is the figure to compare on a
shared machine; the BLAKE2b hash of every regenerated run's points says whether two
trees (``PYTHONPATH=OTHER_TREE python bench/regen.py``) give the same output.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
BEAR = HERE.parent.parent / "shared" / "corpus" / "gcode_cam" / "camotics_example_bear_3d_raster.nc"


def main(argv: list[str] | None = None) -> int:
    import numpy as np

    from postproc.model import Run
    from postproc.parse import read_program
    from postproc.pipeline import load_machine
    from postproc.regen import RegenSettings, RegenStats, process
    from postproc.runs import group_runs

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("file", nargs="?", default=str(BEAR))
    ap.add_argument("--dialect", default="fanuc")
    ap.add_argument("--tolerance", type=float, default=0.01)
    ap.add_argument("--json")
    a = ap.parse_args(argv)
    profile = load_machine(None, (), dialect=a.dialect, needed=True)
    items = list(group_runs(read_program(a.file).items))
    settings = RegenSettings(points="corner-aware", tolerance_mm=a.tolerance)
    stats = RegenStats()
    t0, w0 = time.process_time(), time.perf_counter()
    out = list(process(items, settings, profile, stats))
    cpu, wall = time.process_time() - t0, time.perf_counter() - w0
    h = hashlib.blake2b(digest_size=8)
    for it in out:
        if isinstance(it, Run):
            h.update(np.ascontiguousarray(it.points, dtype=float).tobytes())
    print(f"regeneration of {Path(a.file).name} ({a.dialect}): CPU {cpu:.2f} s, wall {wall:.2f} s, "
          f"output hash {h.hexdigest()}")
    print(stats.format())
    if a.json:
        Path(a.json).write_text(json.dumps({"cpu_s": cpu, "wall_s": wall, "hash": h.hexdigest(),
                                            "stats": stats.as_dict()}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
