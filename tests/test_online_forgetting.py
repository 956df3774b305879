"""The online GP's forgetting (λ < 1) against batch Bayesian regression computed here.

With forgetting λ the weights of output j follow w_m = w0 + a (w_{m-1} - w0) + η_m,
η_m ~ N(0, (1 - λ) P0), a = √λ, started from their prior N(w0, P0) (docs/theory.md#gp). That
process is stationary: Cov(w_i, w_m) = a^|i-m| P0. The labels are y_m = b + Φ_m·w_m + e,
e ~ N(0, σ²). The posterior of the current weights w_L given all L labels is the Gaussian
conditional of one joint normal, written below in batch (kernel) form, with no recursion:

    Σ_yy = [a^|i-m| Φ_i P0 Φ_mᵀ] + σ² I,   Σ_wy = [a^(L-m) P0 Φ_mᵀ]
    E[w_L | y] = w0 + Σ_wy Σ_yy^-1 (y - b - Φ w0),   Cov = P0 - Σ_wy Σ_yy^-1 Σ_wyᵀ

Old labels count less by a factor a per step: an exponentially weighted Bayesian regression.
"""

import numpy as np
import pytest
from test_gp_fast import feed, model, online_model, synthetic_steps  # noqa: F401 - model is a fixture


def _batch_posterior(ref, raws, H, us, qdds, lam):
    K = len(raws)
    ref._buffers()
    Phi, Y = [], []
    for k in range(K - 1):  # label k: q''_k - H0_k^-1 u_k at step k's input, its q'' slot set to q''_k
        raw = raws[k].copy()
        raw[:2] = qdds[k]
        ref._features(raw)
        Phi.append(ref._Phi.copy())
        Y.append(qdds[k] - np.linalg.solve(H[k], us[k]))
    Phi, Y = np.array(Phi), np.array(Y)
    L = len(Y)
    a = np.sqrt(lam)
    idx = np.arange(L)
    decay = a ** np.abs(idx[:, None] - idx[None, :])
    out = []
    for j in range(Y.shape[1]):
        P0, w0, F = ref.P0[j], ref.w0[j], Phi[:, j]
        Syy = decay * (F @ P0 @ F.T) + ref.noise_std**2 * np.eye(L)
        Swy = (a ** (L - 1 - idx))[None, :] * (P0 @ F.T)
        gain = np.linalg.solve(Syy, Swy.T).T
        out.append((w0 + gain @ (Y[:, j] - ref.b[j] - F @ w0), P0 - gain @ Swy.T))
    return out


@pytest.mark.parametrize("prior", [True, False])
@pytest.mark.parametrize("lam", [0.9, 0.99])
def test_online_forgetting_equals_exponentially_weighted_batch_regression(model, prior, lam):  # noqa: F811
    K = 25
    raws, H, us, qdds = synthetic_steps(K, seed=7)
    gp = online_model(model, forgetting=lam, prior=prior)
    feed(gp, raws, H, us, qdds)
    assert gp.labels == K - 1
    ref = online_model(model, forgetting=lam, prior=prior)
    for j, (w, P) in enumerate(_batch_posterior(ref, raws, H, us, qdds, lam)):
        np.testing.assert_allclose(gp.w[j], w, rtol=1e-7, atol=1e-9)
        np.testing.assert_allclose(gp.P[j], P, rtol=1e-7, atol=1e-10)
    # and forgetting matters: without it the same labels give other weights
    plain = online_model(model, forgetting=1.0, prior=prior)
    feed(plain, raws, H, us, qdds)
    assert np.max(np.abs(plain.w - gp.w)) > 1e-3
