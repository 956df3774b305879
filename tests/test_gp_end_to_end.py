"""The whole GP pipeline on the arm, shortened to 3 s: Algorithm 1 (two rounds), training, GP-NFTTSM.

The arm's targets are the config's own (``montecarlo.tp_max`` and ``e_max``: Tp <= 1 s and
|e(T)| <= 1e-3 rad on both joints, docs/theory.md#arm). Measured on this 3 s pipeline:
Tp 0.804 / 0.786 s, |e(T)| 1.5e-4 / 8.9e-7 rad; u_wGPR (no GP) meets neither.
"""

import numpy as np
import pytest

import gpnft

pytestmark = pytest.mark.slow

HORIZON = {"simulation.duration": 3.0, "collect.t_range": [0.0, 3.0]}


@pytest.fixture(scope="module")
def arm3():
    sc = gpnft.load_scenario("arm", HORIZON)
    model = gpnft.train(gpnft.collect(sc, samples=300, rounds=2, log=lambda *_: None), log=lambda *_: None)
    return sc, model


def _meets_targets(sc, metrics):
    mc = sc.montecarlo
    return {
        ax: (a["Tp"] is not None and a["Tp"] <= mc.tp_max, a["e_ss"] <= mc.e_max[j])
        for j, (ax, a) in enumerate(metrics["axes"].items())
    }


def test_gp_nfttsm_meets_the_arm_targets(arm3):
    sc, model = arm3
    gp = gpnft.run(sc, "gp-nfttsm", model=model).metrics
    assert _meets_targets(sc, gp) == {"j1": (True, True), "j2": (True, True)}, gp["axes"]
    plain = gpnft.run(sc, "nfttsm").metrics  # and the targets are not met without the GP
    assert _meets_targets(sc, plain) == {"j1": (False, False), "j2": (False, False)}


def test_sparse_gp_in_the_closed_loop_equals_the_exact_gp(arm3):
    """gp.method: sparse runs the per-step sparse predictor; measured IAE within 9e-5 of the exact GP's."""
    sc, model = arm3
    exact = gpnft.run(sc, "gp-nfttsm", model=model)
    sc_sparse = gpnft.load_scenario("arm", {**HORIZON, "gp.method": "sparse", "gp.size": 50})
    sparse = gpnft.run(sc_sparse, "gp-nfttsm", model=model)
    assert sparse.rollout.extras["gp"]["method"] == "sparse"
    assert _meets_targets(sc, sparse.metrics) == {"j1": (True, True), "j2": (True, True)}
    for ax in sc.axes:
        assert sparse.metrics["axes"][ax]["IAE"] == pytest.approx(exact.metrics["axes"][ax]["IAE"], rel=1e-3)
    assert np.max(np.abs(sparse.rollout.mu - exact.rollout.mu)) > 0.0  # a different predictor did run


def test_two_sigma_band_covers_the_true_d_along_the_run(arm3):
    """|μ - d| <= 2σ on at least 80 % of the steps per joint, with a band far narrower than d itself.

    A calibrated Gaussian would cover 95.4 %; measured 89.5 % / 83.8 %: the GP is over-confident
    during the first second, where the errors are large. Mean σ is 0.2 % / 0.1 % of RMS(d): the
    coverage does not come from a wide band.
    """
    sc, model = arm3
    ro = gpnft.run(sc, "gp-nfttsm", model=model).rollout
    sigma = np.sqrt(ro.var)
    inside = np.mean(np.abs(ro.mu - ro.d_true) <= 2.0 * sigma, axis=0)
    assert np.all(inside >= 0.8), inside
    assert np.all(sigma.mean(axis=0) <= 0.01 * np.sqrt(np.mean(ro.d_true**2, axis=0)))
