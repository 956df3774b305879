"""What the GP models report and write: info(), the online series, the files' metadata, and the
refusals of a file that is not a model, each checked whole (the recording, ``describe`` and a later
``load`` read these keys)."""

import json

import numpy as np
import pytest

from gpnft.controllers import StepInput
from gpnft.errors import DataError
from gpnft.gp.online import ONLINE_FORMAT, OnlineGP, load_online, save_online
from gpnft.gp.sparse import SPARSE_FORMAT, SparseGP, load_sparse, save_sparse

LAYOUT = (["qdd", "qd", "q", "t"], ["j1", "j2"], None)


@pytest.fixture(scope="module")
def exact():
    """An exact GP on a smooth 2-output function of 7 inputs (seeded, 60 points)."""
    from gpnft.gp.exact import train_gp

    rng = np.random.default_rng(3)
    X = rng.uniform(-1.0, 1.0, (60, 7))
    Y = np.stack([np.sin(2 * X[:, 0]) + X[:, 4], np.cos(X[:, 1]) + 0.3 * X[:, 5]], axis=1)
    meta = {"axes": ["j1", "j2"], "features": ["qdd", "qd", "q", "t"], "feature_names": [f"x{i}" for i in range(7)]}
    return train_gp(X, Y, meta, ard=True, holdout=0.0, noise_floor=1e-4, seed=0, log=lambda *_: None)


def _feed(gp: OnlineGP, K: int, seed: int = 4) -> None:
    rng = np.random.default_rng(seed)
    gp.prepare(2)
    for k in range(K):
        x = StepInput(2)
        x.qdd_last[:], x.qd[:], x.q[:], x.t = rng.uniform(-1, 1, 2), rng.uniform(-1, 1, 2), rng.uniform(-1, 1, 2), 0.01 * k
        gp.predict_step(x, np.zeros(2), np.zeros(2))
        x.H0[:] = [[2.0, 0.3], [0.3, 1.0]]
        gp.after_step(x, rng.normal(size=2))


def test_online_info_and_file_metadata_name_every_setting(exact, tmp_path):
    prior = SparseGP.from_exact(exact, 10)
    gp = OnlineGP(prior, *LAYOUT, budget=6, forgetting=0.99, signal_std=0.7, noise_std=0.05, seed=3, capacity=5)
    base = {"method": "online", "features": ["qdd", "qd", "q", "t"], "axes": ["j1", "j2"], "phase_periods": None,
            "prior": "offline sparse model", "scenario": None}  # fmt: skip
    settings = {"forgetting": 0.99, "signal_std": 0.7, "noise_std": 0.05, "units": "output", "seed": 3}
    assert gp.info() == {**base, "inducing_points": 10, "fourier_features": 6, **settings,
                         "unit": [float(v) for v in prior.y_std], "labels_used": 0}  # fmt: skip
    _feed(gp, 4)
    assert gp.info()["labels_used"] == 3  # a label per step after the first
    path = save_online(gp, tmp_path / "o.npz")
    with np.load(path) as f:
        meta = json.loads(str(f["meta"]))
    assert {k: v for k, v in meta.items() if k != "prior_meta"} == {
        **base,
        "format": ONLINE_FORMAT,
        "budget": 6,
        **settings,
        "labels_used": 3,
    }
    assert meta["prior_meta"]["axes"] == ["j1", "j2"]
    cold = OnlineGP(None, *LAYOUT, budget=4, signal_std=0.5, noise_std=0.1)
    assert cold.info()["inducing_points"] == 0 and cold.info()["prior"] == "none (cold start)"
    assert "scenario" not in cold.info() and cold.info()["fourier_features"] == 4
    with np.load(save_online(cold, tmp_path / "c.npz")) as f:
        assert json.loads(str(f["meta"]))["prior_meta"] is None
    assert load_online(tmp_path / "c.npz").prior is None


