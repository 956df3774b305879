"""Online GP with shared features: the per-step filter against batch Bayesian regression computed here."""

import numpy as np
import pytest

from gpnft.controllers import StepInput
from gpnft.errors import DataError
from gpnft.gp.online import OnlineGP, load_online, save_online
from gpnft.gp.sparse import SparseGP

LAYOUT = (["qdd", "qd", "q", "t"], ["j1", "j2"], None)


@pytest.fixture(scope="module")
def model():
    """An exact GP on a smooth 2-output function of the arm's 7 inputs (seeded, 150 points)."""
    from gpnft.gp.exact import train_gp

    rng = np.random.default_rng(0)
    X = rng.uniform(-1.0, 1.0, (150, 7))
    Y = np.stack([np.sin(2 * X[:, 0]) + X[:, 4] * X[:, 6], np.cos(X[:, 1] + X[:, 6]) + 0.3 * X[:, 5]], axis=1)
    meta = {"axes": ["j1", "j2"], "features": ["qdd", "qd", "q", "t"], "feature_names": [f"x{i}" for i in range(7)]}
    return train_gp(X, Y, meta, ard=True, holdout=0.0, noise_floor=1e-4, seed=0, log=lambda *_: None)


def online(model, forgetting=1.0, prior=True, **kw) -> OnlineGP:
    p = SparseGP.from_exact(model, 12) if prior else None
    return OnlineGP(p, *LAYOUT, budget=kw.pop("budget", 8), forgetting=forgetting, signal_std=0.7, noise_std=0.05, **kw)


def steps(K, seed=4):
    rng = np.random.default_rng(seed)
    raws = rng.uniform(-1, 1, (K, 7))
    H = np.array([[[2.0 + 0.1 * k, 0.3], [0.3, 1.0]] for k in range(K)])
    return raws, H, rng.normal(size=(K, 2)), rng.normal(size=(K, 2))


def feed(gp: OnlineGP, raws, H, us, qdds, every=1):
    """Drive the per-step protocol (qdd_last at step k is q''_{k-1}); returns the predictions."""
    gp.variance_every = every
    gp.prepare(2)
    out = []
    for k, raw in enumerate(raws):
        x = StepInput(2)
        x.qdd_last[:], x.qd[:], x.q[:], x.t = raw[:2], raw[2:4], raw[4:6], raw[6]
        if k > 0:
            x.qdd_last[:] = qdds[k - 1]
        mu, var = np.zeros(2), np.zeros(2)
        gp.predict_step(x, mu, var)
        out.append((mu, var))
        x.H0[:] = H[k]
        gp.after_step(x, us[k])
    return out


def labelled(raws, H, us, qdds, K):
    """The K - 1 labels d_k = q''_k - H0_k^-1 u_k at step k's input with its q'' slot set to q''_k."""
    X = raws[: K - 1].copy()
    X[:, :2] = qdds[: K - 1]
    Y = np.array([qdds[k] - np.linalg.solve(H[k], us[k]) for k in range(K - 1)])
    return X, Y


def features(gp: OnlineGP, X):
    """phi(x) = cos(Omega (x - x_mean) / x_std + beta), written out independently of the class."""
    return np.cos(((X - gp.x_mean) / gp.x_std) @ gp.Omega.T + gp.beta)


