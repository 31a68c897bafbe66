"""Optional compilation of numeric kernels with numba (``pip install repost[fast]``).

A kernel is written once as plain loops over numpy arrays and wrapped with
:func:`kernel`.  ``kernel(fn).get()`` is ``numba.njit(cache=True)(fn)`` when numba
can be imported and compilation is on, else ``None``: the caller then runs its
pure-numpy code, which computes the same floating-point operations in the same
order (so both paths give the same output; tests/test_fit_kernels.py runs both).
numba is imported on the first ``get()`` only, so a pass-through post never pays
for it.  ``REPOST_NUMBA=0`` in the environment, or :func:`use` (tests), turns
compilation off.  Compiled code is cached on disk by numba (``cache=True``: the
package's ``__pycache__``, or numba's user cache when that is not writable).
"""

from __future__ import annotations

import contextlib
import os
from typing import Callable, Iterator

import numpy as np

_state: dict[str, object] = {"numba": None, "on": None, "env": None}


def env_enabled(environ=os.environ) -> bool:
    """False when ``REPOST_NUMBA`` is 0 / false / no / off."""
    return environ.get("REPOST_NUMBA", "1").strip().lower() not in ("0", "false", "no", "off")


def _numba():
    """The numba module, or False when it cannot be imported (checked once)."""
    if _state["numba"] is None:
        try:
            import numba
            _state["numba"] = numba
        except Exception:          # ImportError, or a broken llvmlite install
            _state["numba"] = False
    return _state["numba"]


def enabled() -> bool:
    """True when kernels are compiled (numba importable and not turned off)."""
    on = _state["on"]
    if on is None:
        if _state["env"] is None:            # read once: kernels are looked up per call
            _state["env"] = env_enabled()
        on = _state["env"]
    return bool(on) and bool(_numba())


@contextlib.contextmanager
def use(on: bool) -> Iterator[None]:
    """Force compilation on or off inside the block (tests compare both paths)."""
    old = _state["on"]
    _state["on"] = on
    try:
        yield
    finally:
        _state["on"] = old


class kernel:
    """A loop kernel compiled on first use (see module docstring).  ``uses``: other
    kernels it calls by their function's name (compiled first; inside the compiled
    kernel the name is the compiled callee, so one loop body serves both)."""

    def __init__(self, fn: Callable, uses: tuple["kernel", ...] = ()) -> None:
        self.fn = fn
        self.uses = uses
        self._compiled: Callable | None = None
        self.__doc__ = fn.__doc__

    def get_if_loaded(self) -> Callable | None:
        """:meth:`get` only when numba is already imported (by a regeneration): for kernels
        also on paths a pass-through post runs (the motion model), which must not pay
        numba's import for them."""
        return self.get() if _state["numba"] else None

    def get(self) -> Callable | None:
        if not enabled():
            return None
        if self._compiled is None:
            fn = self.fn
            if self.uses:
                import types

                glob = dict(fn.__globals__)
                glob.update({k.fn.__name__: k.get() for k in self.uses})
                fn = types.FunctionType(fn.__code__, glob, fn.__name__, fn.__defaults__,
                                        fn.__closure__)
                fn.__qualname__ = self.fn.__qualname__
                fn.__module__ = self.fn.__module__
            self._compiled = _numba().njit(cache=True, nogil=True)(fn)
        return self._compiled


def clip(a, lo, hi):
    """``np.clip`` without its Python-level dispatch (the same values: min(max(a, lo), hi))."""
    return np.minimum(np.maximum(a, lo), hi)
