# Benchmark B with the paper's printed law-(25) gains (Section 5.1): α = β = 1, ρ5 = ρ6 = 2, and the
# nominal orbit rate equal to the true one (the paper: "the orbital angular velocity of the target is
# precisely known"). Everything else as configs/rendezvous.yaml. The paper states no thrust limit: the
# limit here, 265 N per axis (0.88 m/s² on 300 kg), is the one at which a bang-bang approach from rest
# at 80 m has the paper's IAE on x (IAE = e0 T / 2 with T = 2 sqrt(e0 / A): docs/theory.md#rendezvous);
# benchmarks/rendezvous_scan.py flies 60 N to no limit with both gain sets (docs/reproduction.md).
extends: rendezvous.yaml
name: rendezvous_paper
description: 300 kg chaser, CW dynamics, the paper's printed gains, known orbit rate, 265 N thrust limit

plant:
  nominal: {mass: 270.0, n0: 7.2722e-5}   # -10 % mass (our choice); the orbit rate is known (the paper)
  actuator_limit: [265.0, 265.0, 265.0]   # N per axis; not stated by the paper (see above)

controllers:
  nfttsm:
    alpha: 1.0              # the paper's printed gains
    beta: 1.0
    rho5: 2.0
    rho6: 2.0

collect:
  u_range: [[-265.0, -265.0, -265.0], [265.0, 265.0, 265.0]]
