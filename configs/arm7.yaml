# A 7-DoF arm (Franka Emika Panda kinematics, Gaz et al. 2019 identified dynamics: models/arm7.xml)
# under GP-NFTTSM: the generic MJCF plant (docs/your-own-robot.md). Every number here is our choice.
name: arm7
description: 7-DoF Panda-like arm (models/arm7.xml), mis-parameterised nominal without friction, torque limits on

# axes: the model's joint names (j1..j7), in MuJoCo's DoF order, unless listed here
plant:
  kind: mjcf
  model: arm7.xml           # relative to this file, absolute, or a packaged model (models/)
  actuator_limit: null      # null = the model's own limits (gear x ctrlrange/forcerange): 87 / 12 N m
  truth:                    # the file as written, plus:
    contacts: false         # all contacts off (the default): links pass through each other and the floor
  nominal:                  # the controller's rigid-body model: masses and inertias off by tens of percent
    mass_scale: 0.8         # every body: mass x 0.8, inertia about the COM x 0.8
    bodies:
      link2: {mass_scale: 1.4}
      link4: {mass_scale: 0.7, com_shift: [0.02, -0.02, 0.0]}   # m, in the body's frame
      link6: {mass_scale: 1.3, inertia_scale: 1.5}
    keep_damping: false     # passive effects dropped: damping, friction loss, armature
    keep_frictionloss: false
    keep_armature: false

simulation:
  dt: 0.001                 # s
  duration: 10.0            # s
  # q0: keyframe 'home' of the model; qd0: zeros

# N m per joint, formulas of t; a single string applies to every joint
disturbance:
  - "2*sin(t) + sin(pi*t)"
  - "2*cos(2*t) + sin(pi*t)"
  - "1.5*sin(t) + 0.5*sin(pi*t)"
  - "2*cos(t) + sin(pi*t)"
  - "0.5*sin(t) + 0.25*sin(pi*t)"
  - "0.5*cos(2*t) + 0.25*sin(pi*t)"
  - "0.3*sin(t) + 0.2*sin(pi*t)"
# rad; starts 0.1-0.2 rad away from 'home', stays inside every joint's range (checked at load)
reference:
  - "0.15 + 0.5*sin(0.6*t)"
  - "-0.6 + 0.3*sin(0.8*t)"
  - "0.1 + 0.4*sin(0.7*t)"
  - "-2.2 + 0.4*sin(0.9*t)"
  - "0.1 + 0.5*sin(1.0*t)"
  - "1.7 + 0.4*sin(1.1*t)"
  - "0.9 + 0.5*sin(1.2*t)"

controllers:
  nfttsm:                   # law (25); the arm's parameters (configs/arm.yaml)
    alpha: 3.0
    beta: 3.0
    p: 0.7
    e: 1.1111111111111112
    r: 1.2
    rho1: 0.3333333333333333
    rho2: 1.2
    rho3: 0.75
    rho4: 2.0
    rho5: 2.0
    rho6: 2.0
    eps: 0.01
    K_c: 5.0                # scalars apply to every joint
    k_var: 5.0
    K_max: 20.0
    D_bar: 2.3
  pid:
    kp: [400.0, 400.0, 400.0, 400.0, 100.0, 100.0, 100.0]
    ki: [200.0, 200.0, 200.0, 200.0, 50.0, 50.0, 50.0]
    kd: [40.0, 40.0, 40.0, 40.0, 10.0, 10.0, 10.0]
  eso_ntsm:                 # law (41) and its ESO (also the ESO of gp-eso-* and eso-nfttsm): the arm's surface and
    sigma: 50.0             # observer; K1 = K2 = 3 instead of the arm's 150, which saturates the 87 / 12 N m
    gamma: 1.28             # actuators for seconds and does not converge here
    K1: 3.0
    K2: 3.0
    rho: 0.1
    observer_bandwidth: 60.0

gp:
  features: [qdd, qd, q, t] # 3n + 1 = 22 inputs
  ard: true
  restarts: 2               # ML-II from 3 starts (warm, median heuristic, one seeded random), the best log ML
                            # on every fitting point kept: with 22 ARD inputs one start is a lottery (docs/gp-speed.md)
  max_points: 1005
  variance_every: 10        # the offline variance every 10 steps (the online part's every step)
  size: 30                  # inducing points per output of the offline prior: with online learning 30 do as well
                            # as 100 (IAE within 0.6 % per joint, docs/gp-speed.md) at a third of the cost
  online: true              # learn d during the run, the offline GP as prior (docs/gp-speed.md). With 22 inputs
                            # the offline GP alone misses the targets (docs/your-own-robot.md); run it with
                            # --set gp.online=false, or with no model at all for a cold start

collect:
  samples: 1005
  strategy: rollout
  seed: 0
  controller: nfttsm
  rounds: 2

metrics:
  position_threshold: 1.0e-3  # rad, for Tp
  velocity_threshold: 1.0e-2  # rad/s, for Tv