def test_online_series_holds_size_labels_and_time_per_step_then_nan(exact):
    gp = OnlineGP(SparseGP.from_exact(exact, 8), *LAYOUT, budget=5, signal_std=0.7, noise_std=0.05, capacity=3)
    _feed(gp, 4)
    s = gp.series(6)
    assert list(s) == ["/gp/online/size", "/gp/online/update_us"]
    names, size = s["/gp/online/size"]
    assert names == ["features", "labels"] and size.shape == (6, 2)
    np.testing.assert_array_equal(size[:3], [[5, 0], [5, 1], [5, 2]])  # labels before each step's update
    assert np.isnan(size[3:]).all()  # beyond the capacity
    names, us = s["/gp/online/update_us"]
    assert names == ["update"] and us.shape == (6, 1)
    assert np.all(us[:3] >= 0) and np.isnan(us[3:]).all()
    assert gp.series(2)["/gp/online/size"][1].shape == (2, 2)


def test_adopting_keeps_the_calibration_an_unprepared_model_has(exact):
    gp = OnlineGP(SparseGP.from_exact(exact, 8), *LAYOUT, budget=5, signal_std=0.7, noise_std=0.05)
    gp.calibration0 = np.array([0.25, 0.5])
    gp.adopt_posterior()  # never prepared: nothing learnt, the calibration and unit stay
    np.testing.assert_array_equal(gp.calibration0, [0.25, 0.5])
    _feed(gp, 5)
    innov2, unit = gp._innov2.copy(), gp.current_unit.copy()
    assert np.all(innov2 > 0)
    gp.adopt_posterior()
    np.testing.assert_array_equal(gp.calibration0, innov2)
    assert gp.calibration0 is not gp._innov2
    np.testing.assert_array_equal(gp.unit, unit)


def test_sparse_info_and_file(exact, tmp_path):
    sp = SparseGP.from_exact(exact, 9)
    info = sp.info()
    assert info["inducing_points"] == [9, 9] and info["axes"] == ["j1", "j2"]
    assert info["outputs"] == [
        {"axis": a, "constant": o.constant, "length_scale": o.length_scale.tolist(), "noise": o.noise}
        for a, o in zip(["j1", "j2"], sp.outputs, strict=True)
    ]
    sp.meta["trained_on"] = np.int64(60)  # NumPy values in the metadata are written as JSON numbers
    sp.meta["window"] = np.array([0.5, 1.5])
    back = load_sparse(save_sparse(sp, tmp_path / "s.npz"))
    assert back.meta["trained_on"] == 60 and back.meta["window"] == [0.5, 1.5] and back.meta["format"] == SPARSE_FORMAT
    a = dict(np.load(tmp_path / "s.npz"))
    a["meta"] = np.array(json.dumps({"format": "gpnft-gp-exact/3", "axes": ["j1", "j2"]}))
    np.savez(tmp_path / "e.npz", **a)
    with pytest.raises(DataError) as exc:
        load_sparse(tmp_path / "e.npz")
    assert str(exc.value) == (
        f"{tmp_path / 'e.npz'}: not a gpnft sparse GP model (format 'gpnft-gp-exact/3', expected '{SPARSE_FORMAT}')"
    )


def _npz(path) -> dict:
    with np.load(path) as f:
        return {k: f[k] for k in f.files}


def _refusal(load, tmp_path, a: dict, meta: dict | None = None) -> str:
    a = dict(a)
    if meta is not None:
        a["meta"] = np.array(json.dumps(meta))
    np.savez(tmp_path / "bad.npz", **a)
    with pytest.raises(DataError) as exc:
        load(tmp_path / "bad.npz")
    prefix = f"{tmp_path / 'bad.npz'}: "
    assert str(exc.value).startswith(prefix), str(exc.value)
    return str(exc.value)[len(prefix) :]


