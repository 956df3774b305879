"""The online GP-NFTTSM on the arm's robustness scenarios against u_wGPR and PID, IAE per joint.

    python benchmarks/online_robustness.py --model runs/arm/model.npz

For each of arm, arm_square_w2/w4/w6 and arm_load: the online GP with the model as prior and from a
cold start, NFTTSM without compensation (u_wGPR) and PID, full runs; prints the IAE (rad s) of j1 and
j2 and whether both online variants beat both baselines on both joints (docs/gp-speed.md).
"""

from __future__ import annotations

import argparse

from gpnft.plants.scenario import load_scenario
from gpnft.sim.runner import make_controller, run_controller

SCENARIOS = ("arm", "arm_square_w2", "arm_square_w4", "arm_square_w6", "arm_load")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", required=True, help="exact GP model of the arm (gpnft train)")
    args = ap.parse_args()
    runs = (("online, prior", "gp-nfttsm", args.model), ("online, cold", "gp-nfttsm", None), ("u_wGPR", "nfttsm", None),
            ("PID", "pid", None))  # fmt: skip
    print("| scenario | " + " | ".join(label for label, _, _ in runs) + " | online beats both |")
    print("|---" * (len(runs) + 2) + "|")
    for cfg in SCENARIOS:
        sc = load_scenario(cfg, ["gp.online=true"])
        iae = {}
        for label, name, model in runs:
            res = run_controller(sc, make_controller(name, sc, model))
            iae[label] = [res.metrics["axes"][a]["IAE"] for a in sc.axes]
        online = [max(iae["online, prior"][i], iae["online, cold"][i]) for i in range(2)]
        beats = all(online[i] < min(iae["u_wGPR"][i], iae["PID"][i]) for i in range(2))
        cells = " | ".join(f"{v[0]:.4g} / {v[1]:.4g}" for v in iae.values())
        print(f"| {cfg} | {cells} | {'yes' if beats else 'no'} |")


if __name__ == "__main__":
    main()
