"""The compiled kernels (gpnft/kernels) compute what the NumPy code computes.

Law (25): the only operation the two paths do not share is pow (the C library's in the compiled
code; NumPy's own SIMD pow on CPUs with AVX-512). With NumPy's power replaced by the C library's
for the NumPy path, the two are equal bit for bit, per call and along whole closed-loop runs; with
NumPy's own pow the runs agree to rounding. ``GPNFT_JIT=0`` and ``disabled()`` switch the kernels off.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import dataclasses
import os
import subprocess
import sys

import numpy as np
import pytest

import gpnft.controllers.eso_ntsm as eso_ntsm_module
import gpnft.controllers.nfttsm as nfttsm_module
from gpnft.controllers.base import StepInput
from gpnft.controllers.estimators import NoEstimate
from gpnft.controllers.nfttsm import NFTTSM
from gpnft.kernels import jit, law25
from gpnft.plants.scenario import load_scenario
from gpnft.sim.loop import simulate
from gpnft.sim.runner import make_controller
from tests.test_nfttsm_stacked import CASES as STACKED_CASES

pytestmark = [
    pytest.mark.filterwarnings("ignore::RuntimeWarning"),
    pytest.mark.skipif(not jit.enabled(), reason="numba is not importable here (kernels off)"),
]

_libm = ctypes.CDLL(ctypes.util.find_library("m"))
_libm.pow.restype = ctypes.c_double
_libm.pow.argtypes = (ctypes.c_double, ctypes.c_double)
_c_pow = np.frompyfunc(_libm.pow, 2, 1)


def libm_power(base, exponent, out):
    """np.power(base, exponent, out) with the C library's pow (NumPy's exact fast paths kept)."""
    e = np.asarray(exponent)
    if e.ndim == 0 and float(e) in nfttsm_module.FAST_EXPONENTS and law25.numpy_fast_powers():
        return np.power(base, e, out)  # NumPy's x*x, sqrt(x), 1/x (NumPy 2.0 calls pow here instead)
    with np.errstate(all="ignore"):
        out[...] = _c_pow(base, np.broadcast_to(e, np.shape(base))).astype(float)
    return out


_libm.tanh.restype = ctypes.c_double
_libm.tanh.argtypes = (ctypes.c_double,)
_c_tanh = np.frompyfunc(_libm.tanh, 1, 1)


def libm_tanh(x, out):
    """np.tanh(x, out) with the C library's tanh."""
    out[...] = _c_tanh(x).astype(float)
    return out


@pytest.fixture
def numpy_with_libm_pow(monkeypatch):
    """The NumPy paths of laws (25) and (41) with the C library's pow and tanh, as the kernels use."""
    monkeypatch.setattr(nfttsm_module, "_pow", libm_power)
    monkeypatch.setattr(eso_ntsm_module, "_pow", libm_power)
    monkeypatch.setattr(eso_ntsm_module, "_tanh", libm_tanh)


def _law_pair(cfg, n, compensated, lo, hi):
    class Fixed(NoEstimate):  # an estimator writing given (mu, var)
        name = "fixed"

        def predict_step(self, x, m, v):
            m[:] = self.mu
            v[:] = self.var

        def after_step(self, x, u, a):
            self.a = a.copy()

    out = []
    for compiled in (True, False):
        comp = Fixed() if compensated else None
        ctrl = NFTTSM(cfg, estimator=comp)
        ctx = jit.disabled() if not compiled else _nothing()
        with ctx:
            ctrl.reset(n, 1e-3, lo, hi)
        assert (ctrl._compiled is not None) == compiled
        out.append((ctrl, comp))
    return out


class _nothing:
    def __enter__(self):
        return self

    def __exit__(self, *a):
        return False


_ARM = load_scenario("arm").controllers.nfttsm
CONFIGS = {case: dataclasses.replace(_ARM, **changes) for case, changes in STACKED_CASES.items()}
CONFIGS["fast exponents"] = dataclasses.replace(_ARM, rho2=0.5, rho4=2.0, p=2.0, e=0.5)
CONFIGS["arm"] = _ARM