def test_sparse_outputs_of_different_sizes_round_trip_and_bad_arrays_are_refused(exact, tmp_path):
    from gpnft.gp.sparse import fit_output

    outs = [fit_output(exact.Xn, exact.Yn[:, j], o.constant, o.length_scale, o.noise, size) for j, (o, size)
            in enumerate(zip(exact.outputs, (9, 1), strict=True))]  # fmt: skip
    sp = SparseGP(outs, exact.x_mean, exact.x_std, exact.y_mean, exact.y_std, {**exact.meta, "method": "sparse"})
    path = save_sparse(sp, tmp_path / "s.npz")
    back = load_sparse(path)
    assert [len(o.Z) for o in back.outputs] == [9, 1]
    Xq = np.random.default_rng(6).uniform(-1, 1, (5, 7))
    for a, b in zip(sp.predict(Xq), back.predict(Xq), strict=True):
        np.testing.assert_array_equal(b, a)
    a = _npz(path)
    meta = json.loads(str(a.pop("meta")))
    for count in ([0.0, 1.0], [10.0, 1.0], [9.0, 0.5]):
        bad = {**a, "inducing_count": np.array(count)}
        assert _refusal(load_sparse, tmp_path, bad, meta) == "array shapes do not agree with each other or with the metadata"
    for key in ("x_std", "y_std", "constant", "length_scale"):
        v = a[key].copy()
        v.flat[-1] = 0.0
        assert _refusal(load_sparse, tmp_path, {**a, key: v}, meta) == "scales and hyperparameters must be positive"
    small = {**a, "constant": a["constant"] * 0 + 0.5, "length_scale": a["length_scale"] * 0 + 0.5}  # below 1 is fine
    np.savez(tmp_path / "small.npz", **small, meta=np.array(json.dumps(meta)))
    assert load_sparse(tmp_path / "small.npz").outputs[1].constant == 0.5
    L = a["L_mm"].copy()
    L[1, 0, 0] = 0.0
    assert _refusal(load_sparse, tmp_path, {**a, "L_mm": L}, meta) == "L_mm[1] is not a Cholesky factor (non-positive diagonal)"


@pytest.fixture()
def online_file(exact, tmp_path):
    prior = SparseGP.from_exact(exact, 6)
    prior.meta["trained_on"] = np.int64(60)  # a NumPy value in the prior's metadata is written as a number
    gp = OnlineGP(prior, *LAYOUT, budget=5, forgetting=0.99, signal_std=0.7, noise_std=0.05, seed=2)
    _feed(gp, 4)
    path = save_online(gp, tmp_path / "o.npz")
    a = _npz(path)
    return gp, a, json.loads(str(a.pop("meta")))


def test_a_damaged_online_file_is_refused_naming_what(online_file, tmp_path):
    gp, a, meta = online_file
    assert meta["prior_meta"]["trained_on"] == 60
    no_ls = {k: v for k, v in a.items() if k != "prior_length_scale"}
    assert _refusal(load_online, tmp_path, no_ls, meta) == "array 'prior_length_scale' is missing"
    neg = {**a, "prior_x_std": -a["prior_x_std"]}
    assert _refusal(load_online, tmp_path, neg, meta) == "scales and hyperparameters must be positive"
    short = {k: v for k, v in meta.items() if k != "budget"}
    assert _refusal(load_online, tmp_path, a, short) == "online model metadata is incomplete ('budget')"
    odd = {**meta, "units": "furlongs"}
    assert _refusal(load_online, tmp_path, a, odd) == "gp.online_units must be one of output, physical, got 'furlongs'"
    shapes = "array shapes do not agree with each other or with the metadata"
    assert _refusal(load_online, tmp_path, {**a, "W": a["W"][:, :1]}, meta) == shapes
    assert _refusal(load_online, tmp_path, {**a, "length_scale": a["length_scale"][:, :3]}, meta) == shapes
    P = a["P"].copy()
    assert np.abs(P).max() <= 1.0  # the tolerance is 1e-12 absolute here
    P[0, 1] += 1.5e-12
    assert _refusal(load_online, tmp_path, {**a, "P": P}, meta) == "array 'P' is not symmetric"
    big = 100.0 * a["P"]  # a larger P: the tolerance scales with its largest entry (1e-12 of it)
    assert np.abs(big).max() > 2.0
    big[0, 1] += 0.5e-12 * np.abs(big).max()
    np.savez(tmp_path / "big.npz", **{**a, "P": big}, meta=np.array(json.dumps(meta)))
    np.testing.assert_array_equal(load_online(tmp_path / "big.npz").P0, big)


