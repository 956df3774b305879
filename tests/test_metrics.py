"""compute_metrics on synthetic rollouts whose metrics have closed forms (docs/theory.md#metrics).

The rollouts are built directly (no simulation): e(t) = e0 exp(-a t) sampled at t_k = k dt, so
the rectangle-rule IAE and ITAE are geometric sums, Tp is where e0 exp(-a t) crosses the
threshold, and u = A sin(w t) has a closed-form sum of squares.
"""

import dataclasses
import math

import numpy as np
import pytest

from gpnft.sim.loop import Rollout
from gpnft.sim.metrics import chattering, compute_metrics, convergence_time, estimate_quality

DT = 1e-3
N = 4000  # 4 s


def _rollout(sc, **arrays):
    """A Rollout of the scenario with the given (N, n) arrays; every other required array is zeros."""
    n = sc.n
    values = {
        "scenario": sc,
        "controller": "synthetic",
        "controller_params": {},
        "axes": list(sc.axes),
        "dt": DT,
        "t": np.arange(N) * DT,
        "steps": N,
        "scene_t": np.zeros(0),
        "scene_xpos": np.zeros((0, 1, 3)),
        "scene_xquat": np.zeros((0, 1, 4)),
        "status": "ok",
        "wall_s": 1.0,
    }
    for f in dataclasses.fields(Rollout):
        required = f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
        if required and f.name not in values and f.name not in arrays:
            values[f.name] = np.zeros((N, n))
    return Rollout(**{**values, **arrays})


def _geometric(r, n):
    """sum_{k<n} r^k and sum_{k<n} k r^k."""
    s0 = (1 - r**n) / (1 - r)
    s1 = r * (1 - n * r ** (n - 1) + (n - 1) * r**n) / (1 - r) ** 2
    return s0, s1


def test_iae_itae_tp_tv_and_final_errors_of_exponential_decays(arm):
    t = np.arange(N) * DT
    e0, a = np.array([0.4, -0.25]), np.array([3.0, 1.7])
    pos = e0 * np.exp(-np.outer(t, a))
    vel = -a * pos  # the exact derivative
    qr = np.stack([1.0 + 0.1 * t, np.cos(t)], axis=1)  # any reference: only q - q_r counts
    qrd = np.stack([0.1 + 0 * t, -np.sin(t)], axis=1)
    m = compute_metrics(_rollout(arm, q=qr + pos, qr=qr, qd=qrd + vel, qrd=qrd))
    th_p, th_v = arm.metrics.position_threshold, arm.metrics.velocity_threshold
    for j, name in enumerate(arm.axes):
        got = m["axes"][name]
        s0, s1 = _geometric(math.exp(-a[j] * DT), N)
        assert got["IAE"] == pytest.approx(abs(e0[j]) * DT * s0, rel=1e-12)
        assert got["ITAE"] == pytest.approx(abs(e0[j]) * DT**2 * s1, rel=1e-12)
        # the first sample at or below the threshold: t = ceil(ln(|e0| / th) / (a dt)) dt
        tp = math.ceil(math.log(abs(e0[j]) / th_p[j]) / (a[j] * DT)) * DT
        tv = math.ceil(math.log(abs(e0[j] * a[j]) / th_v[j]) / (a[j] * DT)) * DT
        assert got["Tp"] == pytest.approx(tp, abs=1e-12)
        assert got["Tv"] == pytest.approx(tv, abs=1e-12)
        assert got["e_ss"] == pytest.approx(abs(e0[j]) * math.exp(-a[j] * (N - 1) * DT), rel=1e-12)
        assert got["ev_ss"] == pytest.approx(abs(e0[j]) * a[j] * math.exp(-a[j] * (N - 1) * DT), rel=1e-12)
    final = np.abs(e0) * np.exp(-a * (N - 1) * DT)
    assert m["e_ss_norm"] == pytest.approx(float(np.hypot(*final)), rel=1e-12)
    assert m["ev_ss_norm"] == pytest.approx(float(np.hypot(*(final * a))), rel=1e-12)  # the last sample's q' error
    assert m["duration"] == pytest.approx(N * DT)
    from gpnft.versions import versions

    assert m["versions"] == versions()  # the library versions that made the numbers


