"""Time-delay estimate and oracle against the lumped disturbance computed independently.

The reference d_k = H(q_k)^-1 (u_k + u_d(t_k) - C(q_k, q'_k) q'_k - g(q_k)) - H0(q_k)^-1 u_k
(docs/theory.md#disturbance) is built from the two-link arm's closed-form Lagrangian
(docs/theory.md#arm) with the true and the nominal parameters and from u_d(t) written out
here, not from MuJoCo or from gpnft's loop: the estimators must replay it one step late
(docs/theory.md#estimators).
"""

import numpy as np
import pytest
from test_plant import lagrangian_arm

from gpnft.plants.scenario import load_scenario
from gpnft.sim.loop import simulate
from gpnft.sim.runner import make_controller


def _reference_d(sc, ro):
    """d at every recorded step from the closed-form arm, (steps, 2)."""
    true_p, nom_p = sc.param_objects()
    t = ro.t
    ud = np.stack([np.sin(t) + 0.25 * np.sin(np.pi * t), 0.5 * np.cos(2 * t) + 0.25 * np.sin(np.pi * t)], axis=1)
    d = np.zeros_like(ro.u)
    for k in range(len(t)):
        H, b = lagrangian_arm(true_p, ro.q[k], ro.qd[k])
        H0, _ = lagrangian_arm(nom_p, ro.q[k], ro.qd[k])
        d[k] = np.linalg.solve(H, ro.u[k] + ud[k] - b) - np.linalg.solve(H0, ro.u[k])
    return d


@pytest.mark.parametrize("name", ["tde-nfttsm", "oracle-nfttsm"])
def test_estimate_is_the_independent_d_one_step_late(arm, name):
    ro = simulate(arm, make_controller(name, arm), duration=0.5, record_scene=False)
    d = _reference_d(arm, ro)
    scale = np.max(np.abs(d))
    assert scale > 5.0  # d is large here (gravity, model error): the check below is not vacuous
    np.testing.assert_allclose(ro.mu[1:], d[:-1], rtol=0, atol=1e-9 * scale)
    assert np.all(ro.mu[0] == 0.0)  # nothing to replay at the first step
    # one step late, not current: the estimate differs from its own step's d by d's change over dt
    assert np.max(np.abs(ro.mu[1:] - d[1:])) > 1e3 * 1e-9 * scale


def test_oracle_keeps_the_true_d_when_the_sensors_are_coarse(arm_path):
    sc = load_scenario(arm_path, ["sensors.enabled=true", "sensors.counts_per_rev=4096", "sensors.velocity=difference"])
    ora = simulate(sc, make_controller("oracle-nfttsm", sc), duration=0.5, record_scene=False)
    tde = simulate(sc, make_controller("tde-nfttsm", sc), duration=0.5, record_scene=False)
    d_ora, d_tde = _reference_d(sc, ora), _reference_d(sc, tde)
    np.testing.assert_allclose(ora.mu[1:], d_ora[:-1], rtol=0, atol=1e-9 * np.max(np.abs(d_ora)))
    assert np.max(np.abs(tde.mu[1:] - d_tde[:-1])) > 1.0  # TDE from 4096-count differences is far off