def test_an_online_file_reads_back_its_settings_and_defaults(online_file, tmp_path):
    gp, a, meta = online_file
    back = load_online(tmp_path / "o.npz")
    assert back.labels == 3 and back.units == "output" and back.phase_periods is None
    old = {k: v for k, v in meta.items() if k not in ("units", "labels_used")}  # before these were written
    np.savez(tmp_path / "old.npz", **{**a, "unit": np.array([0.0, 2.0])}, meta=np.array(json.dumps(old)))
    back = load_online(tmp_path / "old.npz")
    assert back.units == "physical" and back.labels == 0
    np.testing.assert_array_equal(back.unit, [0.0, 2.0])  # zero is a unit the file may hold


@pytest.mark.parametrize("prior", [True, False])
def test_batch_prediction_is_the_per_step_prediction_at_the_same_state(exact, prior):
    """predict() (reports, tests) and predict_step (the loop) give the same mean and variance at one input."""
    p = SparseGP.from_exact(exact, 8) if prior else None
    gp = OnlineGP(p, *LAYOUT, budget=6, forgetting=0.98, signal_std=0.7, noise_std=0.2, seed=5)
    _feed(gp, 6, seed=8)
    rng = np.random.default_rng(9)
    for _ in range(3):
        x = StepInput(2)
        x.qdd_last[:], x.qd[:], x.q[:], x.t = rng.uniform(-1, 1, 2), rng.uniform(-1, 1, 2), rng.uniform(-1, 1, 2), 0.7
        mu, var = np.zeros(2), np.zeros(2)
        gp.predict_step(x, mu, var)  # applies the pending label first
        raw = np.concatenate([x.qdd_last, x.qd, x.q, [x.t]])
        bm, bv = gp.predict(raw)
        np.testing.assert_allclose(bm[0], mu, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(bv[0], var, rtol=1e-10, atol=1e-12)
        assert np.all(gp._innov2 > 0) and np.all(var > gp.noise_std**2 * gp.current_unit**2)
        x.H0[:] = [[2.0, 0.3], [0.3, 1.0]]
        gp.after_step(x, rng.normal(size=2))


def test_a_sparse_model_for_another_layout_is_refused_with_both_sizes(exact):
    sp = SparseGP.from_exact(exact, 5)
    with pytest.raises(DataError) as exc:
        sp.prepare(3)  # three axes: qdd, qd, q per axis and t make 10 inputs
    assert str(exc.value) == "model expects 7 inputs, the scenario layout gives 10"


def test_a_sparse_model_checks_the_scenario_it_is_used_in(exact):
    from types import SimpleNamespace

    sp = SparseGP.from_exact(exact, 5)
    sp.meta["scenario"] = "arm"
    gp = SimpleNamespace(features=["qdd", "qd", "q", "t"], phase_periods=None)
    sp.check_compatible(SimpleNamespace(name="arm", lineage=None, axes=["j1", "j2"], gp=gp), "m.npz")  # fits: no error
    with pytest.raises(DataError) as exc:
        sp.check_compatible(SimpleNamespace(name="arm", lineage=None, axes=["j1", "j3"], gp=gp), "m.npz")
    assert str(exc.value) == "m.npz: model cannot be used here: its axes are ['j1', 'j2'], the scenario's ['j1', 'j3']"


def test_phase_inputs_reach_the_sparse_and_the_online_model_and_their_file(tmp_path):
    """A model with phase inputs (sin, cos of 2 pi t / p for each period p): the per-step input layout and
    an online model's file keep the periods."""
    from gpnft.gp.exact import train_gp

    rng = np.random.default_rng(14)
    X = rng.uniform(-1.0, 1.0, (40, 9))
    Y = np.stack([np.sin(X[:, 0]) + X[:, 7], np.cos(X[:, 1]) + X[:, 8]], axis=1)
    feats = ["qdd", "qd", "q", "t", "phase"]
    meta = {"axes": ["j1", "j2"], "features": feats, "phase_periods": [2.0], "feature_names": [f"x{i}" for i in range(9)]}
    exact = train_gp(X, Y, meta, ard=False, holdout=0.0, noise_floor=1e-4, seed=0, log=lambda *_: None)
    sp = SparseGP.from_exact(exact, 6)
    sp.prepare(2)  # 2 x 3 signals, t and one sin/cos pair: 9 inputs
    x = StepInput(2)
    x.t = 0.5
    mu, var = np.zeros(2), np.zeros(2)
    sp.predict_step(x, mu, var)
    raw = np.zeros(9)
    raw[6], raw[7], raw[8] = 0.5, np.sin(np.pi * 0.5), np.cos(np.pi * 0.5)
    bm, bv = sp.predict(raw[None])
    np.testing.assert_allclose(mu, bm[0], rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(var, bv[0], rtol=1e-10, atol=1e-12)
    gp = OnlineGP(sp, feats, ["j1", "j2"], [2.0], budget=4, signal_std=0.5, noise_std=0.1)
    back = load_online(save_online(gp, tmp_path / "phase.npz"))
    assert back.phase_periods == [2.0] and back.F == 9


def test_schema_annotation_leaves_other_definitions_alone():
    from gpnft.controllers.registry import annotate_schema

    assert annotate_schema({}) == {}
    odd = {"definitions": {"CombinationConfig": {}, "Other": {"properties": {"controller": {"title": "c"}}}, "CollectConfig": {}}}
    assert annotate_schema(odd) == {
        "definitions": {"CombinationConfig": {}, "Other": {"properties": {"controller": {"title": "c"}}}, "CollectConfig": {}}
    }


def test_a_combination_of_the_scenario_is_looked_up_there():
    from types import SimpleNamespace

    from gpnft.controllers.registry import needs_model

    combo = SimpleNamespace(law="nfttsm", estimator="gp", description="")
    sc = SimpleNamespace(source="s.yaml", controllers=SimpleNamespace(combinations={"my-gp": combo}))
    assert needs_model("my-gp", sc) is True


@pytest.mark.parametrize("every", [2, 3])
def test_sparse_variance_every_k_steps_holds_the_last_computed_variance(exact, every):
    """variance_every = k: the mean at every step, the variance at steps 0, k, 2k, ... and held in between."""
    sp = SparseGP.from_exact(exact, 8)
    sp.variance_every = every
    sp.prepare(2)
    rng = np.random.default_rng(15)
    held = None
    for k in range(7):
        x = StepInput(2)
        x.qdd_last[:], x.qd[:], x.q[:], x.t = rng.uniform(-1, 1, 2), rng.uniform(-1, 1, 2), rng.uniform(-1, 1, 2), 0.2
        mu, var = np.zeros(2), np.zeros(2)
        sp.predict_step(x, mu, var)
        bm, bv = sp.predict(np.concatenate([x.qdd_last, x.qd, x.q, [x.t]])[None])
        if k % every == 0:
            held = bv[0]
        np.testing.assert_allclose(mu, bm[0], rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(var, held, rtol=1e-10, atol=1e-12)
        assert k % every == 0 or not np.allclose(var, bv[0], rtol=1e-6)  # held, not recomputed


def test_a_sparse_model_of_one_point_per_output_and_its_refusals(exact):
    one = SparseGP.from_exact(exact, 1)
    assert [len(o.Z) for o in one.outputs] == [1, 1]
    assert {k: one.meta[k] for k in ("method", "size", "points_trained_on")} == {
        "method": "sparse",
        "size": 1,
        "points_trained_on": 60,
    }
    with pytest.raises(DataError) as exc:
        SparseGP.from_exact(exact, 0)
    assert str(exc.value) == "gp.size must be >= 1, got 0"
    gp = OnlineGP(None, *LAYOUT, budget=4)
    with pytest.raises(DataError) as exc:
        gp.prepare(3)
    assert str(exc.value) == "the online GP was built for 2 axes, the plant has 3"


def test_the_models_save_and_load_through_their_protocol_methods(exact, tmp_path):
    """``model.save`` / ``Type.load`` (what api.save_model and the loaders call) write and read the
    same file as the module functions: predictions bit for bit, and the online GP's seed."""
    sp = SparseGP.from_exact(exact, 8)
    assert sp.save(tmp_path / "s.npz") == tmp_path / "s.npz"
    rng = np.random.default_rng(11)
    Xq = rng.uniform(-1, 1, (5, 7))
    for got, want in zip(SparseGP.load(tmp_path / "s.npz").predict(Xq), sp.predict(Xq), strict=True):
        np.testing.assert_array_equal(got, want)
    gp = OnlineGP(sp, *LAYOUT, budget=6, forgetting=0.99, signal_std=0.7, noise_std=0.05, seed=7)
    _feed(gp, 5)
    assert gp.save(tmp_path / "o.npz") == tmp_path / "o.npz"
    back = OnlineGP.load(tmp_path / "o.npz")
    assert back.seed == 7 and back.info()["seed"] == 7
    back.prepare(2)
    for got, want in zip(back.predict(Xq), gp.predict(Xq), strict=True):
        np.testing.assert_array_equal(got, want)


def test_an_online_model_checks_the_scenario_through_its_prior(exact):
    """With an offline prior, the online GP refuses what its prior refuses (same message, naming the
    file); a cold-start online GP has no scenario of its own to check."""
    from types import SimpleNamespace

    sp = SparseGP.from_exact(exact, 5)
    sp.meta["scenario"] = "arm"
    gp_cfg = SimpleNamespace(features=["qdd", "qd", "q", "t"], phase_periods=None)
    elsewhere = SimpleNamespace(name="arm", lineage=None, axes=["j1", "j3"], gp=gp_cfg)
    fits = SimpleNamespace(name="arm", lineage=None, axes=["j1", "j2"], gp=gp_cfg)
    warm = OnlineGP(sp, *LAYOUT, budget=6, forgetting=0.99, signal_std=0.7, noise_std=0.05)
    warm.check_compatible(fits, "o.npz")
    with pytest.raises(DataError) as exc:
        warm.check_compatible(elsewhere, "o.npz")
    assert str(exc.value) == "o.npz: model cannot be used here: its axes are ['j1', 'j2'], the scenario's ['j1', 'j3']"
    OnlineGP(None, *LAYOUT, budget=6, forgetting=0.99, signal_std=0.7, noise_std=0.05).check_compatible(elsewhere, "o.npz")


def test_the_sparse_fit_step_sparsifies_an_exact_model_and_keeps_a_sparse_one(exact):
    from types import SimpleNamespace

    from gpnft.gp.sparse import _fit

    sc = SimpleNamespace(gp=SimpleNamespace(size=5))
    sp = _fit(sc, exact)
    assert isinstance(sp, SparseGP) and [len(o.Z) for o in sp.outputs] == [5, 5]
    assert _fit(sc, sp) is sp


def test_the_online_fit_step_builds_the_gp_the_scenario_describes(exact, arm_path):
    """The scenario's gp section reaches the online GP it trains: every setting, the run's length as the
    series' capacity, the scenario file as source, and the sparse posterior of the trained model as prior
    (none for a cold start)."""
    from gpnft.api import load_scenario
    from gpnft.gp.online import _fit

    sets = ["gp.method=online", "gp.size=6", "gp.budget=12", "gp.forgetting=0.97", "gp.online_signal_std=0.4",
            "gp.online_noise_std=0.03", "gp.online_units=physical", "gp.online_length_scale=1.5", "gp.seed=9"]  # fmt: skip
    sc = load_scenario(arm_path, sets)
    assert sc.axes == ["j1", "j2"] and sc.gp.features == ["qdd", "qd", "q", "t"]
    warm, cold = _fit(sc, exact), _fit(sc, None)
    assert isinstance(warm.prior, SparseGP) and [len(o.Z) for o in warm.prior.outputs] == [6, 6] and cold.prior is None
    for gp in (warm, cold):
        assert (gp.D, gp.forgetting, gp.signal_std, gp.noise_std, gp.units, gp.seed) == (12, 0.97, 0.4, 0.03, "physical", 9)
        assert gp.capacity == sc.steps and gp.phase_periods is None and gp.axes == ["j1", "j2"]
    np.testing.assert_array_equal(warm.length_scale, np.full((1, 7), 1.5))
    np.testing.assert_array_equal(warm.Omega, OnlineGP(warm.prior, *LAYOUT, budget=12, length_scale=1.5, seed=9).Omega)
    bad = load_scenario(arm_path, ["gp.method=online", "gp.cold_length_scale=[1.0, 2.0]"])
    with pytest.raises(DataError) as exc:
        _fit(bad, None)  # the refusal names the scenario file
    assert str(exc.value) == f"{bad.source}: gp.cold_length_scale needs 1 or 7 values (one per GP input), got 2"


def test_an_online_gp_built_in_code_has_the_gp_sections_defaults():
    """OnlineGP's keyword defaults (the API) are the scenario's gp-section defaults (the YAML), so a model
    made in code and one made from a scenario that leaves them out are the same."""
    import dataclasses

    from gpnft.gp.config import GPConfig

    d = {f.name: f.default for f in dataclasses.fields(GPConfig)}
    gp = OnlineGP(None, *LAYOUT)
    assert (gp.D, gp.forgetting, gp.signal_std, gp.noise_std, gp.seed, gp.units) == (
        d["budget"], d["forgetting"], d["online_signal_std"], d["online_noise_std"], d["seed"], d["online_units"])  # fmt: skip
    assert gp.capacity == 0 and d["cold_length_scale"] is None and d["online_length_scale"] is None
    np.testing.assert_array_equal(gp.length_scale, np.ones((1, 7)))  # cold start, no length scale given: 1
    np.testing.assert_array_equal(gp.Omega, OnlineGP(None, *LAYOUT, seed=0, budget=d["budget"]).Omega)


def test_the_random_fourier_basis_implies_the_mean_of_the_outputs_rbf_kernels():
    """(2/D) Σ cos(ω·x + β) cos(ω·y + β) → mean_j exp(-|x - y|²_j / 2) for ω drawn from the outputs'
    spectra in turn and β ~ U(0, 2π) (Rahimi & Recht): with D = 40 000 features the sampling error is
    ~0.007, so 0.03 is over four of its standard deviations (seeded)."""
    from gpnft.gp.online_basis import draw_basis

    ls = np.array([[0.5, 1.0], [2.0, 0.7]])
    omega, beta = draw_basis(3, 40_000, ls)
    assert omega.shape == (40_000, 2) and np.all((beta >= 0.0) & (beta < 2 * np.pi))
    pts = np.array([[0.0, 0.0], [0.3, -0.2], [1.0, 0.5], [-0.6, 0.9]])
    phi = np.sqrt(2.0 / len(beta)) * np.cos(pts @ omega.T + beta)
    d2 = ((pts[:, None, :] - pts[None, :, :]) / ls[:, None, None, :]) ** 2  # (outputs, points, points, F)
    want = np.exp(-0.5 * d2.sum(axis=-1)).mean(axis=0)
    np.testing.assert_allclose(phi @ phi.T, want, rtol=0, atol=0.03)
