"""The fixed-time bound (26) of docs/theory.md#bound against a hand computation, and its report in metrics."""

import pytest

from gpnft.sim.bound import bound_check, equal_theta_psi, fixed_time_bound, psi_for
from gpnft.sim.runner import make_controller, run_controller


def test_bound_against_a_hand_computation_for_the_arm(arm):
    """Arm parameters (n = 2, ρ1 = 1/3, ρ3 = 3/4, ρ4 = 2, ρ5 = ρ6 = 2, r = 6/5, p = 0.7, e = 10/9, α = β = 3)
    by hand: τ1 = 2·2^(5/12) = 2.6697, τ2 = 2·2^(5/8) = 3.0844,
    T1 = [2·2/(τ1² (1 - 2/3)) + 2·2/(τ2² (3/2 - 1))]/θ² = (12/τ1² + 8/τ2²)/θ² = (1.6836 + 0.8409)/θ² = 2.5245/θ²,
    T2 = 2·2^0.2 [1/(2^0.92·3^1.2·0.16) + 1/(2^(7/6)·3^1.2·(1/3))]/(ψθ) = (2.0306 + 0.8215)/(ψθ) = 2.8521/(ψθ)."""
    c = arm.controllers.nfttsm
    for theta, psi in [(0.5, 0.5), (0.3, 0.9), (0.8, 0.2)]:
        b = fixed_time_bound(c, 2, theta, psi)
        assert b["tau1"] == pytest.approx(2.6697, rel=1e-4)
        assert b["tau2"] == pytest.approx(3.0844, rel=1e-4)
        assert b["T1"] == pytest.approx(2.5245 / theta**2, rel=2e-4)
        assert b["T2"] == pytest.approx(2.8521 / (theta * psi), rel=2e-4)
        assert b["T_max"] == pytest.approx(b["T1"] + b["T2"], rel=1e-15)


def test_the_papers_17_66_s_is_a_one_parameter_family(arm):
    c = arm.controllers.nfttsm
    eq = equal_theta_psi(c, 2, 17.66)
    assert eq == pytest.approx(0.5518, abs=1e-4)  # (2.5245 + 2.8521)/θ² = 17.66 -> θ = 0.5518
    assert fixed_time_bound(c, 2, eq, eq)["T_max"] == pytest.approx(17.66, rel=1e-9)
    for theta in (0.5, 0.7, 0.9):
        psi = psi_for(c, 2, 17.66, theta)
        assert psi == pytest.approx(2.8521 * theta / (17.66 * theta**2 - 2.5245), rel=1e-3)
        assert fixed_time_bound(c, 2, theta, psi)["T_max"] == pytest.approx(17.66, rel=1e-9)
    # below θ = (2.8521 + sqrt(2.8521² + 4·17.66·2.5245)) / (2·17.66) = 0.4674 no ψ < 1 reaches it
    assert psi_for(c, 2, 17.66, 0.46) is None and psi_for(c, 2, 17.66, 0.475) is not None


def test_metrics_report_tp_against_t_max_for_law_25_only(arm):
    res = run_controller(arm, make_controller("tde-nfttsm", arm))
    b = res.metrics["bound"]
    assert b["T_max"] == pytest.approx(fixed_time_bound(arm.controllers.nfttsm, 2)["T_max"])
    assert b["Tp_max"] == max(a["Tp"] for a in res.metrics["axes"].values())
    assert b["within"] is (b["Tp_max"] <= b["T_max"])
    # error still above the threshold at the end: undetermined before T_max, a miss after it
    fake = {"duration": 1.0, "axes": {"j1": {"Tp": None}, "j2": {"Tp": 0.5}}}
    assert bound_check(fake, arm.controllers.nfttsm, 2)["within"] is None
    fake["duration"] = 100.0
    assert bound_check(fake, arm.controllers.nfttsm, 2)["within"] is False
    pid = run_controller(arm, make_controller("pid", arm), duration=0.2)
    assert "bound" not in pid.metrics
