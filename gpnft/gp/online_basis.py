"""The online GP's random Fourier basis (gpnft/gp/online.py): D features phi(x) = cos(Omega z + beta)
shared by every output, z the standardised inputs.

Omega's rows are drawn, seeded, from the outputs' RBF spectra in turn (row i from output i mod n:
N(0, diag(l_j^-2)), l_j the length-scales of output j), so the implied kernel of the online part is
the mean of the outputs' kernels (Rahimi & Recht 2007; the sparse-spectrum GP of Lazaro-Gredilla
et al. 2010); beta ~ U(0, 2 pi).
"""

from __future__ import annotations

import math

import numpy as np


def spectral_rows(rng: np.random.Generator, D: int, length_scales: np.ndarray) -> np.ndarray:
    """Omega (D, F): row i ~ N(0, diag(l_{i mod n}^-2)) for length-scales (n, F)."""
    omega = rng.standard_normal((D, length_scales.shape[1]))
    return omega / length_scales[np.arange(D) % len(length_scales)]


def draw_basis(seed: int, D: int, length_scales: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Omega (D, F) and beta (D,), in that order from one generator seeded by ``seed``."""
    rng = np.random.default_rng(seed)
    omega = spectral_rows(rng, D, length_scales)
    return omega, rng.uniform(0.0, 2.0 * math.pi, D)


def fourier_rows(omega: np.ndarray, beta: np.ndarray, x_std: np.ndarray) -> np.ndarray:
    """The Fourier arguments Omega (x - x_mean) / x_std + beta as rows (D, 2F + 1) on u = [x - x_mean, (x - x_mean)^2, 1]."""
    D, F = omega.shape
    rows = np.zeros((D, 2 * F + 1))
    rows[:, :F] = omega / x_std
    rows[:, 2 * F] = beta
    return rows
