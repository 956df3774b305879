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
from functools import cache
from types import FunctionType

__all__ = ["Kernel", "device", "disabled", "enabled", "kernel", "numba_version"]

_OFF_VALUES = ("0", "off", "false", "no")
_state = {"forced_off": 0}
_DEVICES: list[Callable] = []  # the device functions, as written
_COMPILED_DEVICES: dict[Callable, Callable] = {}  # device function -> its numba dispatcher


@cache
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

            _compile_devices(numba, self.py_func.__globals__)
            self._compiled = numba.njit(cache=True, nogil=True, error_model="numpy")(self.py_func)
        return self._compiled


def kernel(fn: Callable) -> Kernel:
    """Decorator: ``fn`` becomes a :class:`Kernel`."""
    return Kernel(fn)


def device(fn: Callable) -> Callable:
    """Decorator: a helper kernels call (compiled inline with them; plain Python until a kernel compiles)."""
    _DEVICES.append(fn)
    return fn


def _compile_devices(numba, scope: dict) -> None:
    """Every device function compiled, and every module name bound to one (its own module's, the
    kernel's, e.g. an imported helper) rebound to the compiled version, which numba can call."""
    for fn in _DEVICES:
        if fn not in _COMPILED_DEVICES:
            _COMPILED_DEVICES[fn] = numba.njit(inline="always", error_model="numpy")(fn)
    for g in [scope, *(fn.__globals__ for fn in _DEVICES)]:
        for name, value in list(g.items()):
            if isinstance(value, FunctionType) and value in _COMPILED_DEVICES:
                g[name] = _COMPILED_DEVICES[value]