@pytest.mark.parametrize("name", sorted(CONFIGS))
@pytest.mark.parametrize("n", [1, 2, 7])
@pytest.mark.parametrize("compensated", [False, True])
@pytest.mark.parametrize("limits", [(-50.0, 50.0), (0.0, 3.0), (-np.inf, np.inf)])
def test_compiled_law_equals_numpy_law_bit_for_bit_with_the_same_pow(numpy_with_libm_pow, name, n, compensated, limits):
    cfg = dataclasses.replace(CONFIGS[name], K_c=[3.0] * n, K_max=[9.0] * n)
    (fast, fc), (ref, rc) = _law_pair(cfg, n, compensated, np.full(n, limits[0]), np.full(n, limits[1]))
    rng = np.random.default_rng(n)
    x = StepInput(n)
    u1, u2 = np.zeros(n), np.zeros(n)
    for trial in range(300):
        x.data[:] = rng.normal(0, 1, x.data.shape) * rng.choice([1e-9, 1e-3, 1.0, 30.0])
        if trial % 5 == 0:  # on the surface's corners: δ1 = 0 or δ2 = 0 exactly
            x.q[:] = x.qr
        if trial % 7 == 0:
            x.qd[: n // 2 + 1] = x.qrd[: n // 2 + 1]
        A = rng.normal(size=(n, n))
        x.H0[:] = A @ A.T + n * np.eye(n)
        if compensated:
            fc.mu = rc.mu = rng.normal(0, 5, n)
            fc.var = rc.var = rng.random(n) * rng.choice([0.0, 1e-3, 1e3])
        fast.compute(x, u1)
        ref.compute(x, u2)
        for a, b in ((u1, u2), (fast.s, ref.s), (fast.K, ref.K)):
            assert np.array_equal(a, b, equal_nan=True), (name, n, trial, a, b)
            assert np.array_equal(np.signbit(a), np.signbit(b))
        if compensated:
            np.testing.assert_array_equal(fc.a, rc.a)  # the nominal acceleration handed to the estimator


def test_the_pure_python_kernel_is_the_compiled_kernel():
    c = CONFIGS["arm"]
    n = 3
    C = law25.constants(dataclasses.replace(c, K_c=[3.0] * n, K_max=[9.0] * n), n, -np.ones(n), np.ones(n))
    rng = np.random.default_rng(5)
    x = StepInput(n)
    for _ in range(50):
        x.data[:] = rng.normal(size=x.data.shape)
        W1, W2, s1, s2 = np.zeros((3, n)), np.zeros((3, n)), np.zeros(n), np.zeros(n)
        law25.surface.get()(x.data, C, W1, s1)
        law25.surface.py_func(x.data, C, W2, s2)
        np.testing.assert_array_equal(W1, W2)
        np.testing.assert_array_equal(s1, s2)


RUNS = [
    ("arm", "nfttsm"),
    ("arm7", "nfttsm"),
    ("arm_encoder", "nfttsm"),
    ("rendezvous", "nfttsm"),
    ("panda_servo", "nfttsm"),
    ("ur5e_servo", "nfttsm"),
    ("arm", "pid"),
    ("arm7", "pid"),
    ("rendezvous", "pid"),
    ("arm", "eso-ntsm"),
    ("arm7", "eso-ntsm"),
    ("arm_encoder", "eso-ntsm"),
    ("rendezvous", "eso-ntsm"),
    ("arm", "eso-nfttsm"),
    ("panda_servo", "pid"),
    ("panda_servo", "eso-ntsm"),
    ("ur5e_servo", "eso-ntsm"),
]  # fmt: skip  (panda_servo, ur5e_servo: published-style MJCF, servos converted, gripper held)


# law (41) on the published-style arms, which configure no eso_ntsm section: arm7's gains (a 7-joint arm too)
ESO_GAINS = ["controllers.eso_ntsm={sigma: 50.0, gamma: 1.28, K1: 3.0, K2: 3.0, rho: 0.1, observer_bandwidth: 60.0}"]


def _run(config, controller, compiled, duration=0.5):
    sc = load_scenario(config, ESO_GAINS if config.endswith("_servo") and "eso" in controller else ())
    with jit.disabled() if not compiled else _nothing():
        return simulate(sc, make_controller(controller, sc), duration=duration, record_scene=False)


@pytest.mark.parametrize("config,controller", RUNS)
def test_closed_loop_runs_are_bit_identical_with_the_same_pow(numpy_with_libm_pow, config, controller):
    a, b = _run(config, controller, True), _run(config, controller, False)
    assert a.status == b.status == "ok"
    for f in ("q", "qd", "u", "s", "mu", "var", "d_true"):
        np.testing.assert_array_equal(getattr(a, f), getattr(b, f), err_msg=f)


@pytest.mark.parametrize("config,controller", RUNS)
def test_closed_loop_runs_agree_to_rounding_with_numpys_own_pow(config, controller):
    a, b = _run(config, controller, True), _run(config, controller, False)
    for f in ("q", "qd", "u", "s") if controller != "pid" else ("q", "qd", "u"):  # (PID has no surface: s is NaN)
        A, B = getattr(a, f), getattr(b, f)
        scale = np.abs(B).max(axis=0) + 1e-300
        assert np.all(np.abs(A - B).max(axis=0) <= 1e-9 * scale), f


@pytest.mark.parametrize("config", ["panda_servo", "arm_encoder"])
def test_closed_loop_online_gp_agrees_with_its_numpy_path_on_other_robots(config):
    """The online GP-NFTTSM (cold start: no model) for 1 s on a published-style 7-joint arm (servos
    converted, gripper held) and on the arm with encoder quantisation: the compiled step and the NumPy
    path agree to rounding along the whole run. (On ur5e_servo the cold-start loop amplifies round-off
    to percent-level differences within 50 steps, with or without this round's kernels, so it is not
    a check of the kernels.)"""
    sc = load_scenario(config, ["gp.online=true"])
    runs = []
    for compiled in (True, False):
        with jit.disabled() if not compiled else _nothing():
            runs.append(simulate(sc, make_controller("gp-nfttsm", sc), duration=1.0, record_scene=False))
    a, b = runs
    assert a.status == b.status == "ok"
    for f in ("q", "u", "mu", "var"):
        A, B = getattr(a, f), getattr(b, f)
        assert np.all(np.abs(A - B).max(axis=0) <= 1e-8 * (np.abs(B).max(axis=0) + 1e-300)), f


@pytest.mark.parametrize("n", [1, 2, 7])
@pytest.mark.parametrize("limits", [(-5.0, 5.0), (-np.inf, np.inf), (-1.0, 0.0)])
def test_compiled_pid_equals_numpy_pid_bit_for_bit(n, limits):
    """Random states, often saturated (the conditional integration's branches), 300 steps: u and the
    integral equal bit for bit; a bound of 0 (signed zero: np.clip differs) keeps the NumPy path."""
    from gpnft.controllers.pid import PID, PIDConfig

    rng = np.random.default_rng(n)
    cfg = PIDConfig(kp=list(rng.uniform(1, 50, n)), ki=list(rng.uniform(0, 20, n)), kd=list(rng.uniform(0, 5, n)))
    lo, hi = np.full(n, limits[0]), np.full(n, limits[1])
    pair = []
    for compiled in (True, False):
        ctrl = PID(cfg)
        with jit.disabled() if not compiled else _nothing():
            ctrl.reset(n, 1e-3, lo, hi)
        pair.append(ctrl)
    a, b = pair
    assert (a._compiled is not None) == (limits[1] != 0.0) and b._compiled is None
    x, ua, ub, saturated = StepInput(n), np.zeros(n), np.zeros(n), False
    for _ in range(300):
        x.data[:] = rng.normal(scale=0.3, size=x.data.shape)
        a.compute(x, ua)
        b.compute(x, ub)
        np.testing.assert_array_equal(ua, ub)
        np.testing.assert_array_equal(a.integral, b.integral)
        saturated |= bool(np.any((ub == lo) | (ub == hi)))
    assert saturated or not np.isfinite(hi[0])  # the clipped branch was exercised


LAW41_CASES = [(0.6, 0.0, "derived"), (0.5, 2.0, "derived"), (1.5, 0.3, "derived"), (1.28, 0.0, "printed"), (1.5, 0.3, "printed")]


@pytest.mark.parametrize("gamma,xi,factor", LAW41_CASES)  # 0.5: NumPy's sqrt fast path
@pytest.mark.parametrize("n", [1, 3])
def test_compiled_law41_and_observer_equal_numpy_bit_for_bit_with_the_same_libm(numpy_with_libm_pow, gamma, xi, factor, n):
    """Random states, saturating and not, 300 steps of ESO-NTSM: u, s, the estimate and the observer equal."""
    from gpnft.controllers.eso_ntsm import ESONTSM, ESONTSMConfig

    rng = np.random.default_rng(n)
    cfg = ESONTSMConfig(sigma=2.0, gamma=gamma, K1=list(rng.uniform(1, 9, n)), K2=list(rng.uniform(0, 3, n)), rho=0.05,
                        observer_bandwidth=40.0, xi=xi, switching_factor=factor)  # fmt: skip
    x = StepInput(n)
    states = []
    for _ in range(300):  # a slowly wandering state the observer follows
        x.data[:] = 0.95 * x.data + rng.normal(scale=0.002, size=x.data.shape)
        x.H0[:] = np.eye(n) * 2.0 + 0.1  # well conditioned (a saturated step solves H0 b = u)
        states.append(x.data.copy())

    def controllers(lo, hi):
        pair = []
        for compiled in (True, False):
            ctrl = ESONTSM(cfg)
            with jit.disabled() if not compiled else _nothing():
                ctrl.reset(n, 1e-3, lo, hi)
            assert (ctrl._compiled is not None) == compiled
            pair.append(ctrl)
        return pair

    free, u = controllers(np.full(n, -np.inf), np.full(n, np.inf))[1], np.zeros(n)
    peaks = []
    for data in states:
        x.data[:] = data
        free.compute(x, u)
        peaks.append(np.abs(u).max())
    limit = float(np.median(peaks))  # saturating on about half of the steps
    lo, hi = np.full(n, -limit), np.full(n, limit)
    a, b = controllers(lo, hi)
    ua, ub, saturated = np.zeros(n), np.zeros(n), 0
    for data in states:
        x.data[:] = data
        a.compute(x, ua)
        b.compute(x, ub)
        for f in ("s", "mu"):
            np.testing.assert_array_equal(getattr(a, f), getattr(b, f), err_msg=f)
        np.testing.assert_array_equal(ua, ub)
        np.testing.assert_array_equal(a.estimator.eso.Z, b.estimator.eso.Z)
        saturated += bool(np.any((ub <= lo) | (ub >= hi)))
    assert 0 < saturated < 300  # both observer branches ran


def test_gpnft_jit_0_switches_the_kernels_off():
    code = "from gpnft.kernels import jit; from gpnft.kernels.law25 import surface; print(jit.enabled(), surface.get())"
    env = {**os.environ, "GPNFT_JIT": "0"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout
    assert out.split() == ["False", "None"]


def test_disabled_block_gives_the_numpy_path_and_nests():
    ctrl = NFTTSM(CONFIGS["arm"])
    with jit.disabled():
        with jit.disabled():
            pass
        assert not jit.enabled()
        ctrl.reset(2, 1e-3, -np.ones(2), np.ones(2))
        assert ctrl._compiled is None
    ctrl.reset(2, 1e-3, -np.ones(2), np.ones(2))
    assert ctrl._compiled is not None


# ----------------------------------------------------------------------------- the online GP's step


def _online_pair(prior: bool, features, periods, every):
    from gpnft.gp.online import OnlineGP
    from gpnft.gp.sparse import SparseGP
    from tests.test_gp_online import model as model_fixture

    exact = model_fixture.__wrapped__()
    gps = []
    for compiled in (True, False):
        p = SparseGP.from_exact(exact, 12) if prior else None
        gp = OnlineGP(p, features, ["j1", "j2"], periods, budget=8, forgetting=0.995, signal_std=0.7, noise_std=0.05, capacity=50)
        gp.variance_every = every
        with jit.disabled() if not compiled else _nothing():
            gp.prepare(2)
        assert (gp._compiled is not None) == compiled
        gps.append(gp)
    return gps


@pytest.mark.parametrize("prior", [True, False])
@pytest.mark.parametrize("every", [1, 3])
@pytest.mark.parametrize("layout", ["qdd qd q t", "qdd qd q phase"])
def test_compiled_online_step_equals_the_numpy_step_to_rounding(prior, every, layout):
    """The same 50 steps (inputs, H0, u, q'') into both paths: predictions, learned W and P, labels."""
    features = layout.split()
    periods = [2.0] if "phase" in features else None
    if periods and prior:
        pytest.skip("the prior model of tests/test_gp_online.py has the t layout")
    fast, ref = _online_pair(prior, features, periods, every)
    rng = np.random.default_rng(11)
    x = StepInput(2)
    for k in range(50):
        x.q[:], x.qd[:] = rng.uniform(-1, 1, 2), rng.uniform(-1, 1, 2)
        x.qdd_last[:] = rng.normal(size=2)
        x.t = 0.01 * k
        outs = []
        for gp in (fast, ref):
            mu, var = np.zeros(2), np.zeros(2)
            gp.predict_step(x, mu, var)
            outs.append((mu, var))
        np.testing.assert_allclose(outs[0][0], outs[1][0], rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(outs[0][1], outs[1][1], rtol=1e-10, atol=1e-12)
        x.H0[:] = [[2.0 + 0.1 * k, 0.3], [0.3, 1.0]]
        u = rng.normal(size=2)
        for gp in (fast, ref):
            gp.after_step(x, u)
    assert fast.labels == ref.labels == 49
    np.testing.assert_allclose(fast.W, ref.W, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(fast.P, ref.P, rtol=1e-10, atol=1e-13)
    np.testing.assert_allclose(fast._innov2, ref._innov2, rtol=1e-10)
    np.testing.assert_array_equal(fast.series(50)["/gp/online/size"][1], ref.series(50)["/gp/online/size"][1])


def _feed_online(gps, rng, steps, k0=0):
    """The same steps (inputs, H0, u, q'') into every GP of ``gps``; returns the predictions [(mu, var)]."""
    x, outs = StepInput(2), []
    for k in range(k0, k0 + steps):
        x.q[:], x.qd[:] = rng.uniform(-1, 1, 2), rng.uniform(-1, 1, 2)
        x.qdd_last[:] = rng.normal(size=2)
        x.t = 0.01 * k
        step = []
        for gp in gps:
            mu, var = np.zeros(2), np.zeros(2)
            gp.predict_step(x, mu, var)
            step.append((mu, var))
        outs.append(step)
        x.H0[:] = [[2.0 + 0.1 * (k % 7), 0.3], [0.3, 1.0]]
        u = rng.normal(size=2)
        for gp in gps:
            gp.after_step(x, u)
    return outs


@pytest.mark.parametrize("prior", [True, False])
def test_compiled_online_step_from_an_adopted_posterior_equals_the_numpy_step(prior):
    """After adopt_posterior the prior is W0 != 0, P0 != a^2 I (the step's other branch, W0 and P0 in its
    packed constants): the next run's 40 steps agree with the NumPy path to rounding, and so do W and P."""
    fast, ref = _online_pair(prior, ["qdd", "qd", "q", "t"], None, 1)
    rng = np.random.default_rng(21)
    _feed_online((fast, ref), rng, 30)
    for gp, compiled in ((fast, True), (ref, False)):
        gp.adopt_posterior()
        with jit.disabled() if not compiled else _nothing():
            gp.prepare(2)
        assert not gp._plain and (gp._compiled is not None) == compiled
    for (m1, v1), (m2, v2) in _feed_online((fast, ref), rng, 40, k0=30):
        np.testing.assert_allclose(m1, m2, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(v1, v2, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(fast.W, ref.W, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(fast.P, ref.P, rtol=1e-10, atol=1e-13)
    assert fast.labels == ref.labels == 39


@pytest.mark.parametrize("every", [1, 3])
def test_compiled_sparse_step_equals_the_numpy_step_to_rounding(every):
    from gpnft.gp.sparse import SparseGP
    from tests.test_gp_online import model as model_fixture

    exact = model_fixture.__wrapped__()
    fast, ref = SparseGP.from_exact(exact, 20), SparseGP.from_exact(exact, 20)
    for gp, compiled in ((fast, True), (ref, False)):
        gp.variance_every = every
        with jit.disabled() if not compiled else _nothing():
            gp.prepare(2)
        assert (gp._compiled is not None) == compiled
    rng = np.random.default_rng(3)
    x = StepInput(2)
    for _ in range(40):
        x.q[:], x.qd[:], x.qdd_last[:] = rng.uniform(-1, 1, (3, 2))
        x.t = 0.3 * rng.uniform(-1, 1)
        (m1, v1), (m2, v2) = np.zeros((2, 2)), np.zeros((2, 2))
        fast.predict_step(x, m1, v1)
        ref.predict_step(x, m2, v2)
        np.testing.assert_allclose(m1, m2, rtol=1e-11, atol=1e-12)
        np.testing.assert_allclose(v1, v2, rtol=1e-9, atol=1e-12 * float(np.max(ref._prior_s)))
    assert np.all(v1 >= 0.0)


@pytest.mark.parametrize("n", [3, 6])
def test_compiled_steps_at_other_joint_counts_equal_the_numpy_steps(n):
    """A cold-start online GP and a sparse predictor of n outputs (a small exact GP on random data),
    fed the same 40 steps: compiled and NumPy paths agree to rounding."""
    from gpnft.gp.exact import train_gp
    from gpnft.gp.online import OnlineGP
    from gpnft.gp.sparse import SparseGP

    axes = [f"j{i}" for i in range(n)]
    rng = np.random.default_rng(n)
    F = 3 * n + 1
    X = rng.uniform(-1, 1, (60, F))
    Y = np.stack([np.sin(X[:, i]) + 0.1 * X[:, -1] for i in range(n)], axis=1)
    meta = {"axes": axes, "features": ["qdd", "qd", "q", "t"], "feature_names": [f"x{i}" for i in range(F)]}
    exact = train_gp(X, Y, meta, ard=False, holdout=0.0, noise_floor=1e-4, seed=0, log=lambda *_: None)
    pairs = []
    for make in (
        lambda: OnlineGP(None, ["qdd", "qd", "q", "t"], axes, None, budget=16, forgetting=0.99, noise_std=0.05),
        lambda: SparseGP.from_exact(exact, 15),
    ):
        pair = []
        for compiled in (True, False):
            gp = make()
            with jit.disabled() if not compiled else _nothing():
                gp.prepare(n)
            assert (gp._compiled is not None) == compiled
            pair.append(gp)
        pairs.append(pair)
    x = StepInput(n)
    for k in range(40):
        x.q[:], x.qd[:], x.qdd_last[:] = rng.uniform(-1, 1, (3, n))
        x.t = 0.01 * k
        A = rng.normal(size=(n, n))
        for fast, ref in pairs:
            (m1, v1), (m2, v2) = np.zeros((2, n)), np.zeros((2, n))
            fast.predict_step(x, m1, v1)
            ref.predict_step(x, m2, v2)
            scale = max(1.0, float(np.abs(m2).max()))  # a mean is a sum of O(scale) terms that may cancel
            np.testing.assert_allclose(m1, m2, rtol=1e-10, atol=1e-10 * scale)
            np.testing.assert_allclose(v1, v2, rtol=1e-9, atol=1e-12)
        x.H0[:] = A @ A.T + n * np.eye(n)
        u = rng.normal(size=n)
        for gp in pairs[0]:
            gp.after_step(x, u)


def test_split_matrix_separates_the_shared_c2_columns_and_refuses_any_other_structure():
    """u = [c, c², 1]: per output, the inducing rows share one c² row (−s²/2), the output's mean row and the
    Fourier rows have none; split_matrix returns (Wc, bsq, const) and refuses a matrix without that shape."""
    from gpnft.kernels.gp_inputs import split_matrix

    rng = np.random.default_rng(2)
    F, m1, D = 2, 3, 2  # 2 inducing rows + 1 mean row per output, 2 outputs, 2 Fourier rows
    Wu = rng.normal(size=(2 * m1 + D, 2 * F + 1))
    s = np.array([[-0.5, -0.2], [-0.1, -0.7]])
    Wu[:, F : 2 * F] = 0.0
    for j in range(2):
        Wu[j * m1 : j * m1 + m1 - 1, F : 2 * F] = s[j]
    Wc, bsq, const = split_matrix(Wu, 2, m1, 2 * m1)
    np.testing.assert_array_equal(Wc, Wu[:, :F])
    np.testing.assert_array_equal(bsq, s)
    np.testing.assert_array_equal(const, Wu[:, 2 * F])
    one = Wu[[0, 2, 3, 5, 6, 7]].copy()  # one inducing row per output: m1 = 2
    np.testing.assert_array_equal(split_matrix(one, 2, 2, 4)[1], s)
    for row, col, msg in ((1, F, "the c² columns differ within an output"),  # a second inducing row differs
                          (5, F + 1, "the c² columns differ within an output"),  # a mean row has a c² term
                          (7, F, "the Fourier rows have c² terms")):  # fmt: skip
        bad = Wu.copy()
        bad[row, col] += 0.25
        with pytest.raises(ValueError, match=f"^{msg}$"):
            split_matrix(bad, 2, m1, 2 * m1)
