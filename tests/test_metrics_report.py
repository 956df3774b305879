"""The plain-text report of one run's metrics, line by line (``gpnft run`` prints it)."""

from gpnft.sim.metrics import format_table

METRICS = {
    "scenario": "arm", "controller": "gp-nfttsm", "steps": 2000, "duration": 2.0, "wall_s": 1.234, "status": "ok",
    "thresholds": {"position": [0.001, 0.002], "velocity": [0.01, 0.5]},
    "axes": {
        "j1": {"IAE": 0.012345, "ITAE": 0.0054321, "Tp": 0.4567, "Tv": None, "e_ss": 1.23e-5, "ev_ss": 4.5e-4,
               "max_abs_u": 12.3456, "d_rmse": 0.05, "d_rmse_ratio": 0.25, "d_in_2sigma": 0.9512},
        "j2": {"IAE": 2.0, "ITAE": 3.0, "Tp": None, "Tv": 1.0, "e_ss": 0.5, "ev_ss": 0.25, "max_abs_u": 1.0,
               "d_rmse": 0.5, "d_rmse_ratio": None, "d_in_2sigma": None},
    },
    "e_ss_norm": 0.5, "ev_ss_norm": 0.25,
    "bound": {"T_max": 1.2345, "theta": 0.5, "psi": 0.25, "within": False},
    "timing": {"controller_us": {"p50": 10.25, "p99": 20.5, "max": 40.0}, "controller_p99_of_dt": 0.0205},
}  # fmt: skip


def test_the_report_has_a_line_per_axis_its_estimate_the_bound_and_the_timing():
    assert format_table(METRICS).splitlines() == [
        "arm / gp-nfttsm: 2000 steps, 2.000 s simulated in 1.23 s wall (ok)",
        "thresholds: position 0.001, 0.002, velocity 0.01, 0.5",
        "axis          IAE       ITAE   Tp (s)   Tv (s)       e_ss      ev_ss    max|u|",
        "j1        0.01235   0.005432    0.457    never   1.23e-05    0.00045     12.35",
        "      estimate of d: RMSE 0.05 (0.250 of RMS d), 95.1% of steps inside +/-2 sigma",
        "j2              2          3    never    1.000        0.5       0.25         1",
        "      estimate of d: RMSE 0.5 (n/a of RMS d)",
        "|e(T)| = 0.5, |e'(T)| = 0.25",
        "fixed-time bound T_max = 1.234 s (θ = 0.5, ψ = 0.25): max Tp NOT within it",
        "controller (compensator + law) per step: p50 10.2 µs, p99 20.5 µs, max 40.0 µs; p99 = 2.05 % of dt",
    ]


def test_the_bound_line_says_within_or_undetermined_and_no_timing_no_line():
    for within, said in ((True, "max Tp within it"), (None, "undetermined (run shorter than T_max)")):
        m = {**METRICS, "bound": {**METRICS["bound"], "within": within}, "timing": {"controller_us": {}}}
        lines = format_table(m).splitlines()
        assert lines[-1] == f"fixed-time bound T_max = 1.234 s (θ = 0.5, ψ = 0.25): {said}"
    m = {k: v for k, v in METRICS.items() if k not in ("bound", "timing")}
    assert format_table(m).splitlines()[-1] == "|e(T)| = 0.5, |e'(T)| = 0.25"
