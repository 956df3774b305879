"""GP: Algorithm 1 labels, pickle-free files that reproduce scikit-learn, the fast predictor."""

import numpy as np
import pytest

from gpnft.controllers import StepInput
from gpnft.errors import DataError
from gpnft.gp.dataset import load_dataset, save_dataset
from gpnft.gp.exact import load_gp, save_gp, train_gp
from gpnft.gp.features import FeatureWriter, build_features, feature_names
from gpnft.sim.collect import collect
from tests.sklearn_reference import to_sklearn


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    from gpnft.plants.scenario import load_scenario
    from tests.conftest import ROOT

    sc = load_scenario(ROOT / "configs" / "arm.yaml", ["simulation.duration=2.0"])
    ds = collect(sc, samples=120, strategy="rollout", seed=3, rounds=1, log=lambda *_: None)
    path = tmp_path_factory.mktemp("gp") / "data.npz"
    save_dataset(ds, path)
    return sc, ds, path


def test_labels_are_the_lumped_disturbance(small, arm):
    """d = q'' - H0^-1 u: with u = 0 and the arm at rest, d is the true free acceleration."""
    sc, ds, _ = small
    from gpnft.plants.scenario import scenario_from_dict

    raw = dict(arm.raw)
    raw["collect"] = dict(raw["collect"], strategy="uniform")
    sc_u = scenario_from_dict(raw, "test")
    d = collect(sc_u, samples=5, strategy="uniform", seed=0, log=lambda *_: None)
    from gpnft.plants.base import Plant

    plant = Plant(sc_u)
    names = d.meta["feature_names"]
    q = d.X[:, [names.index("q[j1]"), names.index("q[j2]")]]
    qd = d.X[:, [names.index("qd[j1]"), names.index("qd[j2]")]]
    qdd = d.X[:, [names.index("qdd[j1]"), names.index("qdd[j2]")]]
    t = d.X[:, names.index("t")]
    for i in range(5):
        H, b = plant.true_mass_and_bias(q[i], qd[i])
        ud = np.array([np.sin(t[i]) + 0.25 * np.sin(np.pi * t[i]), 0.5 * np.cos(2 * t[i]) + 0.25 * np.sin(np.pi * t[i])])
        H0 = np.zeros((2, 2))
        plant.nominal.mass_and_bias(q[i], qd[i], H0, np.zeros(2))
        u = np.linalg.solve(np.linalg.inv(H0), qdd[i] - d.Y[i])  # recover u from the label
        np.testing.assert_allclose(qdd[i], np.linalg.solve(H, u + ud - b), atol=1e-9)


def test_same_seed_same_file(small, tmp_path):
    sc, ds, path = small
    ds2 = collect(sc, samples=120, strategy="rollout", seed=3, rounds=1, log=lambda *_: None)
    np.testing.assert_array_equal(ds.X, ds2.X)
    np.testing.assert_array_equal(ds.Y, ds2.Y)
    loaded = load_dataset(path)
    np.testing.assert_array_equal(loaded.X, ds.X)
    assert loaded.meta["feature_names"] == feature_names(sc.gp.features, sc.axes)
    assert set(loaded.meta["versions"]) >= {"mujoco", "numpy", "scikit-learn"}


@pytest.mark.parametrize("ard", [False, True])
def test_loaded_model_reproduces_sklearn(small, tmp_path, ard):
    sc, ds, _ = small
    model = train_gp(ds.X, ds.Y, ds.meta, ard=ard, holdout=0.25, seed=1, log=lambda *_: None)
    path = save_gp(model, tmp_path / "m.npz")
    loaded = load_gp(path)
    rng = np.random.default_rng(5)
    Xq = ds.X[rng.choice(len(ds.X), 20)] + rng.normal(scale=0.05, size=(20, ds.X.shape[1]))
    mean, var = loaded.predict(Xq)
    for j, reg in enumerate(to_sklearn(model)):
        mu, sd = reg.predict((Xq - model.x_mean) / model.x_std, return_std=True)
        np.testing.assert_allclose(mean[:, j], mu * model.y_std[j] + model.y_mean[j], rtol=1e-9, atol=1e-9)
        # var = c - k K^-1 k cancels: its rounding error scales with the prior variance c y_std^2, not with var
        prior = (model.outputs[j].constant + model.outputs[j].noise) * model.y_std[j] ** 2
        np.testing.assert_allclose(var[:, j], (sd * model.y_std[j]) ** 2, rtol=1e-9, atol=1e-10 * prior)


