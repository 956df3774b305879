<!--
  ur5e_robosuite: the UR5e as the robot-learning framework robosuite ships it: torque motors, the published UR5e
  link inertias, a light armature-free last wrist (wrist_3_link 0.1889 kg, diag inertia [1.32e-4, 9.9e-5,
  9.9e-5] kg m^2) with friction loss.
  Source: ARISE-Initiative/robosuite, robosuite/models/assets/robots/ur5e/robot.xml
  (commit 05a0adcf977829f2d9eda8afbb58781dad0bedf0, MIT).
  Kept as published: body poses, every arm <inertial>, joint axes and ranges, and the <motor> actuators with
  ctrlrange +-150 / +-28 N m (UR's max joint torques).
  Not from that file: the joint passive terms, damping 0.001 N m s/rad, friction loss 0.01 N m and no
  armature on every joint, as gpnft issue 26 measured this model. That robot.xml commit itself writes damping
  0.1 and no friction loss, and robosuite's RobotModel fills absent attributes at load (friction loss 0.1,
  armature 5/(i+1) in the versions seen), so the values a robosuite run uses depend on its version and robot
  class (not checked here). This file keeps the issue's values: the zoo's armature-free light-wrist case.
  Stripped: mesh assets and every mesh geom, the cameras, the ee sites and the fixed (jointless, world-welded)
  pedestal, controller box and torso bodies: welded to the world, they do not change the arm's dynamics. The
  'flange' site marks robosuite's right_hand frame. robosuite has no keyframe; 'home' here is the
  Menagerie UR5e's home pose (ours).
-->
<mujoco model="ur5e_robosuite">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <joint damping="0.001" frictionloss="0.01" armature="0"/>
  </default>

  <worldbody>
    <body name="base" pos="0 0 0">
      <inertial diaginertia="0 0 0" mass="0" pos="0 0 0"/>
      <body name="shoulder_link" pos="0 0 0.163">
        <inertial pos="0 0 0" mass="3.7" diaginertia="0.0102675 0.0102675 0.00666"/>
        <joint name="shoulder_pan_joint" pos="0 0 0" axis="0 0 1" range="-6.28319 6.28319"/>
        <body name="upper_arm_link" pos="0 0.138 0" quat="0.707107 0 0.707107 0">
          <inertial pos="0 0 0.2125" mass="8.393" diaginertia="0.133886 0.133886 0.0151074"/>
          <joint name="shoulder_lift_joint" pos="0 0 0" axis="0 1 0" range="-6.28319 6.28319"/>
          <body name="forearm_link" pos="0 -0.131 0.425">
            <inertial pos="0 0 0.196" mass="2.275" diaginertia="0.0311796 0.0311796 0.004095"/>
            <joint name="elbow_joint" pos="0 0 0" axis="0 1 0" range="-3.14159 3.14159"/>
            <body name="wrist_1_link" pos="0 0 0.392" quat="0.707107 0 0.707107 0">
              <inertial pos="0 0.127 0" mass="1.219" diaginertia="0.0025599 0.0025599 0.0021942"/>
              <joint name="wrist_1_joint" pos="0 0 0" axis="0 1 0" range="-6.28319 6.28319"/>
              <body name="wrist_2_link" pos="0 0.127 0">
                <inertial pos="0 0 0.1" mass="1.219" diaginertia="0.0025599 0.0025599 0.0021942"/>
                <joint name="wrist_2_joint" pos="0 0 0" axis="0 0 1" range="-6.28319 6.28319"/>
                <body name="wrist_3_link" pos="0 0 0.1">
                  <inertial pos="0 0.0771683 0" quat="0.707107 0 0 0.707107" mass="0.1889"
                    diaginertia="0.000132134 9.90863e-05 9.90863e-05"/>
                  <joint name="wrist_3_joint" pos="0 0 0" axis="0 1 0" range="-6.28319 6.28319"/>
                  <site name="flange" pos="0 0.098 0" quat="0.707 -0.707 0 0" size="0.01"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor ctrllimited="true" ctrlrange="-150.0 150.0" joint="shoulder_pan_joint" name="torq_j1"/>
    <motor ctrllimited="true" ctrlrange="-150.0 150.0" joint="shoulder_lift_joint" name="torq_j2"/>
    <motor ctrllimited="true" ctrlrange="-150.0 150.0" joint="elbow_joint" name="torq_j3"/>
    <motor ctrllimited="true" ctrlrange="-28.0 28.0" joint="wrist_1_joint" name="torq_j4"/>
    <motor ctrllimited="true" ctrlrange="-28.0 28.0" joint="wrist_2_joint" name="torq_j5"/>
    <motor ctrllimited="true" ctrlrange="-28.0 28.0" joint="wrist_3_joint" name="torq_j6"/>
  </actuator>

  <keyframe>
    <key name="home" qpos="-1.5708 -1.5708 1.5708 -1.5708 -1.5708 0"/>
  </keyframe>
</mujoco>
