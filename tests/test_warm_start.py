"""Hyperparameters reused across collection rounds: the final training starts where round 2's
intermediate GP ended, and loses nothing against the cold start."""

import numpy as np
import pytest

from gpnft.gp.exact import train_gp
from gpnft.gp.kernels import kernel_params, sklearn_kernel
from gpnft.plants.scenario import load_scenario
from gpnft.sim.collect import collect


def test_warm_start_sets_the_optimisers_starting_point():
    k = sklearn_kernel(3, True, 1e-6, (2.0, [0.5, 5e3, 1e-4], 1e-9))  # clipped into the bounds
    c, ls, w = kernel_params(k, 3)
    assert c == 2.0 and w == 1e-6
    np.testing.assert_array_equal(ls, [0.5, 1e3, 1e-2])
    c0, ls0, w0 = kernel_params(sklearn_kernel(3, True, 1e-6), 3)  # the cold start is unchanged
    assert (c0, w0) == (1.0, 1e-2) and np.all(ls0 == 1.0)


@pytest.fixture(scope="module")
def two_rounds():
    """The arm's two-round Algorithm 1 on a 3 s horizon, 300 samples."""
    sc = load_scenario("arm", ["simulation.duration=3.0", "collect.samples=300", "collect.rounds=2", "gp.fit_points=150"])
    return collect(sc, sc.collect.samples, sc.collect.strategy, sc.collect.seed, log=lambda *_: None)


def test_the_dataset_file_carries_the_warm_start_to_gpnft_train(two_rounds, tmp_path):
    from gpnft.api import load_dataset, save_dataset, train_options

    back = load_dataset(save_dataset(two_rounds, tmp_path / "d.npz"))
    assert train_options(back)["warm_start"] == two_rounds.meta["gp_warm_start"]


def test_warm_started_training_is_as_good_as_the_cold_start(two_rounds):
    """The final GP trained from round 2's hyperparameters has, per output, a log marginal
    likelihood at least the cold start's (within 0.1 % of its magnitude) and a held-out RMSE at
    most 5 % above it."""
    ds = two_rounds
    warm = ds.meta["gp_warm_start"]
    assert len(warm) == 2 and len(warm[0]["length_scale"]) == ds.X.shape[1]
    opts = {k: v for k, v in ds.meta["gp_defaults"].items()}
    cold = train_gp(ds.X, ds.Y, ds.meta, seed=0, log=lambda *_: None, **opts)
    hot = train_gp(ds.X, ds.Y, ds.meta, seed=0, log=lambda *_: None, warm_start=warm, **opts)
    for a, b, sa, sb in zip(cold.outputs, hot.outputs, cold.meta["holdout"], hot.meta["holdout"], strict=True):
        assert b.log_marginal_likelihood >= a.log_marginal_likelihood - 1e-3 * abs(a.log_marginal_likelihood)
        assert sb["rmse"] <= 1.05 * sa["rmse"]
