"""The paper's reported numbers (Tables 1-2; docs/theory.md#arm, #rendezvous), for side-by-side reports. Values per axis."""

from __future__ import annotations

# Table 1, rendezvous (x, y, z). The PID ITAE of x and y is illegible in the paper (None).
TABLE1 = {
    "gp-nfttsm": {
        "IAE": (758.9, 506.3, 393.4),
        "ITAE": (6.1e3, 3.8e3, 3.0e3),
        "Tp": (58.3, 65.2, 59.0),
        "Tv": (125.6, 145.8, 123.5),
        "e_ss_norm": 0.062,
    },
    "nfttsm": {
        "IAE": (1.1e3, 779.5, 610.5),
        "ITAE": (1.4e4, 9.2e3, 7.5e3),
        "Tp": (72.7, 84.5, 75.4),
        "Tv": (134.4, 143.8, 136.4),
        "e_ss_norm": 0.122,
    },
    "pid": {
        "IAE": (1.9e3, 1.4e3, 1.2e3),
        "ITAE": (None, None, 2.5e4),
        "Tp": (120.4, 125.3, 120.4),
        "Tv": (143.5, 146.7, 142.8),
        "e_ss_norm": 0.245,
    },
}

# Table 2, two-link arm (j1, j2).
TABLE2 = {
    "gp-nfttsm": {"IAE": (0.1192, 0.1357), "ITAE": (0.1177, 0.0485), "Tp": (0.78, 0.75), "Tv": (0.81, 0.80)},
    "eso-ntsm": {"IAE": (0.1567, 0.1624), "ITAE": (0.1268, 0.1043), "Tp": (0.92, 0.88), "Tv": (0.96, 0.91)},
    "anftsm": {"IAE": (0.4819, 0.5632), "ITAE": (0.4900, 0.3798), "Tp": (4.10, 2.10), "Tv": (4.50, 2.20)},
}

PAPER_NAMES = {
    "gp-nfttsm": "GP-NFTTSM (25)",
    "nfttsm": "u_wGPR",
    "pid": "PID",
    "eso-ntsm": "(41)",
    "anftsm": "(42)",
    "oracle-nfttsm": "oracle: (25) with the true d, one step late",
}

# Readings of the paper tried beside gpnft's default (docs/theory.md#baseline-41, #baseline-42,
# docs/reproduction.md): label -> config overrides on the arm. The first of each list is the default.
READINGS_42 = {
    "printed: |δ2|^(ξ2−1), |q| and |q'|² per joint (default)": (),
    "Lyapunov exponent |δ2|^(ξ1−1)": ("controllers.anftsm.adaptive_exponent=xi1",),
    "vector norms ‖q‖, ‖q'‖²": ("controllers.anftsm.norms=vector",),
    "|δ2|^(ξ1−1) and vector norms": ("controllers.anftsm.adaptive_exponent=xi1", "controllers.anftsm.norms=vector"),
}
READINGS_41 = {
    "derived factor (σ/γ)|δ2|^(1−γ), printed gains (default)": (),
    "printed factor (γ/σ)|δ2|^(γ−1)": ("controllers.eso_ntsm.switching_factor=printed",),
    **{
        f"K1 = K2 = {k:g} (×{k / 150:g})": (f"controllers.eso_ntsm.K1=[{k}, {k}]", f"controllers.eso_ntsm.K2=[{k}, {k}]")
        for k in (15.0, 1.5)
    },
    **{f"σ = {s:g}": (f"controllers.eso_ntsm.sigma={s}",) for s in (10.0, 6.0, 5.5, 5.0)},
    **{
        f"torque limit {a:g} / {b:g} N m": (f"plant.actuator_limit=[{a}, {b}]",)
        for a, b in ((20, 8), (12, 4.8), (11, 4.4), (10, 4))
    },
}
# law (25): the unstated initial state (q_d(0) = [0.2, 2.0] rad; gpnft starts at [1.0, 1.5])
READINGS_25 = {
    "q(0) = [1.0, 1.5] rad (default)": (),
    "q(0) = [1.0, 1.1] rad": ("simulation.q0=[1.0, 1.1]",),
    "q(0) = [1.0, 1.0] rad": ("simulation.q0=[1.0, 1.0]",),
}
# the rendezvous' thrust-limit scan (benchmarks/rendezvous_scan.py): per-axis limits in N (None: no limit)
SCAN_LIMITS = (60.0, 120.0, 265.0, 500.0, None)
SCAN_SETS = ("rendezvous", "rendezvous_paper")
SCAN_CONTROLLERS = ("gp-nfttsm", "nfttsm", "pid")
# "agrees" with a paper's number: within this relative tolerance
AGREE_TOL = 0.10
