"""One BLAS thread for the whole process: what the CLI and the benchmarks run with.

A control loop's products are small (tens to a few thousand elements), so a BLAS thread pool buys
nothing inside it; worse, once earlier work (an exact GP's factorisation, a sparse model's setup)
has woken OpenBLAS's pool, its threads spin on the other core for a long time after, and on a
2-core machine slowed the online GP loop by up to 1.6x (docs/gp-speed.md). Training already runs
each output on one thread (gpnft/gp/exact.py), studies too (gpnft/studies/engine.py).
"""

from __future__ import annotations


def one_blas_thread() -> None:
    """Limit every BLAS loaded now (NumPy's and SciPy's OpenBLAS, which numba's kernels call) to one thread."""
    import scipy.linalg  # noqa: F401  (loads SciPy's BLAS, so the limit reaches it too)
    from threadpoolctl import threadpool_limits

    threadpool_limits(limits=1, user_api="blas")
