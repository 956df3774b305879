"""The sensor model (gpnft/plants/sensors.py) against its definitions, and its place in the closed loop."""

import math

import mujoco
import numpy as np
import pytest

from gpnft.config import SensorsConfig
from gpnft.errors import ConfigError
from gpnft.plants.scenario import load_scenario
from gpnft.plants.sensors import Sensors, lowpass_gain, resolutions
from gpnft.sim.collect import measured_labels
from gpnft.sim.loop import simulate
from gpnft.sim.runner import make_controller

HINGE, SLIDE = mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE


def _sensor(n=1, dt=1e-3, res=None, **kw):
    cfg = SensorsConfig(enabled=True, **kw)
    s = Sensors(cfg, n, dt, np.zeros(n) if res is None else np.asarray(res, float))
    return s


def _run(s, qs, qds):
    """Measured (q, q', q''_{k-1}) for sequences of true q, q' of shape (steps, n)."""
    n = qs.shape[1]
    s.reset(qs[0], qds[0])
    out = np.zeros((3, len(qs), n))
    for k in range(len(qs)):
        s.measure(qs[k], qds[k], out[0, k], out[1, k], out[2, k])
    return out


def test_quantisation_resolution_hinge_and_slide():
    cfg = SensorsConfig(enabled=True, counts_per_rev=4096, counts_per_metre=1e4)
    res = resolutions(cfg, np.array([HINGE, SLIDE]))
    assert res[0] == pytest.approx(2 * math.pi / 4096, rel=1e-15) and res[1] == pytest.approx(1e-4, rel=1e-15)
    s = Sensors(cfg, 2, 1e-3, res)
    rng = np.random.default_rng(3)
    q = rng.uniform(-3, 3, (2000, 2))
    qm = _run(s, q, np.zeros_like(q))[0]
    counts = qm / res
    assert np.max(np.abs(counts - np.rint(counts))) < 1e-9  # integer counts
    assert np.max(np.abs(qm - q) / res) <= 0.5 + 1e-9  # mid-tread: error within half a count
    assert np.max(np.abs(qm - q) / res) > 0.49  # and it uses the whole half count (not finer)
    # the error of a uniformly spread input is uniform on [-res/2, res/2]: variance res^2 / 12
    e = (qm - q) / res
    assert np.var(e[:, 0]) == pytest.approx(1 / 12, rel=0.1)


def test_position_noise_mean_and_variance_match_their_definition():
    sigma, N = 2e-3, 40000
    s = _sensor(position_noise=[sigma], seed=7)
    q = np.full((N, 1), 0.3)
    e = _run(s, q, np.zeros_like(q))[0, :, 0] - 0.3
    # sample mean ~ N(0, sigma^2/N); sample variance ~ sigma^2 (1 +- sqrt(2/(N-1))): 4 standard errors
    assert abs(e.mean()) < 4 * sigma / math.sqrt(N)
    assert abs(e.var(ddof=1) / sigma**2 - 1) < 4 * math.sqrt(2 / (N - 1))
    # seeded: the same seed gives the same draws, another seed others
    assert np.array_equal(e, _run(_sensor(position_noise=[sigma], seed=7), q, np.zeros_like(q))[0, :, 0] - 0.3)
    assert not np.array_equal(e, _run(_sensor(position_noise=[sigma], seed=8), q, np.zeros_like(q))[0, :, 0] - 0.3)


def test_velocity_noise_mean_and_variance_per_axis():
    sig, N = np.array([0.01, 0.2]), 40000
    s = _sensor(n=2, velocity_noise=list(sig), seed=1)
    qd = np.tile([1.0, -2.0], (N, 1))
    e = _run(s, np.zeros_like(qd), qd)[1] - qd
    for j in range(2):
        assert abs(e[:, j].mean()) < 4 * sig[j] / math.sqrt(N)
        assert abs(e[:, j].var(ddof=1) / sig[j] ** 2 - 1) < 4 * math.sqrt(2 / (N - 1))


def test_delay_is_exact_in_steps():
    D, steps = 3, 20
    s = _sensor(delay_steps=D)
    q = np.arange(steps, dtype=float)[:, None] + 1.0
    qd = -q
    m = _run(s, q, qd)
    expect = q[np.maximum(np.arange(steps) - D, 0)]
    assert np.array_equal(m[0], expect)
    assert np.array_equal(m[1], -expect)


