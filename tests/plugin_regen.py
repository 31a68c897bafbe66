"""The test plugins of tests/plugins_regen, registered like any installed package.

``tests/plugins_regen`` holds the ``.dist-info`` of a package ``repost-regen-plugins``
whose ``entry_points.txt`` registers ``tests/plugin_corner_models.py``
(``repost.corner_models.v1``) and ``tests/plugin_objectives.py``
(``repost.objectives.v1``).  :func:`regen_plugins` puts the folder on ``sys.path``
and rebuilds the registries, so ``importlib.metadata`` lists the entry points
exactly as it would for a pip-installed package; :func:`plugin_env` is the
environment of a ``repost`` child process that sees them.
"""

from __future__ import annotations

import contextlib
import os
import sys
from pathlib import Path
from types import SimpleNamespace

HERE = Path(__file__).resolve().parent
PLUGINS = HERE / "plugins_regen"


def reset() -> None:
    """Forget the listed entry points (the next use lists them again)."""
    from postproc.regen import objectives
    from postproc.sim import corner_models

    for fn in (corner_models.registry, corner_models.get_model, objectives.registry,
               objectives.objective_for):
        fn.cache_clear()


@contextlib.contextmanager
def regen_plugins():
    """The test plugins registered while the block runs."""
    added = str(PLUGINS) not in sys.path
    if added:
        sys.path.insert(0, str(PLUGINS))
    reset()
    try:
        yield
    finally:
        if added:
            sys.path.remove(str(PLUGINS))
        reset()


def plugin_env() -> dict:
    """``os.environ`` with the plugins and their modules on ``PYTHONPATH``."""
    path = os.pathsep.join([str(PLUGINS), str(HERE), os.environ.get("PYTHONPATH", "")])
    return dict(os.environ, PYTHONPATH=path.rstrip(os.pathsep))


class FakeEntryPoint:
    """An entry point of package ``dist`` whose ``load()`` gives ``target`` (or raises it)."""

    def __init__(self, name: str, value: str, dist: str, target):
        self.name, self.value, self.dist, self._target = name, value, SimpleNamespace(name=dist), target

    def load(self):
        if isinstance(self._target, Exception):
            raise self._target
        return self._target