def test_fast_predictor_matches_batch_prediction(small):
    sc, ds, _ = small
    model = train_gp(ds.X, ds.Y, ds.meta, ard=True, holdout=0.0, seed=1, log=lambda *_: None)
    model.prepare(2)
    x = StepInput(2)
    mean, var = np.zeros(2), np.zeros(2)
    rng = np.random.default_rng(2)
    for i in rng.choice(len(ds.X), 10):
        names = ds.meta["feature_names"]
        row = ds.X[i] + rng.normal(scale=0.02, size=ds.X.shape[1])
        x.qdd_last[:] = row[0:2]
        x.qd[:] = row[2:4]
        x.q[:] = row[4:6]
        x.t = row[6]
        assert names[6] == "t"
        model.predict_step(x, mean, var)
        m_ref, v_ref = model.predict(row[None])
        np.testing.assert_allclose(mean, m_ref[0], rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(var, v_ref[0], rtol=1e-6, atol=1e-12)


def test_feature_writer_matches_build_features():
    w = FeatureWriter(["q", "t", "qdd"], 3)
    x = StepInput(3)
    x.q[:], x.qdd_last[:], x.t = [1, 2, 3], [4, 5, 6], 7.5
    out = np.zeros(w.size)
    w.write(x, out)
    ref = build_features(["q", "t", "qdd"], x.qdd_last[None], x.qd[None], x.q[None], np.array([7.5]))
    np.testing.assert_array_equal(out, ref[0])


def test_wrong_model_is_refused(small, tmp_path, rdv):
    sc, ds, _ = small
    model = train_gp(ds.X, ds.Y, ds.meta, holdout=0.0, log=lambda *_: None)
    path = save_gp(model, tmp_path / "m.npz")
    with pytest.raises(DataError, match=r"model cannot be used here: it was trained for scenario 'arm', not 'rendezvous'"):
        load_gp(path).check_compatible(rdv, str(path))
    import dataclasses

    other = dataclasses.replace(sc, gp=dataclasses.replace(sc.gp, features=["qd", "q"]))
    with pytest.raises(DataError, match=r"its inputs are \['qdd', 'qd', 'q', 't'\], the scenario's gp.features \['qd', 'q'\]"):
        load_gp(path).check_compatible(other, str(path))


def test_pickled_or_broken_files_are_refused(tmp_path):
    p = tmp_path / "evil.npz"
    np.savez(p, X=np.array([object()], dtype=object), meta=np.array("{}"))
    with pytest.raises(DataError, match="holds pickled objects, which gpnft refuses to load"):
        load_gp(p)
    q = tmp_path / "junk.npz"
    q.write_bytes(b"not a zip")
    with pytest.raises(DataError, match="not a"):
        load_gp(q)


def test_phase_features_online_equal_offline():
    w = FeatureWriter(["q", "phase"], 2, [6.0, 2.0])
    x = StepInput(2)
    x.q[:], x.t = [0.3, -0.2], 1.7
    out = np.zeros(w.size)
    w.write(x, out)
    ref = build_features(["q", "phase"], x.qdd_last[None], x.qd[None], x.q[None], np.array([1.7]), [6.0, 2.0])
    np.testing.assert_allclose(out, ref[0], rtol=1e-14, atol=1e-15)
    assert w.size == 6
    np.testing.assert_allclose(out[2:4], [np.sin(2 * np.pi * 1.7 / 6.0), np.cos(2 * np.pi * 1.7 / 6.0)])
    assert feature_names(["q", "phase"], ["j1", "j2"], [6.0, 2.0])[2:] == [
        "sin(2 pi t/6)",
        "cos(2 pi t/6)",
        "sin(2 pi t/2)",
        "cos(2 pi t/2)",
    ]