def test_convergence_time_edge_cases():
    t = np.arange(10) * 0.5
    assert convergence_time(t, np.full(10, 0.1), 0.2) == 0.0  # never above: converged from the start
    assert convergence_time(t, np.full(10, 0.3), 0.2) is None  # still above at the end
    err = np.array([3, -3, 1, 0.5, -0.3, 0.1, 0.0, 0.1, -0.1, 0.0])
    assert convergence_time(t, err, 0.2) == 2.5  # the last |e| > 0.2 is at t = 2.0 (-0.3): the next sample
    assert convergence_time(t, err, 0.3) == 2.0  # |e| = 0.3 is not above 0.3


def test_effort_and_peak_of_a_sinusoidal_control(arm):
    t = np.arange(N) * DT
    amp, w = np.array([7.0, 2.0]), np.array([2 * np.pi * 1.25, 3.0 * np.pi])
    u = amp * np.sin(np.outer(t, w))
    m = compute_metrics(_rollout(arm, u=u))
    for j, name in enumerate(arm.axes):
        x = 2 * w[j] * DT  # sum_k sin^2(k y) = n/2 - (1/2) sum_k cos(k x) with x = 2 y
        sum_cos = math.sin(N * x / 2) * math.cos((N - 1) * x / 2) / math.sin(x / 2)
        assert m["axes"][name]["effort_u2"] == pytest.approx(amp[j] ** 2 * DT * (N / 2 - sum_cos / 2), rel=1e-10)
    assert m["axes"]["j1"]["max_abs_u"] == pytest.approx(7.0, rel=1e-12)  # t = 0.2 s is a sample at a peak
    assert m["axes"]["j2"]["max_abs_u"] == pytest.approx(2.0, rel=1e-12)  # t = 1/6 s is not a sample, t = 0.5 s is
    # chattering of a sine: its centred 21-sample (0.02 s) average is D A sin(w t) with the Dirichlet
    # factor D = sin(21 w dt / 2) / (21 sin(w dt / 2)), so the residual is (1 - D) A sin(w t)
    half = t[N // 2 + 10 : N - 10]
    for j, name in enumerate(arm.axes):
        D = math.sin(21 * w[j] * DT / 2) / (21 * math.sin(w[j] * DT / 2))
        rms = (1 - D) * amp[j] * math.sqrt(np.mean(np.sin(w[j] * half) ** 2))
        assert m["axes"][name]["chattering"] == pytest.approx(rms, rel=1e-9)


def test_metrics_summary_fields(arm):
    ro = _rollout(arm)
    ro.wall_s = 0.5
    m = compute_metrics(ro)
    assert (m["scenario"], m["controller"], m["status"], m["steps"]) == ("arm", "synthetic", "ok", N)
    assert m["dt"] == DT and m["duration"] == pytest.approx(N * DT)
    assert m["thresholds"] == {"position": arm.metrics.position_threshold, "velocity": arm.metrics.velocity_threshold}
    assert m["realtime_factor"] == pytest.approx(N * DT / 0.5)
    ro.wall_s = 0.0
    assert compute_metrics(ro)["realtime_factor"] is None  # no wall time measured
    assert "bound" not in m  # the fixed-time bound is reported for law (25) only


def test_chattering_of_a_switching_and_a_linear_control():
    dt = 0.004  # the 0.02 s window is 5 samples: the centred average of +-c alternating is +-c/5
    k = np.arange(2000)
    trend = 3.0 - 0.7 * k * dt  # a linear trend is its own centred moving average
    c = 0.3
    alternating = c * np.where(k % 2 == 0, 1.0, -1.0)
    assert chattering(trend, dt) == pytest.approx(0.0, abs=1e-12)
    assert chattering(trend + alternating, dt) == pytest.approx(c * (1 - 1 / 5), rel=1e-12)
    # only the second half counts: switching in the first half alone scores 0
    assert chattering(trend + np.where(k < 1000, alternating, 0.0), dt) == pytest.approx(0.0, abs=1e-12)


def test_estimate_quality_closed_forms():
    d = np.array([1.0, -2.0, 2.0, 0.0])
    mu = d + np.array([0.1, -0.3, 0.0, 0.5])
    var = np.array([0.01, 0.01, 0.04, 0.04])  # sigma 0.1, 0.1, 0.2, 0.2: |err| <= 2 sigma at steps 0 and 2
    q = estimate_quality(d, mu, var)
    rmse = math.sqrt((0.01 + 0.09 + 0.0 + 0.25) / 4)
    assert q["d_rmse"] == pytest.approx(rmse, rel=1e-12)
    assert q["d_rmse_ratio"] == pytest.approx(rmse / math.sqrt(9 / 4), rel=1e-12)
    assert q["d_in_2sigma"] == 0.5
    assert estimate_quality(d, mu, np.zeros(4))["d_in_2sigma"] is None  # no variance: no band


def test_metrics_of_a_compensated_run_report_the_estimate(arm):
    t = np.arange(N) * DT
    d = np.stack([np.sin(t), np.cos(t)], axis=1)
    mu = d + 0.1
    m = compute_metrics(_rollout(arm, d_true=d, mu=mu, var=np.full((N, 2), 0.003)))  # 2 sigma = 0.11 > 0.1
    for name in arm.axes:
        assert m["axes"][name]["d_rmse"] == pytest.approx(0.1, rel=1e-12)
        assert m["axes"][name]["d_in_2sigma"] == 1.0
    m = compute_metrics(_rollout(arm, d_true=d, mu=mu, var=np.full((N, 2), 0.002)))  # 2 sigma = 0.089 < 0.1
    assert m["axes"]["j1"]["d_in_2sigma"] == 0.0
    m = compute_metrics(_rollout(arm, d_true=d))  # mu = 0: no estimate, nothing reported
    assert "d_rmse" not in m["axes"]["j1"]


def test_estimate_quality_at_its_boundaries():
    """A d that is zero has no ratio (RMS 0); a small d (RMS < 1) has one; an error of exactly 2σ is
    inside the band (|μ - d| <= 2σ, in exact binary fractions)."""
    zero = np.zeros(3)
    assert estimate_quality(zero, zero + 0.5, np.ones(3))["d_rmse_ratio"] is None
    d = np.array([0.25, -0.5, 0.5, 0.0])
    q = estimate_quality(d, d + 0.125, np.zeros(4))
    assert q["d_rmse_ratio"] == pytest.approx(0.125 / math.sqrt((0.0625 + 0.25 + 0.25) / 4), rel=1e-12)
    # errors 1, 1, 2, 0.5 against σ 0.5, 1, 1, 0.25: all within 2σ, the first and third exactly on it
    mu = d + np.array([1.0, 1.0, 2.0, 0.5])
    assert estimate_quality(d, mu, np.array([0.25, 1.0, 1.0, 0.0625]))["d_in_2sigma"] == 1.0


def test_chattering_of_a_signal_no_longer_than_its_window_is_zero():
    """With dt = 1 ms the window is 21 samples: a second half of 21 samples or fewer has no residual to
    measure (0), one of 23 has (its middle samples minus their moving average)."""
    dt = 1e-3
    rng = np.random.default_rng(5)
    assert chattering(rng.normal(size=42), dt) == 0.0  # second half: 21 samples, the window itself
    u = rng.normal(size=46)
    half = u[23:]
    trend = np.convolve(half, np.ones(21) / 21, mode="valid")
    assert chattering(u, dt) == pytest.approx(float(np.sqrt(np.mean((half[10:13] - trend) ** 2))), rel=1e-12)
