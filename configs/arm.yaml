# Benchmark A of Li, Chen & Sun (2025), Section 5.2: two-link arm in a vertical plane.
# Every number is the paper's (docs/theory.md#arm) unless a comment says it is our choice.
name: arm
description: Two-link arm, vertical plane, true vs mis-parameterised nominal model, u_d(t) of (Sec. 5.2)
axes: [j1, j2]

plant:
  kind: two_link_arm
  model: two_link_arm.xml
  truth: {m1: 2.0, l1: 0.35, m2: 0.85, l2: 0.31}        # kg, m
  nominal: {m1: 1.5, l1: 0.34, m2: 0.5, l2: 0.30}      # the controller's model
  actuator_limit: null      # N m per joint; null = unbounded (the paper states none)
  payload_mass: null        # kg, formula of t; a real body on the tip (robustness scenarios)

simulation:
  dt: 0.001                 # s, control and MuJoCo step
  duration: 10.0            # s
  q0: [1.0, 1.5]            # rad; not stated by the paper (see docs/theory.md#arm)
  qd0: [0.0, 0.0]           # rad/s

# u_d(t) in N m and q_d(t) in rad; formulas of t (whitelist: + - * / **, sin cos exp tanh sign abs sqrt, pi)
disturbance:
  - "sin(t) + 0.25*sin(pi*t)"
  - "0.5*cos(2*t) + 0.25*sin(pi*t)"
reference:
  - "1.25 - 7/5*exp(-0.5*t) + 7/20*exp(-t)"
  - "1.25 + exp(-0.5*t) - 1/4*exp(-t)"

controllers:
  nfttsm:                   # law (25)
    alpha: 3.0
    beta: 3.0
    p: 0.7
    e: 1.1111111111111112   # 10/9
    r: 1.2
    rho1: 0.3333333333333333
    rho2: 1.2
    rho3: 0.75
    rho4: 2.0
    rho5: 2.0
    rho6: 2.0
    eps: 0.01               # floor of |δ2| inside Δ2^-1
    K_c: [5.0, 5.0]         # our choice: the paper does not state K_c
    k_var: 5.0              # K_GP = K_c + k_var * var, var = GP predictive variance of d in (rad/s^2)^2; our choice
    K_max: [20.0, 20.0]     # upper clip of K_GP (Assumption 3)
    D_bar: 2.3
    theta: 0.5518           # θ, ψ of the fixed-time bound (not printed): θ = ψ = 0.5518 gives the paper's
    psi: 0.5518             # T_max = 17.66 s; any θ in (0.467, 1) with its ψ does too (docs/fair-comparisons.md)
  pid:                      # our choice (the paper runs no PID on the arm)
    kp: [400.0, 200.0]
    ki: [200.0, 100.0]
    kd: [40.0, 20.0]
  eso_ntsm:                 # baseline (41)
    sigma: 50.0
    gamma: 1.28
    K1: [150.0, 150.0]
    K2: [150.0, 150.0]
    rho: 0.1
    observer_bandwidth: 60.0  # rad/s, our choice (not printed): poles of the ESO at -60
    xi: 0.0                 # the printed law's undefined ξ, read as an extra switching gain: off
    eps: 0.01
  anftsm:                   # baseline (42)
    xi1: 1.6666666666666667 # 5/3
    xi2: 2.0
    varsigma: 0.5
    k1: 1.0
    k2: 1.0
    k: [250.0, 250.0]
    lambda0: 0.01
    lambda1: 0.01
    lambda2: 0.01
    boundary_layer: 0.0     # 0 = sign(s) as printed
    eps: 0.01

gp:
  features: [qdd, qd, q, t] # the paper uses [qdd, qd, q]; t lets the GP separate u_d(t) (README)
  ard: true
  restarts: 0               # one ML-II start: on this arm's 7 inputs 5 starts reach one optimum (log ML spread
                            # < 2, benchmarks/bench_restarts.py) and restarts only add time (docs/gp-speed.md)
  max_points: 1005
  noise_floor: 1.0e-6
  variance_every: 1
  holdout: 0.2

collect:                    # Algorithm 1
  samples: 1005
  strategy: rollout
  seed: 0
  controller: nfttsm
  rounds: 2                 # round 2 re-collects under GP-NFTTSM with the round-1 GP (Remark 4)
  q_range: [[0.5, 0.5], [2.0, 2.5]]
  qd_range: [[-2.0, -2.0], [2.0, 2.0]]
  u_range: [[-20.0, -10.0], [30.0, 10.0]]
  t_range: [0.0, 10.0]

metrics:
  position_threshold: [1.0e-3, 1.0e-3]  # rad, for Tp
  velocity_threshold: [1.0e-2, 1.0e-2]  # rad/s, for Tv

montecarlo:                 # gpnft montecarlo: drawn per sample (grammar: gpnft/config/distributions.py)
  draw:
    plant.nominal.m1: "truth * uniform(0.7, 1.3)"   # the controller's masses and lengths, +-30 % around the truth
    plant.nominal.l1: "truth * uniform(0.7, 1.3)"
    plant.nominal.m2: "truth * uniform(0.7, 1.3)"
    plant.nominal.l2: "truth * uniform(0.7, 1.3)"
  controllers: [gp-nfttsm, nfttsm, pid, eso-ntsm]
  tp_max: 1.0               # s; with e_max, the arm's targets (Tp <= 1 s, |e(T)| <= 1e-3 rad per joint)
  e_max: [1.0e-3, 1.0e-3]   # rad
