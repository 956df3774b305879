"""Sparse and online GP: closed forms, the per-step path against the batch maths, files, causality."""

import numpy as np
import pytest

from gpnft.controllers import StepInput
from gpnft.errors import DataError
from gpnft.gp.exact import train_gp
from gpnft.gp.kernels import pivoted_cholesky_points
from gpnft.gp.models import load_model, make_gp_model
from gpnft.gp.online import OnlineGP
from gpnft.gp.sparse import SparseGP, load_sparse, save_sparse


@pytest.fixture(scope="module")
def model():
    """An exact GP on a smooth 2-output function of the arm's 7 inputs (seeded, 150 points)."""
    rng = np.random.default_rng(0)
    X = rng.uniform(-1.0, 1.0, (150, 7))
    Y = np.stack([np.sin(2 * X[:, 0]) + X[:, 4] * X[:, 6], np.cos(X[:, 1] + X[:, 6]) + 0.3 * X[:, 5]], axis=1)
    meta = {"axes": ["j1", "j2"], "features": ["qdd", "qd", "q", "t"], "feature_names": [f"x{i}" for i in range(7)]}
    return train_gp(X, Y, meta, ard=True, holdout=0.0, noise_floor=1e-4, seed=0, log=lambda *_: None)


def step_input(raw: np.ndarray, n: int = 2) -> StepInput:
    """A StepInput whose [qdd_last, qd, q, t] layout reproduces the raw input vector."""
    x = StepInput(n)
    x.qdd_last[:], x.qd[:], x.q[:], x.t = raw[:n], raw[n : 2 * n], raw[2 * n : 3 * n], raw[3 * n]
    return x


def test_pivoted_cholesky_takes_the_largest_conditional_variance():
    """First pick: any point (all have variance c) -> index 0; second: the point farthest from it."""
    X = np.array([[0.0], [0.1], [3.0], [0.2]])
    idx = pivoted_cholesky_points(X, 2.0, 2)
    assert list(idx) == [0, 2]
    assert list(pivoted_cholesky_points(np.zeros((5, 1)), 1.0, 3)) == [0]  # duplicates add nothing


@pytest.fixture(scope="module")
def small_model():
    """An exact GP on 60 seeded points of the same function: few enough that pivoting keeps every one."""
    rng = np.random.default_rng(0)
    X = rng.uniform(-1.0, 1.0, (60, 7))
    Y = np.stack([np.sin(2 * X[:, 0]) + X[:, 4] * X[:, 6], np.cos(X[:, 1] + X[:, 6]) + 0.3 * X[:, 5]], axis=1)
    meta = {"axes": ["j1", "j2"], "features": ["qdd", "qd", "q", "t"], "feature_names": [f"x{i}" for i in range(7)]}
    return train_gp(X, Y, meta, ard=True, holdout=0.0, noise_floor=1e-4, seed=0, log=lambda *_: None)


