# Robustness test of Li, Chen & Sun (2025), Sec. 5.2: the arm under a square-wave disturbance
# u_d = [w sign(sin(0.05 pi t)), w sign(sin(0.05 pi t))] N m with w = 4, over one full 40 s period.
# Everything else is configs/arm.yaml; a GP trained on 'arm' is accepted here (it never saw this u_d).
extends: arm.yaml
name: arm_square_w4
description: Two-link arm under a square-wave disturbance of amplitude 4 N m (robustness test)
simulation:
  duration: 40.0
  scene_hz: 25.0
disturbance:
  - "4*sign(sin(0.05*pi*t))"
  - "4*sign(sin(0.05*pi*t))"
collect:
  t_range: [0.0, 40.0]
