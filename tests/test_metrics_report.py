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
        "controller (estimator + law) per step: p50 10.2 µs, p99 20.5 µs, max 40.0 µs; p99 = 2.05 % of dt",
    ]


def test_the_bound_line_says_within_or_undetermined_and_no_timing_no_line():
    for within, said in ((True, "max Tp within it"), (None, "undetermined (run shorter than T_max)")):
        m = {**METRICS, "bound": {**METRICS["bound"], "within": within}, "timing": {"controller_us": {}}}
        lines = format_table(m).splitlines()
        assert lines[-1] == f"fixed-time bound T_max = 1.234 s (θ = 0.5, ψ = 0.25): {said}"
    m = {k: v for k, v in METRICS.items() if k not in ("bound", "timing")}
    assert format_table(m).splitlines()[-1] == "|e(T)| = 0.5, |e'(T)| = 0.25"


def test_the_markdown_table_has_a_row_per_controller_and_axis_and_the_task_space_table():
    import copy

    from gpnft.sim.metrics import markdown_table

    m = copy.deepcopy(METRICS)
    m["timing"]["over_budget"] = False
    m["axes"]["j1"].update(effort_u2=1.5, chattering=0.125)
    m["axes"]["j2"].update(effort_u2=2.5, chattering=0.375)
    m2 = {**copy.deepcopy(m), "controller": "pid"}
    m2.pop("timing")
    m["task"] = {"frame": "flange", "settle_time": 0.5, "position_max": 0.0012345, "position_IAE": 0.000321,
                 "orientation_max": 0.0123, "orientation_IAE": 0.00456}  # fmt: skip
    m2["task"] = {"frame": "flange", "settle_time": 0.75, "position_max": None, "position_IAE": 0.5}  # the header: the first's
    assert markdown_table([m, m2]).splitlines() == [
        "| controller | axis | IAE | ITAE | Tp (s) | Tv (s) | e_ss | ev_ss | ∫u² dt | max abs u | chattering "
        "| controller µs p50 / p99 | p99 % of dt |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
        "| gp-nfttsm | j1 | 0.01235 | 0.005432 | 0.457 | never | 1.23e-05 | 0.00045 | 1.5 | 12.35 | 0.125 | 10.2 / 20.5 | 2.1 |",
        "| gp-nfttsm | j2 | 2 | 3 | never | 1.000 | 0.5 | 0.25 | 2.5 | 1 | 0.375 |  |  |",
        "| pid | j1 | 0.01235 | 0.005432 | 0.457 | never | 1.23e-05 | 0.00045 | 1.5 | 12.35 | 0.125 | - | - |",
        "| pid | j2 | 2 | 3 | never | 1.000 | 0.5 | 0.25 | 2.5 | 1 | 0.375 |  |  |",
        "",
        "Tp / Tv: last time |δ1| > 0.001, 0.002 / |δ2| > 0.01, 0.5; e_ss, ev_ss: |δ1|, |δ2| at the end; chattering: RMS of "
        "u minus its 20 ms moving average over the second half; controller µs: per-step time of the estimator + law "
        "(! = p99 over simulation.controller_budget of dt).",
        "",
        "Task space (frame 'flange', forward kinematics of each run's q; maxima over t >= 0.5 s):",
        "",
        "| controller | position error max (mm) | position IAE (m s) | orientation error max (rad) | orientation IAE (rad s) |",
        "|---|---|---|---|---|",
        "| gp-nfttsm | 1.234 | 0.000321 | 0.0123 | 0.00456 |",
        "| pid | n/a | 0.5 | n/a | nan |",
    ]
    assert markdown_table([]).splitlines()[-1].startswith("Tp / Tv: last time |δ1| >  / |δ2| > ;")


def test_the_report_ends_with_the_task_space_line_and_an_over_budget_note():
    from gpnft.sim.task import format_task

    task = {"frame": "flange", "settle_time": 0.5, "position_max": 0.0012345, "position_IAE": 0.000321,
            "position_final": 0.0002, "orientation_max": 0.0123, "orientation_IAE": 0.00456}  # fmt: skip
    timing = {**METRICS["timing"], "over_budget": True, "budget_of_dt": 0.01}
    lines = format_table({**METRICS, "task": task, "timing": timing}).splitlines()
    assert lines[7:9] == ["|e(T)| = 0.5, |e'(T)| = 0.25", format_task(task)]
    assert lines[8].startswith("task frame 'flange': position error max 1.234 mm for t >= 0.5 s")
    assert lines[-1] == (
        "note: arm / gp-nfttsm: controller p99 20.5 µs = 2.1 % of dt, over the budget of 1 % (simulation.controller_budget)"
    )
