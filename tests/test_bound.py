"""The fixed-time bound (26) of docs/theory.md#bound against a hand computation, and its report in metrics."""

import math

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


def test_the_bound_on_three_axes_follows_its_formula_term_by_term(arm):
    """T1, T2 of Theorems 1-2 on n = 3 axes (every n^(.) factor differs from 1) with other exponents,
    computed here from the docstring's formulas; the dictionary names θ and ψ it used."""
    import dataclasses

    c = dataclasses.replace(arm.controllers.nfttsm, rho1=0.25, rho3=0.8, rho4=1.8, rho5=1.5, rho6=2.5, r=1.3, p=0.6, e=1.2)
    c = dataclasses.replace(c, alpha=2.0, beta=4.0)
    n, th, ps = 3, 0.4, 0.7
    tau1 = 2 ** ((1 + 0.25 * 1.8) / 3.6) * 1.5
    tau2 = 2 ** ((1 + 0.8 * 1.8) / 3.6) * 2.5
    T1 = 2 * 3**0.8 / ((tau1 * th) ** 1.8 * (1 - 0.45)) + 2 * 3**0.8 / ((tau2 * th) ** 1.8 * (1.44 - 1))
    pr, er = 0.6 * 1.3, 1.2 * 1.3
    T2 = 2 * 3**0.3 / (2 ** ((1 + pr) / 2) * ps * 2.0**1.3 * th * (1 - pr)) + 2 * 3**0.3 / (
        2 ** ((1 + er) / 2) * ps * 4.0**1.3 * th * (er - 1)
    )
    b = fixed_time_bound(c, n, th, ps)
    assert b == pytest.approx(
        {"theta": th, "psi": ps, "tau1": tau1, "tau2": tau2, "T1": T1, "T2": T2, "T_max": T1 + T2}, rel=1e-13
    )
    assert fixed_time_bound(dataclasses.replace(c, theta=th, psi=ps), n) == b  # θ, ψ default to the config's


def test_psi_for_and_equal_theta_psi_at_their_boundaries(arm):
    """psi_for: None when T1 alone uses the whole target (rest = 0) and when ψ would be 1, a value for a
    small positive rest; equal_theta_psi: None below T_max(1, 1), a θ near 1 just above it, even when
    the config's own θ, ψ are small (the search never reads them)."""
    import dataclasses

    c = dataclasses.replace(arm.controllers.nfttsm, theta=0.2, psi=0.2)
    # a θ where T1 + T2 - T1 == T2 in floats, so that ψ comes out as exactly 1
    th = next(
        x
        for x in (0.6, 0.61, 0.62, 0.63, 0.64, 0.65, 0.66, 0.67)
        if (lambda b: b["T1"] + b["T2"] - b["T1"] == b["T2"])(fixed_time_bound(c, 2, x, 1.0))
    )
    b1 = fixed_time_bound(c, 2, th, 1.0)
    assert psi_for(c, 2, b1["T1"], th) is None  # rest = 0
    assert psi_for(c, 2, b1["T1"] + b1["T2"], th) is None  # ψ = 1 is outside (0, 1)
    assert psi_for(c, 2, b1["T1"] + 2 * b1["T2"], th) == pytest.approx(0.5, rel=1e-12)
    strong = dataclasses.replace(c, alpha=40.0, beta=40.0)  # T2(ψ = 1) = 0.17 s: a rest below 1 s suffices
    b2 = fixed_time_bound(strong, 2, th, 1.0)
    assert b2["T2"] < 0.5
    psi = psi_for(strong, 2, b2["T1"] + 0.5, th)
    assert psi == pytest.approx(b2["T2"] / 0.5, rel=1e-12)
    top = fixed_time_bound(c, 2, 1.0 - 1e-12, 1.0 - 1e-12)["T_max"]
    assert equal_theta_psi(c, 2, top * (1 - 1e-9)) is None
    eq = equal_theta_psi(c, 2, top * (1 + 1e-6))
    assert eq is not None and 0.99 < eq < 1.0
    assert fixed_time_bound(c, 2, eq, eq)["T_max"] == pytest.approx(top * (1 + 1e-6), rel=1e-12)
    # the range is open at 1: a target one float below T_max(1 - 1e-12) is out of reach, the target equal
    # to it is reached at the top of the range; an infinite target asks for ψ = 0, outside (0, 1)
    assert equal_theta_psi(c, 2, math.nextafter(top, 0.0)) is None
    assert 1.0 - 1e-9 < equal_theta_psi(c, 2, top) < 1.0
    assert psi_for(c, 2, math.inf, th) is None


def test_bound_check_on_its_boundaries_and_the_verdict_words(arm):
    """Tp = T_max is within; a run as long as T_max that never settles is not; a shorter one is
    undetermined; verdict() names the three."""
    from gpnft.sim.bound import verdict

    c = arm.controllers.nfttsm
    T = fixed_time_bound(c, 2)["T_max"]

    def metrics(tp, duration):
        return {"duration": duration, "axes": {"j1": {"Tp": 0.1}, "j2": {"Tp": tp}}}

    assert bound_check(metrics(T, 30.0), c, 2)["within"] is True
    assert bound_check(metrics(T * (1 + 1e-12), 30.0), c, 2)["within"] is False
    assert bound_check(metrics(None, T), c, 2)["within"] is False
    assert bound_check(metrics(float("nan"), T * (1 - 1e-12)), c, 2)["within"] is None
    assert bound_check(metrics(1.0, 30.0), c, 2)["Tp_max"] == 1.0
    assert [verdict(True), verdict(False), verdict(None)] == ["yes", "no", "undetermined"]
