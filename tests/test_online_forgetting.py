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
from test_gp_online import features, feed, labelled, model, online, steps  # noqa: F401 - model is a fixture


def batch_posterior(gp, raws, H, us, qdds, K: int, lam: float, prior: bool) -> tuple[np.ndarray, np.ndarray]:
    """E[w_L | y] (D, n) and Cov (D, D) of the joint-Gaussian conditional above, for the K - 1 labels of the run."""
    X, Y = labelled(raws, H, us, qdds, K)
    Phi = features(gp, X)
    mu0 = gp.prior.predict(X)[0] if prior else np.zeros_like(Y)
    L, a = len(Y), np.sqrt(lam)
    P0 = 2 * 0.7**2 / gp.D * np.eye(gp.D)
    idx = np.arange(L)
    Syy = a ** np.abs(idx[:, None] - idx[None, :]) * (Phi @ P0 @ Phi.T) + 0.05**2 * np.eye(L)
    Swy = (a ** (L - 1 - idx))[None, :] * (P0 @ Phi.T)
    gain = np.linalg.solve(Syy, Swy.T).T
    return gain @ (Y - mu0), P0 - gain @ Swy.T


@pytest.mark.parametrize("prior", [True, False])
@pytest.mark.parametrize("lam", [0.9, 0.99])
def test_online_forgetting_equals_exponentially_weighted_batch_regression(model, prior, lam):  # noqa: F811
    """The shared-feature filter (weights W (D, n), covariance P (D, D), prior N(0, a² I) on the
    residual d - μ_offline) after K steps, against the joint-Gaussian conditional above."""
    K = 25
    raws, H, us, qdds = steps(K, seed=7)
    gp = online(model, forgetting=lam, prior=prior)
    feed(gp, raws, H, us, qdds)
    assert gp.labels == K - 1
    W, P = batch_posterior(gp, raws, H, us, qdds, K, lam, prior)
    np.testing.assert_allclose(gp.W, W, rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(gp.P, P, rtol=1e-7, atol=1e-10)
    # and forgetting matters: without it the same labels give other weights
    plain = online(model, forgetting=1.0, prior=prior)
    feed(plain, raws, H, us, qdds)
    assert np.max(np.abs(plain.W - gp.W)) > 1e-3


def test_online_file_keeps_every_setting_and_refuses_other_formats(model, tmp_path):  # noqa: F811
    """A saved online GP loads with the same settings, label count and predictions (mean and calibrated
    variance); a file of another format is refused with one line."""
    import json

    from gpnft.errors import DataError
    from gpnft.gp.online import ONLINE_FORMAT, load_online, save_online

    raws, H, us, qdds = steps(12, seed=3)
    gp = online(model, forgetting=0.97)
    feed(gp, raws, H, us, qdds)
    path = save_online(gp, tmp_path / "o.npz")
    back = load_online(path)
    assert {k: v for k, v in back.info().items() if k != "source"} == {k: v for k, v in gp.info().items() if k != "source"}
    assert (back.forgetting, back.signal_std, back.noise_std, back.labels) == (0.97, 0.7, 0.05, 11)
    Xq = np.random.default_rng(5).uniform(-1, 1, (10, 7))
    for got, want in zip(back.predict(Xq), gp.predict(Xq), strict=True):  # mean and calibrated variance
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-15)
    with np.load(path, allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    meta = json.loads(str(arrays.pop("meta")))
    np.savez(tmp_path / "other.npz", **arrays, meta=np.array(json.dumps({**meta, "format": "gpnft-gp-sparse/1"})))
    with pytest.raises(DataError) as exc:
        load_online(tmp_path / "other.npz")
    assert str(exc.value) == (
        f"{tmp_path / 'other.npz'}: not a gpnft online GP model (format 'gpnft-gp-sparse/1', expected {ONLINE_FORMAT!r})"
    )


@pytest.mark.parametrize("K", [667, 1200])
@pytest.mark.parametrize("prior", [True, False])
@pytest.mark.parametrize("compiled", [False, True], ids=["numpy", "compiled"])
def test_forgetting_scalars_fold_into_the_arrays_before_they_underflow(model, prior, compiled, K):  # noqa: F811
    """W = W0 + b Wh and P = P0 + alpha Dh carry the forgetting in two scalars (alpha = lam^k, b = lam^(k/2)).
    With lam = 0.5 over 1200 steps they would underflow (0.5^1075 = 0 in float64; below 1e-308 they lose
    digits first): the update's 1/(s alpha) would be inf and W, P NaN. Both paths (gpnft/gp/online.py,
    gpnft/kernels/online_gp.py) fold a scalar into its array once it falls below RESCALE_BELOW, so after
    1199 labels the filter still equals the exponentially weighted batch regression above (the last
    ~100 labels carry it: a^100 < 1e-15). After 666 labels, alpha has just been folded (at labels 333
    and 666) and b one label before (665): a fold that reset a scalar without scaling its array would
    show there (the filter forgets a wrong P within a few hundred labels, so 1199 alone would not)."""
    from gpnft.gp.online import RESCALE_BELOW
    from gpnft.kernels import jit

    if compiled and not jit.enabled():
        pytest.skip("the compiled kernels are off (numba missing or GPNFT_JIT=0)")
    lam = 0.5
    raws, H, us, qdds = steps(K, seed=11)
    gp = online(model, forgetting=lam, prior=prior)
    if compiled:
        feed(gp, raws, H, us, qdds)
        assert gp._compiled is not None
    else:
        with jit.disabled():
            feed(gp, raws, H, us, qdds)
        assert gp._compiled is None
    assert gp.labels == K - 1
    # folded: neither scalar is lam^k (0 by now); each restarted from 1 at its last fold
    assert RESCALE_BELOW * lam <= gp._alpha <= 1.0 and RESCALE_BELOW * np.sqrt(lam) <= gp._b <= 1.0
    W, P = batch_posterior(gp, raws, H, us, qdds, K, lam, prior)
    assert np.all(np.isfinite(gp.W)) and np.all(np.isfinite(gp.P))
    np.testing.assert_allclose(gp.W, W, rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(gp.P, P, rtol=1e-7, atol=1e-10)
