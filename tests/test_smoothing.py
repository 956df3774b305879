"""Algorithm 1's zero-phase labels (gpnft/sim/smoothing.py) against MuJoCo and closed forms."""

from __future__ import annotations

import numpy as np

import gpnft
from gpnft.sim.collect import measured_labels
from gpnft.sim.smoothing import central_second_difference, smoothed_labels, zero_phase


def test_central_difference_of_mujoco_positions_is_its_acceleration():
    """Semi-implicit Euler: q_k+1 - q_k = dt q'_k+1, q'_k+1 - q'_k = dt q''_k, so the central
    second difference of the positions is MuJoCo's own q''_k (to the round-off of q / dt²)."""
    sc = gpnft.load_scenario("arm", ["simulation.duration=0.3"])
    ro = gpnft.simulate(sc, "nfttsm")
    a = central_second_difference(ro.q, ro.dt)
    np.testing.assert_allclose(a, ro.qdd[1:-1], rtol=0, atol=1e-15 * 4 / ro.dt**2 * np.abs(ro.q).max() + 1e-12)


def test_the_filter_is_exact_on_polynomials_of_its_degree_up_to_the_ends():
    dt = 1e-3
    t = np.arange(800) * dt
    x = np.stack([2.0 - t + 3 * t**2 - 5 * t**3, 0.5 * t**3], axis=1)
    np.testing.assert_allclose(zero_phase(x, dt, 0.1, 3), x, rtol=0, atol=1e-10)


def test_without_sensor_errors_the_unsmoothed_label_is_the_true_d():
    """The label before the filter, a - H0^-1 u, is d itself on exact signals, so the filter
    acts on it exactly as on d."""
    sc = gpnft.load_scenario("arm", ["simulation.duration=0.3"])
    ro = gpnft.simulate(sc, "nfttsm")
    H0 = _nominal_H0(sc, ro)
    raw = central_second_difference(ro.q, ro.dt) - np.linalg.solve(H0[1:-1], ro.u[1:-1][..., None])[..., 0]
    np.testing.assert_allclose(raw, ro.d_true[1:-1], rtol=0, atol=1e-6)
    labels = smoothed_labels(ro.q, H0, ro.u, ro.dt, window_s=0.1, polyorder=3)
    np.testing.assert_allclose(labels, zero_phase(ro.d_true[1:-1], ro.dt, 0.1, 3), rtol=0, atol=1e-6)


def _nominal_H0(sc, ro):
    from gpnft.plants.base import Plant

    p = Plant(sc)
    H, b = np.zeros((len(ro.q), 2, 2)), np.zeros(2)
    for k in range(len(ro.q)):
        p.nominal.mass_and_bias(ro.q[k], ro.qd[k], H[k], b)
    return H


def test_with_the_encoder_smoothed_labels_are_closer_to_the_true_d():
    """arm_encoder: the zero-phase labels against the causal measured ones, RMSE to the true d."""
    sc = gpnft.load_scenario("arm_encoder", ["simulation.duration=3.0"])
    ro = gpnft.simulate(sc, "nfttsm")
    _, _, _, causal = measured_labels(ro)
    _, _, _, smooth = measured_labels(ro, (sc.collect.smooth_window, sc.collect.smooth_polyorder))
    d = ro.d_true
    rmse_causal = np.sqrt(np.mean((causal - d[: len(causal)]) ** 2, axis=0))
    rmse_smooth = np.sqrt(np.mean((smooth - d[1 : 1 + len(smooth)]) ** 2, axis=0))
    assert np.all(rmse_smooth < rmse_causal), (rmse_smooth, rmse_causal)