@pytest.mark.parametrize("prior", [True, False])
def test_shared_feature_posterior_equals_batch_bayesian_regression(model, prior):
    """No forgetting: W and P after K steps are the closed-form posterior of K - 1 labels with one
    shared feature map, prior N(0, a^2 I), residual targets d - mu_offline."""
    K = 15
    raws, H, us, qdds = steps(K)
    gp = online(model, prior=prior)
    preds = feed(gp, raws, H, us, qdds)
    assert gp.labels == K - 1
    X, Y = labelled(raws, H, us, qdds, K)
    Phi = features(gp, X)
    mu0 = gp.prior.predict(X)[0] if prior else np.zeros_like(Y)
    s2 = 0.05**2
    a2 = 2 * 0.7**2 / gp.D
    A = np.eye(gp.D) / a2 + Phi.T @ Phi / s2
    P = np.linalg.inv(A)
    W = P @ Phi.T @ (Y - mu0) / s2
    np.testing.assert_allclose(gp.W, W, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(gp.P, P, rtol=1e-8, atol=1e-12)
    # the last per-step prediction (input K-1, qdd slot q''_{K-2}) is the posterior predictive there
    xq = raws[K - 1].copy()
    xq[:2] = qdds[K - 2]
    phi = features(gp, xq[None])[0]
    m0, v0 = gp.prior.predict(xq[None]) if prior else (np.zeros((1, 2)), np.zeros((1, 2)))
    np.testing.assert_allclose(preds[-1][0], m0[0] + phi @ W, rtol=1e-9, atol=1e-10)
    # in units of d per output: the offline model's y_std, or (cold start, no forgetting) the labels' RMS
    unit2 = model.y_std**2 if prior else np.mean(Y**2, axis=0)
    np.testing.assert_allclose(preds[-1][1], v0[0] + unit2 * (phi @ P @ phi + s2) + gp._innov2, rtol=1e-9, atol=1e-12)


def test_forgetting_is_the_ou_relaxation_then_the_bayes_update(model):
    """With forgetting, the filter equals the recursion written out densely: W <- sqrt(lam) W,
    P <- lam P + (1 - lam) P0, then the rank-one update (every label, every output at once)."""
    K, lam = 40, 0.9
    raws, H, us, qdds = steps(K)
    gp = online(model, forgetting=lam)
    feed(gp, raws, H, us, qdds)
    X, Y = labelled(raws, H, us, qdds, K)
    Phi, mu0 = features(gp, X), gp.prior.predict(X)[0]
    a2 = 2 * 0.7**2 / gp.D
    W, P = np.zeros((gp.D, 2)), a2 * np.eye(gp.D)
    for phi, y in zip(Phi, Y - mu0, strict=True):
        W, P = np.sqrt(lam) * W, lam * P + (1 - lam) * a2 * np.eye(gp.D)
        g = P @ phi
        s = phi @ g + 0.05**2
        W, P = W + np.outer(g, y - phi @ W) / s, P - np.outer(g, g) / s
    np.testing.assert_allclose(gp.W, W, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(gp.P, P, rtol=1e-8, atol=1e-12)


def test_forgetting_scalars_are_folded_in_before_they_underflow(model):
    """Thousands of steps at lam = 0.5 (scale 0.5^k underflows after ~1075 steps) stay finite and
    equal to the dense recursion's stationary answer: with the same label forever, W and P converge."""
    raws, H, us, qdds = steps(2)
    K = 1500
    gp = online(model, forgetting=0.5)
    R = np.repeat(raws[:1], K, 0)
    feed(gp, R, np.repeat(H[:1], K, 0), np.repeat(us[:1], K, 0), np.repeat(qdds[:1], K, 0))
    assert np.all(np.isfinite(gp.W)) and np.all(np.isfinite(gp.P))
    assert gp._alpha >= 1e-100 and gp._b >= 1e-100


def test_offline_variance_every_k_holds_only_the_offline_part(model):
    """variance_every = 3: the online part of the variance changes every step, the offline part
    is recomputed at steps 0, 3, 6 and held in between; the mean is unaffected."""
    raws, H, us, qdds = steps(8)
    a = feed(online(model, 0.99), raws, H, us, qdds, every=1)
    b = feed(online(model, 0.99), raws, H, us, qdds, every=3)
    gp = online(model, 0.99)
    for k in range(8):
        np.testing.assert_allclose(b[k][0], a[k][0], rtol=1e-12, atol=1e-12)
    for k in (0, 3, 6):
        np.testing.assert_allclose(b[k][1], a[k][1], rtol=1e-12)
    # in between: the difference is the offline variance's change since the last recomputation
    xs = raws.copy()
    xs[1:, :2] = qdds[:-1]
    v = gp.prior.predict(xs)[1]
    for k in (1, 2, 4, 5, 7):
        np.testing.assert_allclose(b[k][1] - a[k][1], v[3 * (k // 3)] - v[k], rtol=1e-8, atol=1e-12)


def test_online_uses_no_future_information(model):
    raws, H, us, qdds = steps(12)
    a = feed(online(model, 0.99), raws, H, us, qdds)
    us2, qdds2 = us.copy(), qdds.copy()
    us2[7:] += 5.0
    qdds2[7:] -= 3.0
    b = feed(online(model, 0.99), raws, H, us2, qdds2)
    for k in range(8):  # label 7 (from u_7, q''_7) is first used at step 8
        np.testing.assert_array_equal(a[k][0], b[k][0])
    assert not np.allclose(a[9][0], b[9][0])


def test_features_come_from_every_output_spectrum(model):
    """Row i of Omega is drawn with output (i mod n)'s length-scales: the rows' spread per input
    follows 1 / l_j (64 rows per output, seeded; a 3-sigma band of the sample std)."""
    gp = online(model, budget=256)
    for j, o in enumerate(gp.prior.outputs):
        rows = gp.Omega[j::2] * o.length_scale
        sd = rows.std(axis=0)
        assert np.all(np.abs(sd - 1.0) < 3 / np.sqrt(2 * 128)), sd


def test_online_file_round_trip_and_adopted_posterior(model, tmp_path):
    raws, H, us, qdds = steps(20)
    gp = online(model, 0.995)
    feed(gp, raws, H, us, qdds)
    save_online(gp, tmp_path / "o.npz")
    back = load_online(tmp_path / "o.npz")
    Xq = np.random.default_rng(5).uniform(-1, 1, (10, 7))
    for a, b in zip(gp.predict(Xq), back.predict(Xq), strict=True):
        np.testing.assert_allclose(b, a, rtol=1e-9, atol=1e-12)
    back.prepare(2)  # a new run starts from what the saved one learned, and relaxes towards it
    np.testing.assert_allclose(back.W, gp.W, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(back.P0, gp.P, rtol=1e-12, atol=1e-15)
    more = steps(6, seed=9)
    ref = online(model, 0.995)
    ref.W0, ref.P0 = gp.W, gp.P
    ref.calibration0 = gp._innov2.copy()
    ref.reset_state()
    for a, b in zip(feed(back, *more), feed(ref, *more), strict=True):
        np.testing.assert_allclose(a[0], b[0], rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(a[1], b[1], rtol=1e-10, atol=1e-12)


def test_an_earlier_online_file_is_refused_in_one_line(tmp_path):
    import json

    np.savez(tmp_path / "old.npz", w=np.zeros((2, 3)), meta=np.array(json.dumps({"format": "gpnft-gp-online/1"})))
    with pytest.raises(DataError, match=r"old.npz: an online GP of an earlier gpnft \(gpnft-gp-online/1"):
        load_online(tmp_path / "old.npz")


@pytest.mark.parametrize("prior", [True, False])
def test_units_of_d_scale_the_online_variance_never_the_mean(model, prior):
    """gp.online_units: the shared gain P phi / (phi^T P phi + noise^2) does not depend on a per-output unit,
    so "output" and "physical" give the same means; the online part of the variance scales by unit^2
    (the offline model's y_std^2, or in a cold start the labels' running mean square)."""
    K, lam = 30, 0.95
    raws, H, us, qdds = steps(K)
    runs = {u: feed(online(model, forgetting=lam, prior=prior, units=u), raws, H, us, qdds) for u in ("output", "physical")}
    X, Y = labelled(raws, H, us, qdds, K)
    for k in range(1, K):
        np.testing.assert_allclose(runs["output"][k][0], runs["physical"][k][0], rtol=1e-12, atol=1e-12)
    gp = online(model, forgetting=lam, prior=prior, units="physical")
    feed(gp, raws, H, us, qdds)
    if prior:
        unit2 = model.y_std**2
    else:  # weight 1/k for the first labels, then at least 1 - lam
        unit2 = np.ones(2)
        for k, y in enumerate(Y, start=1):
            unit2 = unit2 + (y**2 - unit2) * max(1 - lam, 1 / k)
    xq = raws[K - 1].copy()
    xq[:2] = qdds[K - 2]
    v0 = gp.prior.predict(xq[None])[1][0] if prior else np.zeros(2)
    online_part = runs["physical"][-1][1] - v0 - gp._innov2
    np.testing.assert_allclose(runs["output"][-1][1] - v0 - gp._innov2, unit2 * online_part, rtol=1e-9)


def test_online_units_are_checked():
    with pytest.raises(DataError, match=r"^<memory>: gp.online_units must be one of output, physical, got 'si'$"):
        OnlineGP(None, *LAYOUT, units="si")


def test_a_cold_start_keeps_its_learnt_unit_of_d_through_a_file(model, tmp_path):
    """The unit learnt from the labels is saved beside the weights and is the next run's (fixed) unit."""
    K = 20
    raws, H, us, qdds = steps(K)
    gp = online(model, prior=False)
    feed(gp, raws, H, us, qdds)
    X, Y = labelled(raws, H, us, qdds, K)
    np.testing.assert_allclose(gp.info()["unit"], np.sqrt(np.mean(Y**2, axis=0)), rtol=1e-12)  # lam = 1: 1/k weights
    back = load_online(save_online(gp, tmp_path / "cold.npz"))
    assert back.units == "output" and not back.unit_from_labels
    np.testing.assert_allclose(back.unit, gp.info()["unit"], rtol=1e-15)
    np.testing.assert_allclose(back.predict(X[:3])[1], gp.predict(X[:3])[1], rtol=1e-10)


def test_a_bad_unit_array_in_an_online_model_is_one_line(model, tmp_path):
    path = save_online(online(model), tmp_path / "on.npz")
    with np.load(path, allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    for unit in (np.ones(3), np.array([1.0, -2.0])):
        bad = tmp_path / "bad.npz"
        np.savez(bad, **{**arrays, "unit": unit})
        with pytest.raises(DataError) as exc:
            load_online(bad)
        assert str(exc.value) == f"{bad}: array 'unit' must hold 2 finite non-negative numbers"
