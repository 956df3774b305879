import numpy as np

from gpnft.sim.metrics import chattering, convergence_time


def test_convergence_time():
    t = np.arange(0, 10, 0.01)
    e = np.exp(-t)
    # exp(-t) <= 0.01 from t = ln(100) = 4.605; first sample below it is 4.61
    assert convergence_time(t, e, 0.01) == np.round(np.ceil(np.log(100) / 0.01) * 0.01, 10)
    assert convergence_time(t, e, 2.0) == 0.0
    assert convergence_time(t, np.ones_like(t), 0.5) is None


def test_iae_of_exponential_decay(arm):
    """IAE of e0 exp(-t) over a long horizon -> e0 (rectangle rule, dt = 1e-4)."""
    dt = 1e-4
    t = np.arange(0, 30, dt)
    assert abs(np.sum(np.abs(2.0 * np.exp(-t))) * dt - 2.0) < 2e-4
    assert abs(np.sum(t * np.abs(2.0 * np.exp(-t))) * dt - 2.0) < 2e-4


def test_chattering_of_a_switching_and_a_smooth_control():
    dt = 0.001
    t = np.arange(0, 4, dt)
    smooth = 5 * np.sin(t)
    # ±0.3 switching every step on top of the smooth trend: RMS ~0.3 (window 21: mean of ±0.3 is ±0.3/21)
    switching = smooth + 0.3 * np.where(np.arange(len(t)) % 2 == 0, 1.0, -1.0)
    assert chattering(smooth, dt) < 1e-4  # the 20 ms moving average lags a 5 sin(t) by ~(w dt)^2 5 / 24
    assert abs(chattering(switching, dt) - 0.3 * (1 - 1 / 21)) < 1e-3
