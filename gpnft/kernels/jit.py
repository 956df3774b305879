"""Whether the compiled kernels run, and how a kernel is compiled.

A :class:`Kernel` wraps a plain Python function written for numba's nopython mode. Its
:meth:`Kernel.get` returns the compiled function (numba imported and the function compiled on the
first call of the process, or loaded from numba's on-disk cache), or None when kernels are off:
numba not importable, ``GPNFT_JIT=0`` in the environment, or inside :func:`disabled`. Callers ask
once, when a run is reset, and keep the NumPy path when they get None, so a run never depends on
the kernels being there. The compiled code follows IEEE arithmetic without fast-math (no
reassociation, no fused multiply-add), with NumPy's error model (1/0 = inf, never an exception).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator
from contextlib import contextmanager

__all__ = ["Kernel", "device", "disabled", "enabled", "kernel", "numba_version"]

_OFF_VALUES = ("0", "off", "false", "no")
_state = {"forced_off": 0}
_DEVICES: dict[str, list[str]] = {}  # module -> names of its device functions


def numba_version() -> str | None:
    """The importable numba's version, or None."""
    try:
        import numba
    except Exception:  # ImportError, or numba refusing this NumPy version
        return None
    return numba.__version__


def enabled() -> bool:
    """True when kernels run: numba importable, GPNFT_JIT not 0/off/false/no, not inside ``disabled()``."""
    if _state["forced_off"] or os.environ.get("GPNFT_JIT", "1").strip().lower() in _OFF_VALUES:
        return False
    return numba_version() is not None


@contextmanager
def disabled() -> Iterator[None]:
    """Runs reset inside this block use the NumPy code (e.g. to compare the two)."""
    _state["forced_off"] += 1
    try:
        yield
    finally:
        _state["forced_off"] -= 1


class Kernel:
    """A function compiled by numba on first use (``cache=True``: once per installation)."""

    def __init__(self, fn: Callable):
        self.py_func = fn
        self.__doc__ = fn.__doc__
        self.__name__ = fn.__name__
        self._compiled = None

    def get(self) -> Callable | None:
        """The compiled function, or None when kernels are off (then use the NumPy path)."""
        if not enabled():
            return None
        if self._compiled is None:
            import numba

            scope = self.py_func.__globals__
            for name in _DEVICES.get(self.py_func.__module__, ()):
                if not isinstance(scope[name], numba.core.dispatcher.Dispatcher):
                    scope[name] = numba.njit(inline="always", error_model="numpy")(scope[name])
            self._compiled = numba.njit(cache=True, nogil=True, error_model="numpy")(self.py_func)
        return self._compiled


def kernel(fn: Callable) -> Kernel:
    """Decorator: ``fn`` becomes a :class:`Kernel`."""
    return Kernel(fn)


def device(fn: Callable) -> Callable:
    """Decorator: a helper the kernels of its module call (compiled inline with them; plain Python before)."""
    _DEVICES.setdefault(fn.__module__, []).append(fn.__name__)
    return fn
