"""The vectorised exp and cos of the online GP's step (gpnft/kernels/vecmath.py) against libm."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gpnft.kernels import jit, vecmath

pytestmark = pytest.mark.skipif(not jit.enabled(), reason="the compiled kernels are off (numba missing or GPNFT_JIT=0)")
ULP1 = 2.0**-52  # one unit in the last place of 1.0


@jit.kernel
def _exp(a, lo, hi, bits):
    vecmath.exp_block(a, lo, hi, bits)


@jit.kernel
def _cos(a, lo, hi):
    vecmath.cos_block(a, lo, hi)


@jit.kernel
def _libm(a, which):
    for i in range(a.shape[0]):
        a[i] = math.exp(a[i]) if which == 0 else math.cos(a[i])


def _libm_exp(x: np.ndarray) -> np.ndarray:
    a = x.copy()
    _libm.get()(a, 0)
    return a


def _libm_cos(x: np.ndarray) -> np.ndarray:
    a = x.copy()
    _libm.get()(a, 1)
    return a


def _run_exp(x: np.ndarray, lo: int = 0, hi: int | None = None) -> np.ndarray:
    a = x.copy()
    hi = len(a) if hi is None else hi
    _exp.get()(a, lo, hi, np.zeros(max(hi - lo, 1), dtype=np.int64))
    return a


def _run_cos(x: np.ndarray, lo: int = 0, hi: int | None = None) -> np.ndarray:
    a = x.copy()
    _cos.get()(a, lo, len(a) if hi is None else hi)
    return a


@pytest.mark.parametrize("span", [1.0, 40.0, 699.0])
def test_exp_within_one_ulp_of_libm(span):
    x = np.random.default_rng(1).uniform(-span, span, 200_000)
    ref = _libm_exp(x)
    rel = np.abs(_run_exp(x) - ref) / ref
    assert rel.max() <= 1.5 * ULP1  # measured 1.0 ulp (rounding of 2^k p and of p itself)


@pytest.mark.parametrize("span", [math.pi, 100.0, 0.999e5])
def test_cos_within_one_ulp_of_libm(span):
    x = np.random.default_rng(2).uniform(-span, span, 200_000)
    x[:4] = [0.0, math.pi / 2, -math.pi, 3 * math.pi / 4]  # the quadrant boundaries' neighbourhood
    ref = _libm_cos(x)
    assert np.abs(_run_cos(x) - ref).max() <= ULP1  # measured 0.5 ulp of 1


def test_exp_and_cos_at_the_quadrant_and_ln2_multiples():
    """Arguments where the reduction's integer changes (k ln 2 / 2, n pi / 4) and their neighbours."""
    k = np.arange(-40, 41)
    x = np.concatenate([k * math.log(2) / 2, np.nextafter(k * math.log(2) / 2, np.inf)])
    ref = _libm_exp(x)
    assert (np.abs(_run_exp(x) - ref) / ref).max() <= 1.5 * ULP1
    y = np.concatenate([k * math.pi / 4, np.nextafter(k * math.pi / 4, -np.inf)])
    assert np.abs(_run_cos(y) - _libm_cos(y)).max() <= ULP1


def test_out_of_range_values_send_the_block_to_libm():
    """NaN, ±inf, overflow, underflow and huge cos arguments: libm's answer for every element of the block."""
    x = np.array([0.5, np.nan, np.inf, -np.inf, 710.0, -746.0, -700.5, 3.0])
    np.testing.assert_array_equal(_run_exp(x), _libm_exp(x))
    assert _run_exp(x)[4] == np.inf and _run_exp(x)[5] == 0.0
    assert np.isnan(_run_exp(x)[1])
    y = np.array([0.5, 1e5, -3e7, 1e300, 2.0, np.inf, np.nan])
    np.testing.assert_array_equal(_run_cos(y), _libm_cos(y))
    assert np.isnan(_run_cos(y)[5:]).all()


def test_exp_is_zero_below_exp_zero_and_libm_above():
    """Far from every inducing point (log-kernels below -708.4) the fast path stays and gives exactly 0,
    where libm gives subnormal numbers below 2.23e-308; -inf gives 0 as libm does."""
    x = np.array([-2.0, -707.9, -708.39, -708.4, -708.41, -720.0, -745.5, -1e6, -np.inf, 1.5])
    got, ref = _run_exp(x), _libm_exp(x)
    below = x <= vecmath.EXP_ZERO
    np.testing.assert_array_equal(got[below], 0.0)
    assert np.all(ref[below] < 2.2250738585072014e-308)
    assert np.all(np.abs(got[~below] - ref[~below]) <= 1.5 * ULP1 * ref[~below])


def test_only_the_block_changes():
    x = np.random.default_rng(3).uniform(-3, 3, 50)
    a, c = _run_exp(x, 10, 30), _run_cos(x, 17, 41)
    np.testing.assert_array_equal(a[:10], x[:10])
    np.testing.assert_array_equal(a[30:], x[30:])
    np.testing.assert_array_equal(c[:17], x[:17])
    np.testing.assert_array_equal(c[41:], x[41:])
    assert np.abs(a[10:30] - np.exp(x[10:30])).max() <= 4 * ULP1 * np.exp(3)
    assert np.abs(c[17:41] - np.cos(x[17:41])).max() <= 2 * ULP1
