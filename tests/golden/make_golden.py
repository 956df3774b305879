"""Write tests/golden/short_runs.json: every shipped scenario x every model-free controller it
configures, 200 control steps, metrics at 6 significant digits (the digits the tables print).

Uses only the public API, so the same script runs on any version of gpnft; the file in the
repository was written by the code before the package restructure (issue 16). Regenerate it only
when a change is meant to change numbers, and say so in the commit:

    python tests/golden/make_golden.py > tests/golden/short_runs.json
"""

from __future__ import annotations

import json
import math

import gpnft

SCENARIOS = ("arm", "arm7", "arm_encoder", "arm_load", "arm_square_w2", "rendezvous", "rendezvous_nav")
CONTROLLERS = ("nfttsm", "pid", "eso-ntsm", "anftsm", "tde-nfttsm", "oracle-nfttsm")
METRICS = ("IAE", "ITAE", "Tp", "Tv", "e_ss", "ev_ss", "effort_u2", "max_abs_u", "chattering")
STEPS = 200


def digits(x):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return str(x)
    return f"{x:.6g}"


def short_runs() -> dict:
    out = {}
    for name in SCENARIOS:
        sc = gpnft.load_scenario(name)
        sc = gpnft.load_scenario(name, {"simulation.duration": STEPS * sc.simulation.dt})
        for ctrl in CONTROLLERS:
            try:
                m = gpnft.run(sc, ctrl).metrics
            except gpnft.GpnftError:
                continue  # not configured in this scenario
            out[f"{name}/{ctrl}"] = {
                "status": m["status"],
                "axes": {a: {k: digits(v.get(k)) for k in METRICS if k in v} for a, v in m["axes"].items()},
            }
    return out


if __name__ == "__main__":
    print(json.dumps(short_runs(), indent=1, sort_keys=True))
