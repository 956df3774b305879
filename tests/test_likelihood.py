"""The likelihood training maximises (gpnft/gp/likelihood.py) against scikit-learn's and finite differences."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from sklearn.gaussian_process import GaussianProcessRegressor

from gpnft.gp.kernels import sklearn_kernel
from gpnft.gp.likelihood import SquaredDifferences, fast_regressor_class, log_marginal_likelihood


def _data(N=120, F=4, seed=0):
    rng = np.random.default_rng(seed)
    X = rng.standard_normal((N, F))
    y = np.sin(2.0 * X[:, 0]) + 0.5 * X[:, 1] ** 2 - 0.3 * X[:, 2] + 0.01 * rng.standard_normal(N)
    return X, (y - y.mean()) / y.std()


def _thetas(F, ard, rng):
    k = sklearn_kernel(F, ard, 1e-6)
    lo, hi = k.bounds[:, 0], k.bounds[:, 1]
    yield k.theta  # the optimiser's start
    for _ in range(4):  # well inside the bounds (the far corners make K singular for both)
        yield lo + (hi - lo) * rng.uniform(0.3, 0.6, len(lo))


@pytest.mark.parametrize("ard", [True, False])
def test_value_and_gradient_equal_scikit_learns(ard):
    X, y = _data()
    gpr = GaussianProcessRegressor(kernel=sklearn_kernel(X.shape[1], ard, 1e-6)).fit(X, y)
    pairs = SquaredDifferences(X)
    rng = np.random.default_rng(1)
    for theta in _thetas(X.shape[1], ard, rng):
        ref, ref_grad = gpr.log_marginal_likelihood(theta, eval_gradient=True)
        lml, grad = log_marginal_likelihood(theta, pairs, y, gpr.alpha)
        assert lml == pytest.approx(ref, rel=1e-10, abs=1e-8)
        np.testing.assert_allclose(grad, ref_grad, rtol=1e-8, atol=1e-8 * np.abs(ref_grad).max())


def test_gradient_equals_central_differences():
    X, y = _data(N=60, F=3, seed=2)
    pairs = SquaredDifferences(X)
    theta = np.log([1.7, 0.8, 1.3, 2.1, 3e-2])
    _, grad = log_marginal_likelihood(theta, pairs, y, 1e-10)
    h = 1e-6
    for i in range(len(theta)):
        e = np.zeros_like(theta)
        e[i] = h
        fd = (log_marginal_likelihood(theta + e, pairs, y, 1e-10)[0] - log_marginal_likelihood(theta - e, pairs, y, 1e-10)[0]) / (
            2 * h
        )
        assert grad[i] == pytest.approx(fd, rel=1e-6, abs=1e-6)


def test_a_singular_kernel_matrix_is_minus_infinity_as_in_scikit_learn():
    X = np.zeros((5, 2))  # five equal inputs, no noise, no jitter: K_y = c 1 1^T
    y = np.arange(5.0)
    lml, grad = log_marginal_likelihood(np.log([1.0, 1.0, 1.0, 1e-300]), SquaredDifferences(X), y, 0.0)
    assert lml == -np.inf and not grad.any()


@pytest.mark.parametrize("ard,restarts", [(True, 0), (False, 0), (True, 1)])
def test_a_fit_reaches_scikit_learns_optimum(ard, restarts):
    """The same optimiser on the same function: the same optimum (to its tolerance) and the same warnings."""
    X, y = _data(N=150, F=4, seed=3)
    fits = {}
    for name, cls in (("sklearn", GaussianProcessRegressor), ("fast", fast_regressor_class())):
        gpr = cls(kernel=sklearn_kernel(X.shape[1], ard, 1e-6), n_restarts_optimizer=restarts, random_state=7)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            gpr.fit(X, y)
        fits[name] = gpr, sorted(str(w.message) for w in caught)
    (ref, ref_warn), (fast, fast_warn) = fits["sklearn"], fits["fast"]
    assert fast.log_marginal_likelihood_value_ == pytest.approx(ref.log_marginal_likelihood_value_, rel=1e-7)
    np.testing.assert_allclose(fast.kernel_.theta, ref.kernel_.theta, rtol=0, atol=1e-3)
    bounds = [[m for m in w if "close to the specified" in m] for w in (fast_warn, ref_warn)]
    assert bounds[0] == bounds[1]  # the hyperparameters at their bounds (training reports them)
    # (not compared: L-BFGS-B's line search may end "ABNORMAL" near the optimum in either and not the
    # other; it flips with the last bits of the function, even for scikit-learn's own evaluation run
    # with another BLAS thread count; the optimum kept is the same, as asserted above)
    Xq = _data(N=40, F=4, seed=4)[0]
    np.testing.assert_allclose(fast.predict(Xq), ref.predict(Xq), rtol=0, atol=1e-4)


def test_other_calls_are_scikit_learns():
    """Without a gradient, or for a y of several columns, the regressor evaluates scikit-learn's own code."""
    X, y = _data(N=50, F=3, seed=5)
    fast = fast_regressor_class()(kernel=sklearn_kernel(3, True, 1e-6)).fit(X, y)
    ref = GaussianProcessRegressor(kernel=sklearn_kernel(3, True, 1e-6)).fit(X, y)
    theta = ref.kernel_.theta
    assert fast.log_marginal_likelihood(theta) == ref.log_marginal_likelihood(theta)
    Y2 = np.stack([y, -y], axis=1)
    fast2 = fast_regressor_class()(kernel=sklearn_kernel(3, True, 1e-6), optimizer=None).fit(X, Y2)
    ref2 = GaussianProcessRegressor(kernel=sklearn_kernel(3, True, 1e-6), optimizer=None).fit(X, Y2)
    lml, grad = fast2.log_marginal_likelihood(theta, eval_gradient=True)
    ref_lml, ref_grad = ref2.log_marginal_likelihood(theta, eval_gradient=True)
    assert lml == ref_lml and np.array_equal(grad, ref_grad)


def test_a_training_set_too_large_for_the_pair_matrices_is_scikit_learns_own(monkeypatch):
    """Above PAIRS_MAX (F N^2 squared differences) the regressor evaluates scikit-learn's code: bit for bit its fit."""
    import gpnft.gp.likelihood as likelihood

    X, y = _data(N=60, F=3, seed=6)
    monkeypatch.setattr(likelihood, "PAIRS_MAX", X.shape[1] * len(X) ** 2 - 1)
    assert not likelihood.SquaredDifferences.fits(X)
    fast = fast_regressor_class()(kernel=sklearn_kernel(3, True, 1e-6), random_state=0).fit(X, y)
    ref = GaussianProcessRegressor(kernel=sklearn_kernel(3, True, 1e-6), random_state=0).fit(X, y)
    assert not hasattr(fast, "_pairs")
    assert np.array_equal(fast.kernel_.theta, ref.kernel_.theta)
    assert fast.log_marginal_likelihood_value_ == ref.log_marginal_likelihood_value_
