# The 7-DoF servo arm without its hand (models/panda_servo_nohand.xml), unchanged; otherwise configs/panda_servo.yaml.
extends: panda_servo.yaml
name: panda_servo_nohand
description: 7-DoF servo arm (models/panda_servo_nohand.xml), servos as torque motors

plant:
  model: panda_servo_nohand.xml
