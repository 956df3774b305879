# The arm of arm.yaml read through a realistic joint encoder instead of MuJoCo's exact state.
# Sources of the numbers (docs/fair-comparisons.md):
# - 17-bit single-turn absolute encoder, 2^17 = 131072 counts/rev: the standard resolution of
#   industrial AC servo motors (e.g. the 131072 p/rev encoder of Mitsubishi's MR-J2S series);
#   read at the joint (direct drive), so 4.79e-5 rad per count. A geared joint reads finer.
# - 1 kHz control (arm.yaml's dt), the encoder read at the start of each cycle (delay_steps: 0; one
#   cycle of latency destabilises TDE here, see docs/fair-comparisons.md).
# - No velocity sensor: the velocity is the backward difference of the counts, low-passed at
#   100 Hz, the acceleration the difference of that velocity low-passed at 50 Hz (first-order
#   filters, gpnft/plants/sensors.py); one count per step is 0.048 rad/s of raw velocity.
name: arm_encoder
extends: arm.yaml
description: Two-link arm of arm.yaml measured by a 17-bit joint encoder at 1 kHz, velocity by filtered differences

sensors:
  enabled: true
  seed: 0
  counts_per_rev: 131072     # 2^17, hinge joints
  position_noise: [0.0]      # rad; an encoder's error is its quantisation
  velocity: difference
  velocity_cutoff_hz: 100.0
  acceleration_cutoff_hz: 50.0
  delay_steps: 0

collect:
  rounds: 3                  # with the smoothed labels (collect.smooth_labels, on by default with sensors), a third
                             # round puts the data where the compensated loop settles: |e(T)| 4.0e-4 / 2.1e-4 rad
                             # against 3.0e-3 / 5.3e-4 with two (docs/fair-comparisons.md)