def test_sparse_with_every_point_is_the_exact_gp(small_model):
    """With Z = X (M = N, every training point kept) the VFE/DTC predictive is the exact GP's.

    They differ only by the jitter (1e-10 c) on K_mm and the 1e-10 added to the noise variance:
    measured 1.4e-6 std(Y) on the mean and 3.6e-5 relative on the variance (noise variance 1e-4 in
    standardised units); the tolerances are 10x and 3x that.
    """
    m = small_model
    sp = SparseGP.from_exact(m, len(m.X))
    assert [len(o.Z) for o in sp.outputs] == [len(m.X)] * 2  # M = N for real
    Xq = np.random.default_rng(1).uniform(-1, 1, (40, 7))
    me, ve = m.predict(Xq)
    ms, vs = sp.predict(Xq)
    np.testing.assert_allclose(ms, me, rtol=0, atol=1.5e-5 * np.std(m.Y))
    np.testing.assert_allclose(vs, ve, rtol=1.2e-4, atol=0)
    half = SparseGP.from_exact(m, len(m.X) // 2)  # and the check can fail: M = N / 2 is measurably off
    assert np.max(np.abs(half.predict(Xq)[0] - me)) > 1e-3 * np.std(m.Y)


def test_sparse_per_step_path_equals_the_batch_maths(model):
    sp = SparseGP.from_exact(model, 30)
    sp.prepare(2)
    rng = np.random.default_rng(2)
    mu, var = np.zeros(2), np.zeros(2)
    for raw in rng.uniform(-1, 1, (10, 7)):
        sp.predict_step(step_input(raw), mu, var)
        m_ref, v_ref = sp.predict(raw[None])
        np.testing.assert_allclose(mu, m_ref[0], rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(var, v_ref[0], rtol=1e-7, atol=1e-10)


def test_sparse_file_round_trip(model, tmp_path):
    sp = SparseGP.from_exact(model, 25)
    save_sparse(sp, tmp_path / "s.npz")
    back = load_model(tmp_path / "s.npz")
    assert isinstance(back, SparseGP)
    Xq = np.random.default_rng(3).uniform(-1, 1, (20, 7))
    for a, b in zip(sp.predict(Xq), back.predict(Xq), strict=True):
        np.testing.assert_allclose(b, a, rtol=1e-9, atol=1e-12)
    with np.load(tmp_path / "s.npz", allow_pickle=False) as z:
        assert all(z[k].dtype != object for k in z.files)


def test_sparse_file_with_inconsistent_shapes_is_refused(model, tmp_path):
    sp = SparseGP.from_exact(model, 10)
    arrays = sp.arrays()
    arrays["weights_mean"] = arrays["weights_mean"][:, :-1]
    import json

    np.savez(tmp_path / "bad.npz", **arrays, meta=np.array(json.dumps({**sp.meta, "format": "gpnft-gp-sparse/1"})))
    with pytest.raises(DataError, match="bad.npz: array shapes do not agree"):
        load_sparse(tmp_path / "bad.npz")


def online_model(model, forgetting=1.0, prior=True):
    p = SparseGP.from_exact(model, 12) if prior else None
    layout = (["qdd", "qd", "q", "t"], ["j1", "j2"], None)
    return OnlineGP(p, *layout, budget=8, forgetting=forgetting, signal_std=0.7, noise_std=0.05)


def synthetic_steps(K, seed=4):
    rng = np.random.default_rng(seed)
    raws = rng.uniform(-1, 1, (K, 7))
    H = np.array([[[2.0 + 0.1 * k, 0.3], [0.3, 1.0]] for k in range(K)])
    us = rng.normal(size=(K, 2))
    qdds = rng.normal(size=(K, 2))
    return raws, H, us, qdds


# the online GP's filter, causality and files: tests/test_gp_online.py


def test_online_cold_start_learns_on_the_arm(arm):
    """From no prior, online GP-NFTTSM on 3 s of the arm estimates d far better than nothing
    and tracks better than u_wGPR; size and update cost are recorded per step."""
    import dataclasses

    from gpnft.sim.runner import make_controller, run_controller

    sc = dataclasses.replace(arm, gp=dataclasses.replace(arm.gp, online=True, budget=32))
    sc = dataclasses.replace(sc, simulation=dataclasses.replace(sc.simulation, duration=3.0))
    res = run_controller(sc, make_controller("gp-nfttsm", sc))
    ro = res.rollout
    assert ro.ok
    base = run_controller(sc, make_controller("nfttsm", sc)).rollout
    later = ro.t > 0.5
    err = np.sqrt(np.mean((ro.mu[later] - ro.d_true[later]) ** 2, axis=0))
    rms = np.sqrt(np.mean(ro.d_true[later] ** 2, axis=0))
    assert np.all(err < 0.2 * rms)
    assert np.all(np.abs(ro.pos_error).sum(0) < np.abs(base.pos_error).sum(0))
    labels, values = ro.extras["series"]["/gp/online/size"]
    assert labels == ["features", "labels"] and values.shape == (ro.steps, 2)
    np.testing.assert_array_equal(values[:, 1], np.maximum(np.arange(ro.steps), 0))
    assert np.all(values[:, 0] == 32)


def test_gp_nfttsm_without_model_needs_online(arm):
    from gpnft.errors import GpnftError

    with pytest.raises(GpnftError, match="needs a trained model"):
        make_gp_model(arm, None)


def test_sparse_gp_model_in_the_loop_allocates_nothing_per_step(model):
    """tracemalloc: the sparse and online per-step paths allocate no numpy arrays."""
    import tracemalloc

    for comp in (SparseGP.from_exact(model, 20), online_model(model, 0.99)):
        comp.prepare(2)
        raws, H, us, qdds = synthetic_steps(50)
        mu, var = np.zeros(2), np.zeros(2)
        xs = [step_input(r) for r in raws]
        for x, h in zip(xs, H, strict=True):
            x.H0[:] = h
        for x, u in zip(xs[:5], us[:5], strict=True):
            comp.predict_step(x, mu, var)
            getattr(comp, "after_step", lambda *a: None)(x, u)
        tracemalloc.start(10)
        before = tracemalloc.take_snapshot()
        for x, u in zip(xs[5:], us[5:], strict=True):
            comp.predict_step(x, mu, var)
            getattr(comp, "after_step", lambda *a: None)(x, u)
        after = tracemalloc.take_snapshot()
        tracemalloc.stop()
        # only what the GP code itself allocated: other threads of the test process (a Dask fixture,
        # pytest) allocate at their own pace and made this test flaky
        own = [tracemalloc.Filter(True, "*gpnft/gp/*", all_frames=True)]
        after, before = after.filter_traces(own), before.filter_traces(own)
        grown = sum(s.size_diff for s in after.compare_to(before, "lineno") if s.size_diff > 0)
        assert grown < 2000, f"{type(comp).__name__} allocated {grown} bytes over 45 steps"


def test_fast_training_fits_hyperparameters_on_a_subset_and_conditions_on_all():
    rng = np.random.default_rng(7)
    X = rng.uniform(-1, 1, (120, 3))
    Y = np.sin(2 * X[:, :1]) + X[:, 1:2] ** 2
    meta = {"axes": ["j1"], "features": ["q"], "feature_names": ["a", "b", "c"]}
    m = train_gp(X, Y, meta, ard=True, holdout=0.25, fit_points=40, noise_floor=1e-6, seed=0, log=lambda *_: None)
    assert m.meta["holdout"][0]["hyper_points"] == 40 and len(m.X) == 120
    # conditioned on all 120 points: the posterior mean interpolates every one of them
    np.testing.assert_allclose(m.predict(X, return_var=False)[0], Y, atol=1e-3)
    assert m.meta["holdout"][0]["rmse"] < 0.05 * np.std(Y)


def test_bad_gp_fields_are_one_line_errors(arm_path):
    from gpnft.errors import ConfigError
    from gpnft.plants.scenario import load_scenario

    with pytest.raises(ConfigError, match=r"gp\.forgetting.*must be in \(0, 1\]"):
        load_scenario(arm_path, ["gp.forgetting=0"])
    with pytest.raises(ConfigError, match=r"gp\.method"):
        load_scenario(arm_path, ["gp.method=fitc"])
    with pytest.raises(ConfigError, match=r"gp\.size.*must be in \[1, 20000\], got 0"):
        load_scenario(arm_path, ["gp.size=0"])


def test_cold_length_scale_must_match_the_inputs(arm):
    import dataclasses

    sc = dataclasses.replace(arm, gp=dataclasses.replace(arm.gp, online=True, cold_length_scale=[1.0, 2.0]))
    with pytest.raises(DataError, match=r"gp\.cold_length_scale needs 1 or 7 values \(one per GP input\), got 2"):
        make_gp_model(sc, None)


def test_sparse_variance_every_k_holds_the_last_variance(model):
    sp = SparseGP.from_exact(model, 30)
    sp.variance_every = 3
    sp.prepare(2)
    raws = np.random.default_rng(8).uniform(-1, 1, (6, 7))
    mu, var = np.zeros(2), np.zeros(2)
    got = []
    for raw in raws:
        sp.predict_step(step_input(raw), mu, var)
        got.append(var.copy())
        np.testing.assert_allclose(mu, sp.predict(raw[None])[0][0], rtol=1e-10, atol=1e-10)
    ref = sp.predict(raws)[1]
    for k in range(6):
        np.testing.assert_allclose(got[k], ref[3 * (k // 3)], rtol=1e-7, atol=1e-10)


def test_parallel_training_gives_the_same_model_as_serial():
    rng = np.random.default_rng(3)
    X = rng.uniform(-1, 1, (90, 3))
    Y = np.stack([np.sin(2 * X[:, 0]), X[:, 1] ** 2 - X[:, 2]], axis=1)
    meta = {"axes": ["j1", "j2"], "features": ["q"], "feature_names": ["a", "b", "c"]}
    kw = dict(ard=True, holdout=0.2, fit_points=50, noise_floor=1e-6, seed=0, log=lambda *_: None)
    serial, parallel = train_gp(X, Y, meta, jobs=1, **kw), train_gp(X, Y, meta, jobs=2, **kw)
    for a, b in zip(serial.outputs, parallel.outputs, strict=True):
        assert (a.constant, a.noise) == (b.constant, b.noise)
        np.testing.assert_array_equal(a.length_scale, b.length_scale)
    assert [s["rmse"] for s in serial.meta["holdout"]] == [s["rmse"] for s in parallel.meta["holdout"]]


@pytest.mark.parametrize("rule", ["random", "stratified", "pivoted"])
def test_hyperparameter_subsets_are_distinct_points_of_the_fitting_part(rule):
    from gpnft.gp.exact import hyper_subset

    rng = np.random.default_rng(0)
    Xn = rng.normal(size=(200, 4))
    fit = rng.permutation(200)[:150]
    idx = hyper_subset(Xn, fit, 60, rule, np.random.default_rng(1))
    assert len(idx) == 60 and len(set(idx.tolist())) == 60 and set(idx.tolist()) <= set(fit.tolist())
    assert np.all(np.diff(idx) > 0)
    again = hyper_subset(Xn, fit, 60, rule, np.random.default_rng(1))
    np.testing.assert_array_equal(idx, again)  # deterministic for a seed
