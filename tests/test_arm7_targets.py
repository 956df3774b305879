"""The 7-DoF arm's targets (the table `gpnft reproduce` prints under "7-DoF arm") on a 3 s horizon.

Targets per joint, for GP-NFTTSM (online learning on, the offline GP as its prior): Tp <= 2 s,
|e(T)| <= 1e-3 rad, IAE below u_wGPR's and PID's, and within 10 % of oracle-nfttsm's IAE.
The full 10 s run is `gpnft reproduce` (its "7-DoF arm" table) or, alone,
`gpnft collect arm7 --out runs/arm7/data.npz && gpnft train runs/arm7/data.npz --out runs/arm7/model.npz
&& gpnft compare arm7 --controllers gp-nfttsm,nfttsm,pid,oracle-nfttsm -m runs/arm7/model.npz --out runs/arm7`.
CI runs this bounded form: 3 s of simulation, Algorithm 1 with 300 samples in two rounds.
"""

import pytest

import gpnft
from gpnft.studies.reproduce import ARM7_CONTROLLERS, arm7_checks

pytestmark = pytest.mark.slow

HORIZON = {"simulation.duration": 3.0, "collect.samples": 300}


def test_arm7_meets_its_targets_on_a_3_s_horizon():
    sc = gpnft.load_scenario("arm7", HORIZON)
    model = gpnft.train(gpnft.collect(sc, log=lambda *_: None), log=lambda *_: None)
    metrics = {name: gpnft.run(sc, name, model=model if name == "gp-nfttsm" else None).metrics for name in ARM7_CONTROLLERS}
    table = arm7_checks(metrics, list(sc.axes))
    rows = [line for line in table.splitlines()[2:]]
    assert len(rows) == 7
    assert all(line.endswith("| yes |") for line in rows), table
