"""The estimators' pass-through to their GP and what they report; the laws' parameter records; the
kernel wrapper's bookkeeping."""

import numpy as np
import pytest

from gpnft.controllers import StepInput
from gpnft.controllers.estimators import ESOEstimate, GPEstimate, NoEstimate, StepGP
from gpnft.gp.online import OnlineGP
from gpnft.kernels import jit


@pytest.fixture(scope="module")
def online():
    return OnlineGP(None, ["qdd", "qd", "q", "t"], ["j1", "j2"], None, budget=4, signal_std=0.5, noise_std=0.1, capacity=3)


def _x(seed: int) -> StepInput:
    rng = np.random.default_rng(seed)
    x = StepInput(2)
    x.qdd_last[:], x.qd[:], x.q[:], x.t = rng.uniform(-1, 1, 2), rng.uniform(-1, 1, 2), rng.uniform(-1, 1, 2), 0.3
    return x


def test_no_estimate_writes_zero_mean_and_variance():
    est = NoEstimate()
    mu, var = np.full(2, np.nan), np.full(2, np.nan)
    est.predict_step(_x(0), mu, var)
    np.testing.assert_array_equal(mu, [0.0, 0.0])
    np.testing.assert_array_equal(var, [0.0, 0.0])
    assert est.info() is None and est.series(3) == {}


def test_gp_estimate_is_its_models_prediction_and_record(online):
    online.prepare(2)  # the fixture is shared: each test prepares it
    est = GPEstimate(online)
    x = _x(1)
    mu, var, mu_ref, var_ref = np.full(2, np.nan), np.full(2, np.nan), np.zeros(2), np.zeros(2)
    est.predict_step(x, mu, var)  # the class's own method (prepare binds the model's in its place)
    online.prepare(2)
    online.predict_step(x, mu_ref, var_ref)
    np.testing.assert_array_equal(mu, mu_ref)
    np.testing.assert_array_equal(var, var_ref)
    assert np.all(var_ref > 0)
    assert est.info() == online.info()
    assert est.series(2).keys() == online.series(2).keys()

    class Bare(StepGP):  # a GP model with neither info nor series (the protocol's defaults)
        pass

    assert GPEstimate(Bare()).info() is None and GPEstimate(Bare()).series(2) == {}


def test_eso_estimate_reports_its_gps_record_or_none(online):
    online.prepare(2)
    plain, with_gp = ESOEstimate(10.0), ESOEstimate(10.0, gp=GPEstimate(online))
    assert (plain.name, with_gp.name) == ("eso", "gp+eso")
    assert plain.info() is None and plain.series(4) == {}
    assert with_gp.info() == online.info()
    s, ref = with_gp.series(4), online.series(4)
    assert s.keys() == ref.keys()
    for k in s:
        assert s[k][0] == ref[k][0] and s[k][1].shape == (4, len(ref[k][0]))


def test_the_laws_parameter_records_name_the_law():
    from gpnft.controllers.anftsm import ANFTSM, ANFTSMConfig
    from gpnft.controllers.pid import PID, PIDConfig

    pid = PIDConfig(kp=[1.0, 2.0], ki=[0.1, 0.2], kd=[0.5, 0.6])
    assert PID(pid).params() == {"law": "PID", "kp": [1.0, 2.0], "ki": [0.1, 0.2], "kd": [0.5, 0.6]}
    a = ANFTSMConfig(xi1=1.2, xi2=0.8, varsigma=0.1, k1=2.0, k2=3.0, k=[1.0, 1.5], lambda0=0.2, lambda1=0.3, lambda2=0.4)
    assert ANFTSM(a).params() == {"law": "ANFTSM (42)", **{f: getattr(a, f) for f in a.__dataclass_fields__}}


def test_a_kernel_keeps_its_function_until_compiled():
    def f(x):
        """doc of f"""
        return x + 1

    k = jit.kernel(f)
    assert isinstance(k, jit.Kernel) and k.py_func is f and k.__name__ == "f" and k.__doc__ == "doc of f"
    assert k._compiled is None
    with jit.disabled():
        assert k.get() is None
    assert jit.device(f) is f
    try:
        assert jit._DEVICES[-1] is f
    finally:
        jit._DEVICES.remove(f)


