# A published-style 7-DoF arm with a gripper, unchanged (models/panda_servo.xml: position servos, armature,
# tendon-coupled fingers): gpnft converts its servos to torque motors and holds the fingers at q0.
name: panda_servo
description: 7-DoF servo arm with gripper (models/panda_servo.xml), servos as torque motors, fingers held open

plant:
  kind: mjcf
  model: panda_servo.xml    # used as written; `gpnft describe` lists the conversions
  # joints: [joint1, ..., joint7]   # default: every hinge/slide driven by its own actuator (the fingers are held)
  actuator_limit: null      # the servos' forcerange: 87 / 12 N m
  nominal:                  # the controller's rigid-body model: masses and inertias off by tens of percent
    mass_scale: 0.8
    bodies:
      link2: {mass_scale: 1.4}
      link4: {mass_scale: 0.7, com_shift: [0.02, -0.02, 0.0]}   # m, in the body's frame
      link6: {mass_scale: 1.3, inertia_scale: 1.5}
    keep_armature: true     # rotor inertia 0.1 kg m^2 per joint: from the drive's datasheet

simulation:
  dt: 0.001                 # s
  duration: 10.0            # s
  # q0: keyframe 'home' of the model; qd0: zeros

# N m per joint, formulas of t
disturbance:
  - "2*sin(t) + sin(pi*t)"
  - "2*cos(2*t) + sin(pi*t)"
  - "1.5*sin(t) + 0.5*sin(pi*t)"
  - "2*cos(t) + sin(pi*t)"
  - "0.5*sin(t) + 0.25*sin(pi*t)"
  - "0.5*cos(2*t) + 0.25*sin(pi*t)"
  - "0.3*sin(t) + 0.2*sin(pi*t)"
# rad; starts 0.1-0.2 rad away from 'home', inside every joint's range (checked at load)
reference:
  - "0.15 + 0.5*sin(0.6*t)"
  - "0.1 + 0.3*sin(0.8*t)"
  - "0.1 + 0.4*sin(0.7*t)"
  - "-1.4 + 0.4*sin(0.9*t)"
  - "0.1 + 0.5*sin(1.0*t)"
  - "1.7 + 0.4*sin(1.1*t)"
  - "-0.6 + 0.5*sin(1.2*t)"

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

gp:
  features: [qdd, qd, q, t] # 3n + 1 = 22 inputs
  ard: true
  max_points: 1005
  variance_every: 10        # the O(N^2) variance every 10 steps (7 outputs; exact predictor only)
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
