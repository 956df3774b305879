"""exp and cos over a contiguous block of an array, in place, written so the compiler vectorises them.

libm's exp and cos are one call per element (about 6 ns each here); the online GP's step applies exp to
its prior's log-kernels (n (M + 1) per input) and cos to its Fourier arguments (D per input) every
control step. These loops have no calls and no branches the compiler cannot turn into selects, so LLVM
emits SIMD code for them (AVX-512 here: 8 lanes), about 5x fewer cycles than libm per element.

Both reduce the argument the classical way (Cody & Waite, as fdlibm does) and evaluate a polynomial on
the reduced range; errors are about one unit in the last place (tests/test_vecmath.py measures them
against libm's over wide ranges). exp returns 0 below EXP_ZERO (libm's answers there are the
subnormal numbers below 2.23e-308: a kernel value that far from an inducing point is nothing); an
argument above EXP_FAST, |x| >= COS_FAST for cos, NaN or +inf makes the whole block go through libm
instead, so it gets libm's answer for overflow, NaN and huge arguments.
"""

from __future__ import annotations

import math

import numpy as np

from .jit import device

EXP_FAST = 700.0  # far from overflow (709.78)
EXP_ZERO = -708.4  # exp below it is subnormal (< 2.2251e-308); above it 2^k below is a normal number
COS_FAST = 1.0e5  # n (π/2) with |n| < 2^17 is exact in the three-part π/2 below

_LOG2E = 1.4426950408889634
_LN2_HI = 6.93147180369123816490e-01  # ln 2 in two parts (fdlibm e_exp.c): k * LN2_HI is exact for |k| < 2^11
_LN2_LO = 1.90821492927058770002e-10
# fdlibm e_exp.c: exp(r) = 1 + r + r c / (2 - c) on |r| <= ln2 / 2, c a degree-10 polynomial in r
_P1, _P2, _P3 = 1.66666666666666019037e-01, -2.77777777770155933842e-03, 6.61375632143793436117e-05
_P4, _P5 = -1.65339022054652515390e-06, 4.13813679705723846039e-08

_TWO_OVER_PI = 6.36619772367581382433e-01
_PIO2_1 = 1.57079632673412561417e00  # π/2 in three parts of 33, 33 and 53 bits (fdlibm e_rem_pio2.c)
_PIO2_2 = 6.07710050630396597660e-11
_PIO2_2T = 2.02226624879595063154e-21
# fdlibm k_cos.c / k_sin.c: cos and sin on |r| <= π/4
_C1, _C2, _C3 = 4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05
_C4, _C5, _C6 = -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11
_S1, _S2, _S3 = -1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04
_S4, _S5, _S6 = 2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10


@device
def exp_block(a, lo, hi, bits):
    """a[lo:hi] = exp(a[lo:hi]) in place (a 1-D, contiguous); 0 below EXP_ZERO (where libm's answers are
    subnormal numbers below 2.23e-308). ``bits`` (int64, >= hi - lo) is work memory."""
    a = a[lo:hi]  # indices from 0: no negative-index wraparound in the loops, which would stop vectorising
    fast = True
    for i in range(a.shape[0]):
        fast &= a[i] < EXP_FAST  # False for NaN
    if not fast:
        for i in range(a.shape[0]):
            a[i] = math.exp(a[i])
        return
    scale = bits.view(np.float64)
    for i in range(a.shape[0]):
        x0 = a[i]
        x = x0 if x0 > EXP_ZERO else EXP_ZERO
        k = np.floor(x * _LOG2E + 0.5)
        xh = x - k * _LN2_HI
        xl = k * _LN2_LO
        r = xh - xl
        t = r * r
        c = r - t * (_P1 + t * (_P2 + t * (_P3 + t * (_P4 + t * _P5))))
        a[i] = 1.0 - ((xl - (r * c) / (2.0 - c)) - xh)
        bits[i] = ((np.int64(k) + 1023) << 52) if x0 > EXP_ZERO else 0  # the bits of 2^k, or of +0.0
    for i in range(a.shape[0]):
        a[i] *= scale[i]


@device
def cos_block(a, lo, hi):
    """a[lo:hi] = cos(a[lo:hi]) in place (a 1-D, contiguous)."""
    a = a[lo:hi]
    fast = True
    for i in range(a.shape[0]):
        x = a[i]
        fast &= -COS_FAST < x < COS_FAST
    if not fast:
        for i in range(a.shape[0]):
            a[i] = math.cos(a[i])
        return
    for i in range(a.shape[0]):
        x = a[i]
        n = np.floor(x * _TWO_OVER_PI + 0.5)
        r = ((x - n * _PIO2_1) - n * _PIO2_2) - n * _PIO2_2T  # |r| <= π/4 (and a little)
        z = r * r
        c = z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * _C6)))))
        hz = 0.5 * z
        w = 1.0 - hz
        cr = w + (((1.0 - w) - hz) + z * c)
        sr = r + (z * r) * (_S1 + z * (_S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))))
        q = n - 4.0 * np.floor(n * 0.25)  # the quadrant, 0..3
        v = sr if (q == 1.0 or q == 3.0) else cr
        a[i] = -v if (q == 1.0 or q == 2.0) else v