@pytest.mark.parametrize("truth", [False, True])
def test_time_delay_estimate_is_zero_first_then_the_last_steps_disturbance(truth):
    """d̂_0 = 0 whatever q''_-1 the input holds; then d̂_k = q''_k-1 - H0_k-1^-1 u_k-1 (of the true state for the oracle)."""
    from gpnft.controllers.oracle import TimeDelayEstimate

    est = TimeDelayEstimate(truth=truth)
    est.prepare(2)
    x = StepInput(2)
    x.truth = StepInput(2) if truth else None
    src = x.truth if truth else x
    other = x if truth else None
    src.qdd_last[:] = [0.4, -0.2]
    if other is not None:
        other.qdd_last[:] = [9.0, 9.0]  # the measured signals: not the oracle's
    mu, var = np.full(2, np.nan), np.full(2, np.nan)
    est.predict_step(x, mu, var)
    np.testing.assert_array_equal(mu, [0.0, 0.0])
    np.testing.assert_array_equal(var, [0.0, 0.0])
    H, u = np.array([[2.0, 0.3], [0.3, 1.0]]), np.array([0.5, -1.0])
    src.H0[:] = H
    if other is not None:
        other.H0[:] = 5 * np.eye(2)
    est.after_step(x, u)
    src.qdd_last[:] = [1.0, 2.0]
    est.predict_step(x, mu, var)
    np.testing.assert_allclose(mu, np.array([1.0, 2.0]) - np.linalg.solve(H, u), rtol=1e-14)
    np.testing.assert_array_equal(var, [0.0, 0.0])


def test_law_41_names_its_estimate_in_its_record():
    from dataclasses import asdict

    from gpnft.controllers.eso_ntsm import ESONTSM, ESONTSMConfig

    cfg = ESONTSMConfig(sigma=2.0, gamma=1.5, K1=[3.0], K2=[1.0], rho=0.1, observer_bandwidth=40.0)
    printed = ESONTSM(cfg)  # its own ESO: the printed law
    assert printed.params() == {"law": "ESO-NTSM (41)", "estimator": "eso", **asdict(cfg)}
    assert printed.has_estimate is True and printed.name == "eso-ntsm"
    bare = ESONTSM(cfg, NoEstimate(), "ntsm-bare")
    assert bare.params() == {"law": "NTSM (41)", "estimator": "none", **asdict(cfg)}
    assert bare.has_estimate is False and bare.name == "ntsm-bare"
    class AnyGP(StepGP):  # the protocol's defaults: its name only matters here
        pass

    assert ESONTSM(cfg, ESOEstimate(40.0, gp=GPEstimate(AnyGP())), "").params()["law"] == "NTSM (41)"  # gp+eso
    assert ESONTSM(cfg, ESOEstimate(40.0, gp=GPEstimate(AnyGP())), "").name == "eso-ntsm"  # an empty name: the class's


def _twin():
    return OnlineGP(None, ["qdd", "qd", "q", "t"], ["j1", "j2"], None, budget=4, signal_std=0.5, noise_std=0.1, seed=4)


