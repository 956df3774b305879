# Benchmark B of Li, Chen & Sun (2025), Section 5.1: spacecraft rendezvous in CW relative motion.
name: rendezvous
description: 300 kg chaser, Clohessy-Wiltshire dynamics, thrust-limited, target at the origin
axes: [x, y, z]

plant:
  kind: cw_chaser
  model: chaser.xml
  truth: {mass: 300.0, n0: 7.2722e-5}     # kg, rad/s
  nominal: {mass: 270.0, n0: 6.5e-5}     # our mis-parameterisation: -10 % mass, -10.6 % orbit rate
  # N per axis. The paper's gains ask for ~400 m/s at 80 m and unbounded thrust, but its
  # ~60 s convergence only fits tens of newtons; u_d(t) itself reaches ~21 N per axis, so the
  # limit must exceed it with margin: 60 N (0.2 m/s^2 on 300 kg), a small-satellite thruster class.
  actuator_limit: [60.0, 60.0, 60.0]
  payload_mass: null

simulation:
  dt: 0.01                  # s
  duration: 200.0           # s
  q0: [80.0, 60.0, 50.0]    # m
  qd0: [0.0, 0.0, 0.0]
  scene_hz: 5.0

disturbance:                # N (signs: our reading of the damaged text)
  - "2*(5 + 3.5*sin(pi*t/100) - 1.5*cos(pi*t/100))"
  - "2*(-4 - 2.5*sin(pi*t/100) + cos(pi*t/100))"
  - "2*(5 + 2.5*sin(pi*t/100) - 0.5*cos(pi*t/100))"
reference: ["0", "0", "0"]

controllers:
  nfttsm:
    # alpha = beta = 1 in the paper; with 60 N that surface asks for decelerations the thrust
    # cannot give (400 m/s at 80 m). Retuned so the sliding surface is flyable under the limit.
    alpha: 0.3
    beta: 0.01
    p: 0.7
    e: 1.1111111111111112
    r: 1.2
    rho1: 0.3333333333333333
    rho2: 1.2
    rho3: 0.75
    rho4: 2.0
    rho5: 0.2
    rho6: 0.2
    eps: 0.01
    K_c: [1.0, 1.0, 1.0]
    k_var: 1.0              # var in (m/s^2)^2
    K_max: [5.0, 5.0, 5.0]
    D_bar: 2.3
  pid:                      # the paper's gains
    kp: [100.0, 100.0, 100.0]
    ki: [0.01, 0.01, 0.01]
    kd: [250.0, 250.0, 250.0]
  eso_ntsm:                 # our gains (the paper runs (41) only on the arm)
    sigma: 0.5
    gamma: 1.28
    K1: [0.5, 0.5, 0.5]
    K2: [0.05, 0.05, 0.05]
    rho: 0.1
    observer_bandwidth: 2.0
    xi: 0.0
    eps: 0.01
  anftsm:                   # our gains: the arm's k1 = k2 = 1 ask for ~200 m/s at 80 m
    xi1: 1.6666666666666667
    xi2: 2.0
    varsigma: 0.0
    k1: 0.01
    k2: 20.0
    k: [0.1, 0.1, 0.1]
    lambda0: 0.0001
    lambda1: 0.0001
    lambda2: 0.0001
    boundary_layer: 0.1
    eps: 0.01

gp:
  features: [qdd, qd, q, t]
  ard: true
  restarts: 0               # one ML-II start, as the arm (configs/arm.yaml); the reproduction's numbers stand
  max_points: 1005
  noise_floor: 1.0e-6
  variance_every: 1
  holdout: 0.2

collect:
  samples: 1005
  strategy: rollout
  seed: 0
  controller: nfttsm
  rounds: 2
  q_range: [[-10.0, -10.0, -10.0], [90.0, 70.0, 60.0]]
  qd_range: [[-3.0, -3.0, -3.0], [3.0, 3.0, 3.0]]
  u_range: [[-60.0, -60.0, -60.0], [60.0, 60.0, 60.0]]
  t_range: [0.0, 200.0]

metrics:
  position_threshold: [0.5, 0.5, 0.5]    # m, for Tp and the convergence check
  velocity_threshold: [0.05, 0.05, 0.05] # m/s, for Tv

montecarlo:                 # gpnft montecarlo: drawn per sample (grammar: gpnft/config/distributions.py)
  draw:
    plant.nominal.mass: "truth * uniform(0.7, 1.3)"  # kg, the controller's chaser mass, +-30 % around the truth
    plant.nominal.n0: "truth * uniform(0.7, 1.3)"    # rad/s, its orbit rate
  controllers: [gp-nfttsm, nfttsm, pid, eso-ntsm]
  tp_max: null              # success: settles within 0.5 m (metrics.position_threshold) before the end
