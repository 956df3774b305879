"""Compiled per-step kernels (numba): one call where NumPy needs dozens of small ones.

:mod:`gpnft.kernels.jit` decides whether they are used (numba importable, ``GPNFT_JIT`` not 0);
every kernel has the NumPy code it replaces beside it, which runs where numba is absent.
"""