def test_gp_plus_eso_feeds_the_gps_mean_forward_and_the_gp_its_labels():
    """d̂ = μ_GP + z3 with the observer driven by b = a + μ_GP (no actuator saturated), and the GP learns
    each step's label: checked against a twin GP and a plain ESO stepped by hand."""
    from gpnft.controllers.eso import ESO

    dt, bw = 1e-3, 30.0
    gp, twin = _twin(), _twin()
    est = ESOEstimate(bw, gp=GPEstimate(gp))
    est.prepare(2, dt, -100 * np.ones(2), 100 * np.ones(2))
    twin.prepare(2)
    ref = ESO(2, bw, dt)
    rng = np.random.default_rng(13)
    H = np.array([[2.0, 0.3], [0.3, 1.0]])
    for k in range(6):
        x = _x(20 + k)
        x.H0[:] = H
        mu, var, mt, vt = np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2)
        est.predict_step(x, mu, var)
        twin.predict_step(x, mt, vt)
        if k == 0:
            ref.start(x.q, x.qd)
        np.testing.assert_allclose(mu, mt + ref.z3, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(var, vt, rtol=1e-12, atol=1e-14)
        u = rng.uniform(-5, 5, 2)
        a = np.linalg.solve(H, u)
        est.after_step(x, u, a)
        twin.after_step(x, u)
        ref.update(x.q, a + mt)
    assert gp.labels == twin.labels == 5
    assert np.any(ref.z3 != 0.0)


def test_the_registry_builds_each_estimator_with_the_scenarios_bandwidth_and_law_41_with_its_name():
    from types import SimpleNamespace

    from gpnft.controllers.eso_ntsm import ESONTSMConfig
    from gpnft.controllers.registry import ESTIMATORS, LAWS

    sc = SimpleNamespace(controllers=SimpleNamespace(eso_ntsm=SimpleNamespace(observer_bandwidth=33.0)))
    model = _twin()
    both = ESTIMATORS["gp+eso"].factory(sc, model)
    assert isinstance(both, ESOEstimate) and both.bandwidth == 33.0 and both.gp.model is model and both.name == "gp+eso"
    eso = ESTIMATORS["eso"].factory(sc, None)
    assert eso.bandwidth == 33.0 and eso.gp is None and eso.name == "eso"
    assert ESTIMATORS["gp"].factory(sc, model).model is model
    cfg = ESONTSMConfig(sigma=2.0, gamma=1.5, K1=[3.0], K2=[1.0], rho=0.1, observer_bandwidth=40.0)
    bare = LAWS["ntsm41"].factory(cfg, None, "mine")
    assert bare.name == "mine" and bare.estimator.name == "none"
    assert LAWS["ntsm41"].factory(cfg, eso, "x").estimator is eso


def test_a_gp_estimate_prepared_again_without_kernels_takes_its_labels_the_numpy_way():
    """prepare binds the online GP's compiled label step when kernels run; prepared again with them off,
    that binding goes and each step's label still reaches the GP."""
    est = GPEstimate(_twin())
    lo, hi = -100 * np.ones(2), 100 * np.ones(2)
    est.prepare(2, 1e-3, lo, hi)
    with jit.disabled():
        est.prepare(2, 1e-3, lo, hi)
        assert "after_step" not in est.__dict__
        for k in range(4):
            x = _x(40 + k)
            x.H0[:] = np.eye(2)
            est.predict_step(x, np.zeros(2), np.zeros(2))
            est.after_step(x, np.ones(2), np.ones(2))
    assert est.model.labels == 3


def test_law_25_record_names_the_law_the_bound_check_looks_for_and_its_estimate():
    from dataclasses import asdict

    from gpnft.controllers.nfttsm import NFTTSM, NFTTSMConfig
    from gpnft.sim.bound import LAW_25

    cfg = NFTTSMConfig(alpha=1.0, beta=2.0, p=5.0, e=3.0, r=1.0, rho1=0.5, rho2=1.5, rho3=1.5, rho4=0.5, rho5=1.0, rho6=1.0,
                       eps=0.01, K_c=[2.0])  # fmt: skip
    bare = NFTTSM(cfg)
    assert bare.params() == {"law": LAW_25, **asdict(cfg), "estimator": "none", "compensated": False}
    assert LAW_25 == "NFTTSM (25)" and bare.has_estimate is False and bare.name == "nfttsm"
    tde = NFTTSM(cfg, ESOEstimate(20.0), "eso-25")
    assert tde.params() == {"law": LAW_25, **asdict(cfg), "estimator": "eso", "compensated": True}
    assert tde.has_estimate is True and tde.name == "eso-25"


def test_the_plain_eso_reports_its_z3_with_zero_variance():
    est = ESOEstimate(25.0)
    est.prepare(2, 1e-3, -100 * np.ones(2), 100 * np.ones(2))
    mu, var = np.full(2, np.nan), np.full(2, np.nan)
    est.predict_step(_x(50), mu, var)
    np.testing.assert_array_equal(mu, [0.0, 0.0])  # z3 starts at 0
    np.testing.assert_array_equal(var, [0.0, 0.0])
