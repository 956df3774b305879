# configs/ur5e_servo.yaml on tests/assets/ur5e_2f85.xml (the same UR5e carrying a Robotiq 2F-85 with its four-bar
# linkages closed by connect constraints): only the arm joints listed, the gripper held open; nothing else changed.
# (configs/ur5e_servo.yaml: a published-style 6-DoF arm, unchanged: <position> servos, armature 0.1 on every joint,
# a last wrist link of ~1.3e-4 kg m^2): its servos become torque motors.)
name: ur5e_2f85
description: 6-DoF servo arm carrying a four-bar gripper (tests/assets/ur5e_2f85.xml), gripper held open

plant:
  kind: mjcf
  model: ur5e_2f85.xml
  joints: [shoulder_pan_joint, shoulder_lift_joint, elbow_joint, wrist_1_joint, wrist_2_joint, wrist_3_joint]
  actuator_limit: null      # the servos' forcerange: 150 / 28 N m
  nominal:
    mass_scale: 0.8
    bodies:
      upper_arm_link: {mass_scale: 1.3}
      forearm_link: {mass_scale: 0.7, com_shift: [0.0, 0.02, 0.0]}
      wrist_3_link: {mass_scale: 1.3, inertia_scale: 1.5}
    keep_armature: true     # rotor inertia 0.1 kg m^2: without it the last joint's model is ~750x too light

simulation:
  dt: 0.001
  duration: 10.0

disturbance:
  - "2*sin(t) + sin(pi*t)"
  - "2*cos(2*t) + sin(pi*t)"
  - "1.5*sin(t) + 0.5*sin(pi*t)"
  - "0.5*sin(t) + 0.25*sin(pi*t)"
  - "0.5*cos(2*t) + 0.25*sin(pi*t)"
  - "0.3*sin(t) + 0.2*sin(pi*t)"
reference:
  - "-1.4 + 0.5*sin(0.6*t)"
  - "-1.4 + 0.3*sin(0.8*t)"
  - "1.4 + 0.4*sin(0.7*t)"
  - "-1.4 + 0.4*sin(0.9*t)"
  - "-1.4 + 0.5*sin(1.0*t)"
  - "0.2 + 0.5*sin(1.1*t)"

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
    kp: [400.0, 400.0, 400.0, 100.0, 100.0, 100.0]
    ki: [200.0, 200.0, 200.0, 50.0, 50.0, 50.0]
    kd: [40.0, 40.0, 40.0, 10.0, 10.0, 10.0]

gp:
  features: [qdd, qd, q, t] # 3n + 1 = 19 inputs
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
