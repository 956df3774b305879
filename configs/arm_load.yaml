# Robustness test of Li, Chen & Sun (2025), Sec. 5.2: a time-varying end-effector load
# m_l = 1.4 + sin(t) kg, a real payload body (sphere, r = 3 cm) on the arm's tip whose mass
# MuJoCo sees change every step. The nominal model knows nothing of it. u_d(t) as in arm.yaml.
extends: arm.yaml
name: arm_load
description: Two-link arm carrying a time-varying tip payload m_l = 1.4 + sin(t) kg (robustness test)
plant:
  payload_mass: "1.4 + sin(t)"
