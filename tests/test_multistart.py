"""Multi-start ML-II (gpnft/gp/multistart.py): a constructed likelihood with two optima, the starts in
closed form, the ranking on every fitting point, determinism, and the held-out warning."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.distance import pdist

from gpnft.gp.exact import train_gp
from gpnft.gp.likelihood import SquaredDifferences, log_marginal_likelihood
from gpnft.gp.multistart import (
    POOR_RELATIVE_RMSE,
    StartResult,
    best_index,
    log_evidence,
    median_distance,
    poor_fit_warning,
    start_points,
)


def two_optima(seed: int = 3, N: int = 150):
    """y = sin(2x) + 0.4 sin(12 pi x) + 0.01 noise on x ~ U(-1, 1): one optimum explains the fast
    part as noise (long length-scale, w ~ 0.1), the other fits it (length-scale ~ 0.14 in standardised
    units, w ~ 1e-4). Measured: the default start (l = 1) reaches the first, log ML -53 against 191 on
    120 points."""
    rng = np.random.default_rng(seed)
    x = rng.uniform(-1, 1, N)
    y = np.sin(2 * x) + 0.4 * np.sin(12 * np.pi * x) + 0.01 * rng.standard_normal(N)
    return x[:, None], y[:, None], {"axes": ["j1"], "features": ["q"], "feature_names": ["x"]}


def quiet(*_args):
    pass


def test_one_start_lands_on_the_worse_optimum_and_restarts_find_the_better():
    X, Y, meta = two_optima()
    one = train_gp(X, Y, meta, ard=True, restarts=0, holdout=0.2, fit_points=0, log=quiet)
    many = train_gp(X, Y, meta, ard=True, restarts=4, holdout=0.2, fit_points=0, log=quiet)
    lo, hi = one.outputs[0], many.outputs[0]
    assert lo.log_marginal_likelihood < 0 < hi.log_marginal_likelihood  # two different optima, not round-off
    assert lo.noise > 1e-2 > 1e-3 > hi.noise  # the fast part explained as noise, then fitted
    assert hi.length_scale[0] < 0.3 < 1.0 < lo.length_scale[0]
    rmse_one, rmse_many = one.meta["holdout"][0]["rmse"], many.meta["holdout"][0]["rmse"]
    assert rmse_many < rmse_one / 5  # the higher evidence predicts held-out points far better
    starts = many.meta["holdout"][0]["starts"]
    assert [s["start"] for s in starts] == ["default", "median", "random 1", "random 2", "random 3"]
    assert many.meta["holdout"][0]["best_start"] != "default"


def test_the_same_data_twice_give_the_same_model_whatever_the_processes():
    X, Y, meta = two_optima(seed=5)
    Y = np.hstack([Y, np.cos(3 * X)])
    meta = {**meta, "axes": ["j1", "j2"]}
    a = train_gp(X, Y, meta, ard=True, restarts=3, holdout=0.2, fit_points=60, log=quiet, jobs=1, seed=11)
    b = train_gp(X, Y, meta, ard=True, restarts=3, holdout=0.2, fit_points=60, log=quiet, jobs=2, seed=11)
    for oa, ob in zip(a.outputs, b.outputs, strict=True):
        assert (oa.constant, oa.noise, oa.log_marginal_likelihood) == (ob.constant, ob.noise, ob.log_marginal_likelihood)
        np.testing.assert_array_equal(oa.length_scale, ob.length_scale)
        np.testing.assert_array_equal(oa.alpha, ob.alpha)
    other = train_gp(X, Y, meta, ard=True, restarts=3, holdout=0.2, fit_points=60, log=quiet, seed=12)
    assert other.meta["holdout"] != a.meta["holdout"]  # the seed is used


def test_restarts_zero_is_the_single_start_of_before():
    """restarts = 0: one start, scikit-learn's optimiser from c = 1, l = 1, w = 1e-2 (as before multi-start)."""
    from sklearn.gaussian_process import GaussianProcessRegressor

    from gpnft.gp.kernels import kernel_params, sklearn_kernel

    X, Y, meta = two_optima(seed=7, N=80)
    m = train_gp(X, Y, meta, ard=True, restarts=0, holdout=0.0, fit_points=0, log=quiet)
    Xn = (X - X.mean(0)) / X.std(0)
    yn = (Y[:, 0] - Y[:, 0].mean()) / Y[:, 0].std()
    ref = GaussianProcessRegressor(sklearn_kernel(1, True, 1e-6), n_restarts_optimizer=0).fit(Xn, yn)
    c, ls, w = kernel_params(ref.kernel_, 1)
    o = m.outputs[0]
    np.testing.assert_allclose([o.constant, o.length_scale[0], o.noise], [c, ls[0], w], rtol=1e-5)


