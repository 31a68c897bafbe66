"""``repost freecad-install``: make repost a post-processor of FreeCAD's CAM (Path) workbench.

Writes ``repost_post.py`` into FreeCAD's macro folder (FreeCAD lists every
``*_post.py`` found there, ``PathPreferences.searchPathsPost``).  FreeCAD runs
its own Python, not this one, and Debian refuses ``pip install`` into it, so
the file appends to FreeCAD's ``sys.path`` the folders this Python finds
repost and its pure-Python dependencies (geomdl, lark) in, then re-exports
``postproc.integrations.freecad_post``.  The folders are appended, not
prepended: FreeCAD's own numpy and scipy (Debian 12: 1.24 / 1.10, repost's
minimums) are found first.  With ``freecadcmd`` on the PATH the file is then
loaded inside FreeCAD to check it (``--no-check`` skips it).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

HELP = "install repost as a post-processor of FreeCAD's CAM workbench (repost_post.py)"
POST_NAME = "repost_post.py"
MARKER = "# written by `repost freecad-install`"
_CHECK = ("import sys; sys.path.insert(0, {d!r}); import repost_post as m, numpy, scipy; "
          "print('repost post loaded in FreeCAD', sys.version.split()[0], "
          "'numpy', numpy.__version__, 'scipy', scipy.__version__, m.MACHINE_NAME)")


def default_macro_dir() -> Path:
    """FreeCAD's default user macro folder (``FreeCAD.getUserMacroDir()``): ``~/.FreeCAD/Macro``
    where that legacy folder exists, else ``$XDG_DATA_HOME/FreeCAD/Macro``."""
    home = Path(os.environ.get("HOME") or Path.home())
    legacy = home / ".FreeCAD"
    if legacy.is_dir():
        return legacy / "Macro"
    data = Path(os.environ.get("XDG_DATA_HOME") or home / ".local" / "share")
    return data / "FreeCAD" / "Macro"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--macro-dir", metavar="DIR", default=None,
                        help="FreeCAD's macro folder (default: FreeCAD's own default, "
                             "~/.local/share/FreeCAD/Macro or ~/.FreeCAD/Macro)")
    parser.add_argument("--force", action="store_true",
                        help=f"replace a {POST_NAME} that repost did not write")
    parser.add_argument("--no-check", action="store_true",
                        help="do not load the post in freecadcmd to check it")


def search_dirs() -> list[str]:
    """Folders that hold ``postproc`` and its pure-Python dependencies for this Python."""
    import importlib.util

    out: list[str] = []
    for mod in ("postproc", "geomdl", "lark", "rich", "jinja2", "markupsafe"):
        spec = importlib.util.find_spec(mod)
        if spec is None or not spec.origin:
            continue
        d = str(Path(spec.origin).resolve().parent.parent)
        if d not in out:
            out.append(d)
    return out


def post_text(dirs: list[str]) -> str:
    """The ``repost_post.py`` FreeCAD loads.  ``export`` puts the folders on
    ``sys.path`` again at every call: ``PathPostProcessor.load`` imports a post
    with a temporary ``sys.path`` and then restores the old list."""
    return (f'"""repost post-processor for FreeCAD\'s CAM workbench.\n\n{MARKER}; run it again after\n'
            'moving or upgrading repost.  See postproc/integrations/freecad_post.py."""\n'
            f"{MARKER}\nimport sys\n\n"
            f"REPOST_DIRS = {dirs!r}\n\n\n"
            "def _on_path():\n"
            "    for d in REPOST_DIRS:\n"
            "        if d not in sys.path:\n"
            "            sys.path.append(d)   # after FreeCAD's own numpy / scipy\n\n\n"
            "_on_path()\n"
            "from postproc.integrations import freecad_post as _post  # noqa: E402\n"
            "from postproc.integrations.freecad_post import *  # noqa: F401,F403,E402\n\n\n"
            "def export(objectslist, filename, argstring):\n"
            "    _on_path()\n"
            "    return _post.export(objectslist, filename, argstring)\n")


def run(args: argparse.Namespace) -> int:
    macro = Path(args.macro_dir).expanduser() if args.macro_dir else default_macro_dir()
    target = macro / POST_NAME
    if target.exists() and MARKER not in target.read_text(errors="replace") and not args.force:
        print(f"repost: error: {target} exists and was not written by repost "
              "(--force replaces it)", file=sys.stderr)
        return 1
    dirs = search_dirs()
    try:
        macro.mkdir(parents=True, exist_ok=True)
        tmp = target.with_name("." + POST_NAME + ".tmp")
        tmp.write_text(post_text(dirs), encoding="utf-8")
        os.replace(tmp, target)
    except OSError as exc:
        print(f"repost: error: {target}: {exc.strerror}", file=sys.stderr)
        return 1
    print(f"wrote {target}\n"
          f"FreeCAD's Python finds repost through the folders that file appends to sys.path:\n  "
          + "\n  ".join(dirs) +
          "\nThey come after FreeCAD's own packages, so FreeCAD's numpy and scipy are used "
          "(repost needs numpy >= 1.24 and scipy >= 1.10; Debian: apt install python3-numpy "
          "python3-scipy).\nIn FreeCAD: Job > Output > Processor: repost; arguments e.g. "
          "--dialect linuxcnc --points corner-aware (the report view shows repost's summary).")
    if args.no_check:
        return 0
    return _check(macro.absolute())     # the check runs in a temporary folder


def _check(macro: Path) -> int:
    import shutil
    import tempfile

    exe = shutil.which("freecadcmd") or shutil.which("FreeCADCmd")
    if exe is None:
        print("freecadcmd not found: not checked inside FreeCAD")
        return 0
    with tempfile.TemporaryDirectory(prefix="repost-fccheck-") as d:
        script = Path(d) / "check.py"
        script.write_text(_CHECK.format(d=str(macro)) + "\n")
        try:
            r = subprocess.run([exe, str(script)], capture_output=True, text=True, timeout=120,
                               cwd=d, stdin=subprocess.DEVNULL)
        except (OSError, subprocess.TimeoutExpired) as exc:
            print(f"repost: warning: could not run {exe}: {exc}", file=sys.stderr)
            return 0
    line = next((ln for ln in r.stdout.splitlines() if "repost post loaded" in ln), None)
    if line is None:
        print(f"repost: error: FreeCAD could not load {macro / POST_NAME}:\n"
              + (r.stderr or r.stdout)[-2000:], file=sys.stderr)
        return 1
    print(f"checked: {line}")
    return 0
