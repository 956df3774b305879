# The shipped 7-DoF arm (models/arm7.xml) tracing a circle with its flange, orientation held: a task-space
# reference turned into joint references by inverse kinematics on the true kinematics at load
# (docs/your-own-robot.md, "Cartesian references"). Everything else as configs/arm7.yaml.
extends: arm7.yaml
name: arm7_circle
description: 7-DoF arm, flange on a circle (r = 0.1 m, 0.5 Hz) in a horizontal plane, orientation held

reference:
  frame: flange                    # a site or a body of the model
  position:                        # m, world frame, formulas of t: r = 0.1 m, 0.5 Hz (pi rad/s)
    - "0.45 + 0.1*cos(pi*t)"
    - "0.1*sin(pi*t)"
    - "0.5"
  orientation: hold                # the flange's orientation at the start posture
  posture: home                    # null-space target of the redundant joint: keyframe 'home'
  # simulation.q0: by IK at t = 0 from the posture (unless given)

metrics:
  position_threshold: 1.0e-3
  velocity_threshold: 1.0e-2
  task_settle_time: 2.0            # s: task-space maxima over t >= 2 s