def test_starts_in_closed_form():
    rng = np.random.default_rng(0)
    X = rng.standard_normal((40, 3))
    assert median_distance(X) == pytest.approx(float(np.median(pdist(X))), rel=1e-12)
    s = start_points(X, 3, seed=9, primary=(2.0, [0.5, 0.6, 0.7], 1e-3))
    assert [p.label for p in s] == ["warm", "median", "random 1", "random 2"]
    np.testing.assert_array_equal(s[0].length_scale, [0.5, 0.6, 0.7])
    np.testing.assert_allclose(s[1].length_scale, np.full(3, np.median(pdist(X))), rtol=1e-12)
    hi = 3 * np.median(pdist(X))
    for p in s[2:]:
        assert np.all((p.length_scale >= 0.1) & (p.length_scale <= hi)) and 0.3 <= p.constant <= 3 and 1e-5 <= p.noise <= 1e-2
    again = start_points(X, 3, seed=9, primary=(2.0, [0.5, 0.6, 0.7], 1e-3))
    assert all(np.array_equal(a.length_scale, b.length_scale) for a, b in zip(s, again, strict=True))
    assert [p.label for p in start_points(X, 0, seed=9)] == ["default"]


def test_evidence_on_every_point_is_the_training_likelihood():
    """log_evidence (a plain Cholesky) against the optimiser's likelihood at the same θ (gpnft/gp/likelihood.py)."""
    rng = np.random.default_rng(1)
    X, y = rng.standard_normal((60, 4)), rng.standard_normal(60)
    r = StartResult("s", 1.7, np.array([0.8, 1.3, 2.0, 0.6]), 3e-3, 0.0, [], 0.0, 0.0)
    ref, _ = log_marginal_likelihood(np.log(np.r_[r.constant, r.length_scale, r.noise]), SquaredDifferences(X), y, 1e-10)
    assert log_evidence(X, y, r, 1e-10) == pytest.approx(ref, rel=1e-10)


def test_best_index_skips_non_finite_and_keeps_the_earliest_tie():
    assert best_index([-np.inf, 3.0, 3.0, np.nan, 2.0]) == 1
    assert best_index([np.nan, -np.inf]) == 0


def test_poor_fit_warning_names_the_output_and_what_to_try():
    text = poor_fit_warning("wrist_3_joint", 42.2, 637.0, 0.9956, 5.0)
    assert text == (
        "warning: wrist_3_joint: held-out RMSE 42.2 is 6.6 % of RMS d (637, R^2 vs 0 = 0.9956) and above K_c = 5, "
        "the switching gain that must dominate what the GP leaves; try more starts (--restarts 8), hyperparameters "
        "on every point (--fit-points 0), more data (gpnft collect --samples), or GP inputs that explain this output "
        "(gp.features)"
    )
    assert poor_fit_warning("w", 33.4, 57.7, 0.6646, 5.0, top_share=0.998).endswith(
        "above K_c = 5, the switching gain that must dominate what the GP leaves; one held-out point holds 100 % of its "
        "squared error; try more starts (--restarts 8), hyperparameters on every point (--fit-points 0), more data "
        "(gpnft collect --samples), or GP inputs that explain this output (gp.features)"
    )
    assert "one held-out point" not in poor_fit_warning("w", 33.4, 57.7, 0.6646, 5.0, top_share=0.4)
    assert poor_fit_warning("w", 2.43, 637.0, 0.99998, 5.0) == ""  # 0.4 % of RMS d
    assert poor_fit_warning("w", 0.2, 2.9, 0.995, 5.0) == ""  # 7 % of a small d, far below K_c
    assert poor_fit_warning("w", 0.2, 2.9, 0.995, None) != ""  # no K_c known: the relative test alone
    edge = POOR_RELATIVE_RMSE * 100.0
    assert poor_fit_warning("w", edge, 100.0, None, None) == "" != poor_fit_warning("w", edge * 1.01, 100.0, None, None)


def test_train_logs_the_starts_and_the_warning():
    X, Y, meta = two_optima()
    lines: list[str] = []
    train_gp(X, Y, {**meta, "switching_gain_floor": [0.0]}, ard=True, restarts=0, holdout=0.2, fit_points=0, log=lines.append)
    assert any(line.startswith("  warning: j1: held-out RMSE ") for line in lines)
    lines.clear()
    train_gp(X, Y, meta, ard=True, restarts=2, holdout=0.2, fit_points=0, log=lines.append)
    assert any("3 starts, ranked by log ML on 120 points: best " in line for line in lines)
    assert not any("warning" in line for line in lines)
