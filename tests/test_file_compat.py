"""Files written by gpnft 0.1.0 before the package restructure (tests/assets/v0_1, made with the public
API: collect 60 points on the arm, train, run gp-nfttsm for 0.2 s) load and give the same numbers."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

import gpnft
from tests._golden import exact_here, printed_match

ASSETS = Path(__file__).resolve().parent / "assets" / "v0_1"


def test_an_old_dataset_loads():
    ds = gpnft.load_dataset(ASSETS / "arm_data.npz")
    assert ds.X.shape == (60, 7) and ds.Y.shape == (60, 2)
    assert ds.meta["kind"] == "gpnft-dataset/1" and ds.meta["axes"] == ["j1", "j2"]


def test_an_old_model_loads_and_reproduces_its_run():
    model = gpnft.load_model(ASSETS / "arm_model.npz")
    assert isinstance(model, gpnft.GPModel) and len(model.outputs) == 2
    sc = gpnft.load_scenario("arm", {"simulation.duration": 0.2, "gp.method": "exact", "gp.online": False})
    m = gpnft.run(sc, "gp-nfttsm", model=str(ASSETS / "arm_model.npz")).metrics
    ref = json.loads((ASSETS / "arm_gp_run.json").read_text())
    got = {a: {k: f"{v[k]:.6g}" for k in ref[a]} for a, v in m["axes"].items()}
    # the printed digits exactly in the environment arm_gp_run.env.json records, else within one unit of
    # the last digit (measured 19 Dec 2026, mujoco 4.2.0 against 4.0.1: these metrics did not move at all;
    # the shipped short runs of tests/test_golden.py moved by <= 1.5e-13 of their value)
    exact = exact_here(ASSETS / "arm_gp_run.json", "tests/assets/v0_1/arm_gp_run.json")
    assert set(got) == set(ref) and all(set(got[a]) == set(ref[a]) for a in ref)
    bad = {(a, k): (ref[a][k], got[a][k]) for a in ref for k in ref[a] if not printed_match(ref[a][k], got[a][k], exact)}
    assert not bad, bad


def test_an_old_model_predicts_as_scikit_learn_does():
    """The loaded model's posterior mean and variance against scikit-learn refitted with the stored
    hyperparameters (an independent implementation), at points off the training set."""
    from tests.sklearn_reference import to_sklearn

    model = gpnft.load_model(ASSETS / "arm_model.npz")
    rng = np.random.default_rng(0)
    Xq = model.X[:10] + 0.1 * model.x_std * rng.standard_normal((10, model.X.shape[1]))
    mean, var = model.predict(Xq)
    Xqn = (Xq - model.x_mean) / model.x_std
    for j, reg in enumerate(to_sklearn(model)):
        mu, sd = reg.predict(Xqn, return_std=True)
        np.testing.assert_allclose(mean[:, j], mu * model.y_std[j] + model.y_mean[j], rtol=1e-7, atol=1e-9 * model.y_std[j])
        np.testing.assert_allclose(var[:, j], (sd * model.y_std[j]) ** 2, rtol=1e-6, atol=1e-9 * model.y_std[j] ** 2)
