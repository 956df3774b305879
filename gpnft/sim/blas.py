"""One BLAS thread for the whole process: what the CLI and the benchmarks run with.

A control loop's products are small (tens to a few thousand elements), so a BLAS thread pool buys
nothing inside it; worse, once earlier work (an exact GP's factorisation, a sparse model's setup)
has woken OpenBLAS's pool, its threads spin on the other core for a long time after, and on a
2-core machine slowed the online GP loop by up to 1.6x (docs/gp-speed.md). Training already runs
each output's optimisation on one thread (gpnft/gp/exact.py), studies too (gpnft/studies/engine.py).
:func:`blas_pool` gives the pool back for work that is one large factorisation and no loop after
(``gpnft train``: the final model's Cholesky of up to ``gp.max_points`` points).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

_state: dict = {"limit": None}


def one_blas_thread() -> None:
    """Limit every BLAS loaded now (NumPy's and SciPy's OpenBLAS, which numba's kernels call) to one thread."""
    import scipy.linalg  # noqa: F401  (loads SciPy's BLAS, so the limit reaches it too)
    from threadpoolctl import threadpool_limits

    if _state["limit"] is None:
        _state["limit"] = threadpool_limits(limits=1, user_api="blas")


@contextmanager
def blas_pool() -> Iterator[None]:
    """Inside: BLAS with the threads it had before :func:`one_blas_thread` (no change if it was not called)."""
    limit = _state["limit"]
    if limit is None:
        yield
        return
    limit.restore_original_limits()
    _state["limit"] = None
    try:
        yield
    finally:
        one_blas_thread()
