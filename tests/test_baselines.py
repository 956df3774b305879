"""Baselines (41) ESO-NTSM and (42) ANFTSM."""

import numpy as np

from gpnft.controllers import StepInput
from gpnft.controllers.anftsm import ANFTSM, ANFTSMConfig
from gpnft.controllers.eso import ESO
from gpnft.controllers.eso_ntsm import ESONTSM
from gpnft.sim.loop import simulate


def test_eso_converges_to_a_constant_disturbance_within_its_bandwidth_time():
    """q'' = b + d, d = 2.5 constant: the error dynamics have a triple pole at -ω, so after
    t = 12/ω the estimate z3 is within 1 % of d (e(t) ~ t^2 exp(-ω t) envelope)."""
    w, dt, d = 40.0, 1e-4, 2.5
    eso = ESO(1, w, dt)
    q, qd = np.zeros(1), np.zeros(1)
    eso.start(q, qd)
    b = np.array([0.3])
    steps = int(12.0 / w / dt)
    for _ in range(steps):
        eso.update(q, b)
        qd = qd + dt * (b + d)
        q = q + dt * qd
    assert abs(eso.z3[0] - d) < 0.01 * d
    # and it had not converged at 1/ω: the test distinguishes fast from slow
    eso2 = ESO(1, w, dt)
    q, qd = np.zeros(1), np.zeros(1)
    eso2.start(q, qd)
    for _ in range(int(1.0 / w / dt)):
        eso2.update(q, b)
        qd = qd + dt * (b + d)
        q = q + dt * qd
    assert abs(eso2.z3[0] - d) > 0.1 * d


def test_eso_ntsm_surface_dynamics_with_exact_estimate(arm):
    """With z3 = d and an exact model: s' = -(K1 s + K2 tanh(s/ρ)) where |δ2| > eps."""
    c = arm.controllers.eso_ntsm
    ctrl = ESONTSM(c)
    ctrl.reset(2, 1e-3, np.full(2, -np.inf), np.full(2, np.inf))
    x = StepInput(2)
    rng = np.random.default_rng(0)
    x.H0[:] = np.eye(2)
    for _ in range(10):
        x.q[:], x.qd[:] = rng.uniform(-1, 1, 2), rng.uniform(0.1, 1, 2)
        ctrl.estimator.eso.start(x.q, x.qd)
        dist = rng.normal(size=2)
        ctrl.estimator.eso.z3[:] = dist
        u = np.zeros(2)
        ctrl.compute(x, u)
        s = ctrl.s.copy()
        d2dot = u + dist  # q'' = H0^-1 u + d, q_d = 0
        sdot = x.qd + (c.gamma / c.sigma) * np.abs(x.qd) ** (c.gamma - 1) * d2dot
        np.testing.assert_allclose(sdot, -(np.asarray(c.K1) * s + np.asarray(c.K2) * np.tanh(s / c.rho)), rtol=1e-9)


def test_anftsm_adaptive_gains_never_decrease_and_stay_finite(arm):
    ctrl = ANFTSM(arm.controllers.anftsm)
    ro_gains = []

    class Recording(ANFTSM):
        def compute(self, x, u):
            super().compute(x, u)
            ro_gains.append(np.concatenate([self.b0, self.b1, self.b2]))

    rec = Recording(arm.controllers.anftsm)
    ro = simulate(arm, rec, duration=3.0, record_scene=False)
    g = np.array(ro_gains)
    assert ro.ok and np.all(np.isfinite(g))
    assert np.all(np.diff(g, axis=0) >= 0.0)
    assert np.all(g[-1] > 0.0)  # they did adapt
    del ctrl


def test_anftsm_cancels_the_nominal_model(arm):
    """At zero error with δ2 = 0 the law is the nominal inverse dynamics H0 q_d'' + C0 q' + g0."""
    cfg = ANFTSMConfig(
        xi1=5 / 3, xi2=2.0, varsigma=0.5, k1=1.0, k2=1.0, k=[250.0, 250.0], lambda0=0.01, lambda1=0.01, lambda2=0.01
    )
    ctrl = ANFTSM(cfg)
    ctrl.reset(2, 1e-3, np.full(2, -np.inf), np.full(2, np.inf))
    x = StepInput(2)
    x.q[:] = x.qr[:] = [0.4, 0.9]
    x.qd[:] = x.qrd[:] = [0.2, -0.1]
    x.qrdd[:] = [1.0, -2.0]
    x.H0[:] = [[2.0, 0.3], [0.3, 0.5]]
    x.bias0[:] = [5.0, 1.0]
    u = np.zeros(2)
    ctrl.compute(x, u)
    np.testing.assert_allclose(u, x.H0 @ x.qrdd + x.bias0, rtol=1e-12)


def test_all_controllers_converge_on_the_rendezvous_under_the_thrust_limit(rdv):
    from gpnft.sim.runner import make_controller

    for name in ("nfttsm", "pid", "eso-ntsm", "anftsm"):
        ro = simulate(rdv, make_controller(name, rdv), record_scene=False)
        assert ro.ok, name
        assert np.all(np.abs(ro.pos_error[-1]) < rdv.metrics.position_threshold), name
        assert np.all(np.abs(ro.u) <= 60.0), name