def test_lowpass_step_response_is_its_closed_form():
    """Direct velocity through the low-pass: the step response is y_k = 1 - (1 - a)^k, a = dt/(τ + dt)."""
    dt, fc = 1e-3, 20.0
    a = lowpass_gain(fc, dt)
    assert a == pytest.approx(dt / (1 / (2 * math.pi * fc) + dt), rel=1e-15)
    s = _sensor(velocity_cutoff_hz=fc, dt=dt)
    steps = 300
    qd = np.ones((steps, 1))
    qd[0] = 0.0  # the filter starts at the first sample (0), then sees a unit step
    v = _run(s, np.zeros_like(qd), qd)[1, :, 0]
    k = np.arange(steps)
    assert np.allclose(v, 1 - (1 - a) ** k, rtol=0, atol=1e-14)


def test_difference_velocity_and_acceleration_of_a_parabola():
    """q = c t^2 / 2 sampled at dt: backward differences give v_k = c (k - 1/2) dt and a = c exactly."""
    dt, c, steps = 1e-3, 3.0, 50
    t = np.arange(steps) * dt
    s = _sensor(dt=dt, velocity="difference")
    m = _run(s, (0.5 * c * t**2)[:, None], (c * t)[:, None])
    assert np.allclose(m[1, 1:, 0], c * (np.arange(1, steps) - 0.5) * dt, atol=1e-10)
    assert m[2, 0, 0] == 0.0
    assert np.allclose(m[2, 2:, 0], c, atol=1e-6)  # k = 1 differences against the exact v(0) = 0


def test_config_rejects_velocity_noise_on_a_differentiated_velocity(arm_path):
    with pytest.raises(ConfigError) as err:
        load_scenario(arm_path, ["sensors.enabled=true", "sensors.velocity=difference", "sensors.velocity_noise=0.1"])
    assert str(err.value) == (
        f"{arm_path}: field 'sensors.velocity_noise': must be 0 with velocity: difference "
        "(the velocity comes from the measured position)"
    )
    with pytest.raises(ConfigError, match="sensors.acceleration_cutoff_hz.*Nyquist frequency 1/\\(2 dt\\) = 500 Hz"):
        load_scenario(arm_path, ["sensors.acceleration_cutoff_hz=600"])


def test_an_error_free_sensor_reproduces_the_exact_signals(arm_path):
    """Enabled with no error: velocity exact, and the backward difference of MuJoCo's Euler velocity
    is its acceleration of the previous step, so the closed loop matches the sensor-free one."""
    exact = load_scenario(arm_path)
    ideal = load_scenario(arm_path, ["sensors.enabled=true"])
    a = simulate(exact, make_controller("tde-nfttsm", exact), duration=1.0, record_scene=False)
    b = simulate(ideal, make_controller("tde-nfttsm", ideal), duration=1.0, record_scene=False)
    assert np.max(np.abs(a.q - b.q)) < 1e-9
    m = b.extras["measured"]
    assert np.max(np.abs(m["qdd_last"][1:] - b.qdd[:-1])) < 1e-6 * np.max(np.abs(b.qdd))
    _, _, _, d = measured_labels(b)
    assert np.max(np.abs(d - b.d_true[:-1])) < 1e-6 * np.max(np.abs(b.d_true))


def test_controllers_see_measured_signals_and_metrics_the_true_state(arm_path):
    sc = load_scenario(arm_path, ["sensors.enabled=true", "sensors.counts_per_rev=4096", "sensors.position_noise=1e-4"])
    ro = simulate(sc, make_controller("nfttsm", sc), duration=0.5, record_scene=False)
    m = ro.extras["measured"]
    res = 2 * math.pi / 4096
    counts = m["q"] / res
    assert np.max(np.abs(counts - np.rint(counts))) < 1e-9  # the controller got encoder counts
    assert 0 < np.max(np.abs(m["q"] - ro.q)) < res / 2 + 6e-4  # the rollout kept the true, unquantised q
    labels, values = ro.extras["series"]["/sensors/measured"]
    assert labels[:2] == ["q[j1]", "q[j2]"] and values.shape == (ro.steps, 6)
