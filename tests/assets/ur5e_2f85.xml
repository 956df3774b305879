<!--
  ur5e_2f85: a UR5e carrying a Robotiq 2F-85 gripper, written as published MuJoCo models are, meshes stripped.

  Sources: the arm is models/ur5e_servo.xml, itself MuJoCo Menagerie's universal_robots_ur5e/ur5e.xml
  (google-deepmind/mujoco_menagerie, BSD-3-Clause; see that file for what was replaced). The gripper is
  Menagerie's robotiq_2f85/2f85.xml, copied element for element (its defaults as class "2f85", option
  impratio, body poses, inertials, joints and ranges, the contact excludes, the tendon 'split', the two
  connect constraints closing the four-bar linkages and the joint equality between the drivers, the
  tendon servo 'fingers_actuator'), mounted where Menagerie's UR5e puts a tool: its 'attachment_site'
  (pos 0 0.1 0, quat -1 1 0 0 in wrist_3_link). Changed: the meshes (and the geoms that use them) are
  removed, the pad boxes stay; the boxes and capsules marked "ours" stand in for the meshes (visual
  only, no mass: every gripper body with mass has an explicit inertial). The 'home' keyframe gets the
  gripper's 8 joints at 0 (open); the 2F-85's body "base" is renamed "gripper_base" (the UR5e has a "base").
-->
<mujoco model="ur5e_2f85">
  <compiler angle="radian" autolimits="true"/>

  <option impratio="10"/>
  <default>
    <joint axis="0 1 0" range="-6.28319 6.28319"/>
    <position ctrlrange="-6.2831 6.2831"/>
    <geom type="capsule" contype="0" conaffinity="0" rgba="0.82 0.82 0.82 1"/>
    <default class="size3">
      <joint armature="0.1" damping="200"/>
      <position kp="3500" forcerange="-150 150"/>
      <default class="size3_limited">
        <joint range="-3.1415 3.1415"/>
        <position ctrlrange="-3.1415 3.1415"/>
      </default>
    </default>
    <default class="size1">
      <joint armature="0.1" damping="15"/>
      <position kp="3000" forcerange="-28 28"/>
    </default>
    <default class="2f85">
      <general biastype="affine"/>

      <joint axis="1 0 0"/>
      <default class="driver">
        <joint range="0 0.8" armature="0.005" damping="0.1" solimplimit="0.95 0.99 0.001"
            solreflimit="0.005 1"/>
      </default>
      <default class="follower">
        <joint range="-0.872664 0.872664" pos="0 -0.018 0.0065" solimplimit="0.95 0.99 0.001"
            solreflimit="0.005 1"/>
      </default>
      <default class="spring_link">
        <joint range="-0.29670597283 0.8" stiffness="0.05" springref="2.62" damping="0.00125"/>
      </default>
      <default class="coupler">
        <joint range="-1.57 0" solimplimit="0.95 0.99 0.001" solreflimit="0.005 1"/>
      </default>

      <default class="stand_in"><!-- ours: primitives in place of the meshes -->
        <geom type="box" contype="0" conaffinity="0" group="2" rgba="0.15 0.15 0.15 1" mass="0"/>
      </default>
      <default class="collision">
        <geom type="box" group="3"/>
        <default class="pad_box1">
          <geom mass="0" type="box" pos="0 -0.0026 0.028125" size="0.011 0.004 0.009375"
              friction="0.7" solimp="0.95 0.99 0.001" solref="0.004 1" priority="1"
              rgba="0.55 0.55 0.55 1"/>
        </default>
        <default class="pad_box2">
          <geom mass="0" type="box" pos="0 -0.0026 0.009375" size="0.011 0.004 0.009375"
              friction="0.6" solimp="0.95 0.99 0.001" solref="0.004 1" priority="1"
              rgba="0.45 0.45 0.45 1"/>
        </default>
      </default>
    </default>
  </default>
  <worldbody>
    <light name="spotlight" mode="targetbodycom" target="wrist_2_link" pos="0 -1 2"/>
    <body name="base" quat="1 0 0 1">
      <inertial mass="4.0" pos="0 0 0" diaginertia="0.00443333156 0.00443333156 0.0072"/>
      <geom type="cylinder" size="0.075 0.04" pos="0 0 0.04" rgba="0.2 0.2 0.2 1"/>
      <body name="shoulder_link" pos="0 0 0.163">
        <inertial mass="3.7" pos="0 0 0" diaginertia="0.0102675 0.0102675 0.00666"/>
        <joint name="shoulder_pan_joint" class="size3" axis="0 0 1"/>
        <geom size="0.06 0.06" pos="0 0 -0.04" rgba="0.49 0.678 0.8 1"/>
        <body name="upper_arm_link" pos="0 0.138 0" quat="1 0 1 0">
          <inertial mass="8.393" pos="0 0 0.2125" diaginertia="0.133886 0.133886 0.0151074"/>
          <joint name="shoulder_lift_joint" class="size3"/>
          <geom pos="0 -0.04 0" quat="1 1 0 0" size="0.06 0.06"/>
          <geom size="0.05 0.2" pos="0 0 0.2"/>
          <body name="forearm_link" pos="0 -0.131 0.425">
            <inertial mass="2.275" pos="0 0 0.196" diaginertia="0.0311796 0.0311796 0.004095"/>
            <joint name="elbow_joint" class="size3_limited"/>
            <geom pos="0 0.08 0" quat="1 1 0 0" size="0.055 0.06" rgba="0.49 0.678 0.8 1"/>
            <geom size="0.038 0.19" pos="0 0 0.2"/>
            <body name="wrist_1_link" pos="0 0 0.392" quat="1 0 1 0">
              <inertial mass="1.219" pos="0 0.127 0" diaginertia="0.0025599 0.0025599 0.0021942"/>
              <joint name="wrist_1_joint" class="size1"/>
              <geom pos="0 0.05 0" quat="1 1 0 0" size="0.04 0.07" rgba="0.49 0.678 0.8 1"/>
              <body name="wrist_2_link" pos="0 0.127 0">
                <inertial mass="1.219" pos="0 0 0.1" diaginertia="0.0025599 0.0025599 0.0021942"/>
                <joint name="wrist_2_joint" axis="0 0 1" class="size1"/>
                <geom size="0.04 0.06" pos="0 0 0.04"/>
                <geom pos="0 0.02 0.1" quat="1 1 0 0" size="0.04 0.04" rgba="0.49 0.678 0.8 1"/>
                <body name="wrist_3_link" pos="0 0 0.1">
                  <inertial mass="0.1889" pos="0 0.0771683 0" quat="1 0 0 1" diaginertia="0.000132134 9.90863e-05 9.90863e-05"/>
                  <joint name="wrist_3_joint" class="size1"/>
                  <geom type="cylinder" pos="0 0.08 0" quat="1 1 0 0" size="0.04 0.02" rgba="0.3 0.3 0.3 1"/>
                  <site name="flange" pos="0 0.1 0" quat="-1 1 0 0" size="0.01"/>
                  <body name="base_mount" pos="0 0.1 0" quat="-1 1 0 0" childclass="2f85">
                    <geom class="stand_in" type="cylinder" size="0.038 0.0055" pos="0 0 0.0055"/>
                    <body name="gripper_base" pos="0 0 0.0038" quat="1 0 0 -1">
                      <inertial mass="0.777441" pos="0 -2.70394e-05 0.0354675" quat="1 -0.00152849 0 0"
                          diaginertia="0.000260285 0.000225381 0.000152708"/>
                      <geom class="stand_in" size="0.03 0.045 0.03" pos="0 0 0.035"/>
                      <site name="pinch" pos="0 0 0.145" type="sphere" group="5" rgba="0.9 0.9 0.9 1" size="0.005"/>
                      <!-- Right-hand side 4-bar linkage -->
                      <body name="right_driver" pos="0 0.0306011 0.054904">
                        <inertial mass="0.00899563" pos="2.96931e-12 0.0177547 0.00107314"
                            quat="0.681301 0.732003 0 0" diaginertia="1.72352e-06 1.60906e-06 3.22006e-07"/>
                        <joint name="right_driver_joint" class="driver"/>
                        <geom class="stand_in" size="0.005 0.016 0.004" pos="0 0.016 0"/>
                        <body name="right_coupler" pos="0 0.0315 -0.0041">
                          <inertial mass="0.0140974" pos="0 0.00301209 0.0232175"
                              quat="0.705636 -0.0455904 0.0455904 0.705636"
                              diaginertia="4.16206e-06 3.52216e-06 8.88131e-07"/>
                          <joint name="right_coupler_joint" class="coupler"/>
                          <geom class="stand_in" size="0.005 0.004 0.02" pos="0 0.003 0.02"/>
                        </body>
                      </body>
                      <body name="right_spring_link" pos="0 0.0132 0.0609">
                        <inertial mass="0.0221642" pos="-8.65005e-09 0.0181624 0.0212658"
                            quat="0.663403 -0.244737 0.244737 0.663403"
                            diaginertia="8.96853e-06 6.71733e-06 2.63931e-06"/>
                        <joint name="right_spring_link_joint" class="spring_link"/>
                        <geom class="stand_in" type="capsule" fromto="0 0 0 0 0.055 0.0375" size="0.005"/>
                        <body name="right_follower" pos="0 0.055 0.0375">
                          <inertial mass="0.0125222" pos="0 -0.011046 0.0124786" quat="1 0.1664 0 0"
                              diaginertia="2.67415e-06 2.4559e-06 6.02031e-07"/>
                          <joint name="right_follower_joint" class="follower"/>
                          <geom class="stand_in" size="0.006 0.006 0.012" pos="0 -0.011 0.0125"/>
                          <body name="right_pad" pos="0 -0.0189 0.01352">
                            <geom class="pad_box1" name="right_pad1"/>
                            <geom class="pad_box2" name="right_pad2"/>
                            <inertial mass="0.0035" pos="0 -0.0025 0.0185" quat="0.707107 0 0 0.707107"
                                diaginertia="4.73958e-07 3.64583e-07 1.23958e-07"/>
                            <body name="right_silicone_pad"/>
                          </body>
                        </body>
                      </body>
                      <!-- Left-hand side 4-bar linkage -->
                      <body name="left_driver" pos="0 -0.0306011 0.054904" quat="0 0 0 1">
                        <inertial mass="0.00899563" pos="0 0.0177547 0.00107314" quat="0.681301 0.732003 0 0"
                            diaginertia="1.72352e-06 1.60906e-06 3.22006e-07"/>
                        <joint name="left_driver_joint" class="driver"/>
                        <geom class="stand_in" size="0.005 0.016 0.004" pos="0 0.016 0"/>
                        <body name="left_coupler" pos="0 0.0315 -0.0041">
                          <inertial mass="0.0140974" pos="0 0.00301209 0.0232175"
                              quat="0.705636 -0.0455904 0.0455904 0.705636"
                              diaginertia="4.16206e-06 3.52216e-06 8.88131e-07"/>
                          <joint name="left_coupler_joint" class="coupler"/>
                          <geom class="stand_in" size="0.005 0.004 0.02" pos="0 0.003 0.02"/>
                        </body>
                      </body>
                      <body name="left_spring_link" pos="0 -0.0132 0.0609" quat="0 0 0 1">
                        <inertial mass="0.0221642" pos="-8.65005e-09 0.0181624 0.0212658"
                            quat="0.663403 -0.244737 0.244737 0.663403"
                            diaginertia="8.96853e-06 6.71733e-06 2.63931e-06"/>
                        <joint name="left_spring_link_joint" class="spring_link"/>
                        <geom class="stand_in" type="capsule" fromto="0 0 0 0 0.055 0.0375" size="0.005"/>
                        <body name="left_follower" pos="0 0.055 0.0375">
                          <inertial mass="0.0125222" pos="0 -0.011046 0.0124786" quat="1 0.1664 0 0"
                              diaginertia="2.67415e-06 2.4559e-06 6.02031e-07"/>
                          <joint name="left_follower_joint" class="follower"/>
                          <geom class="stand_in" size="0.006 0.006 0.012" pos="0 -0.011 0.0125"/>
                          <body name="left_pad" pos="0 -0.0189 0.01352">
                            <geom class="pad_box1" name="left_pad1"/>
                            <geom class="pad_box2" name="left_pad2"/>
                            <inertial mass="0.0035" pos="0 -0.0025 0.0185" quat="1 0 0 1"
                                diaginertia="4.73958e-07 3.64583e-07 1.23958e-07"/>
                            <body name="left_silicone_pad"/>
                          </body>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <contact>
    <exclude body1="gripper_base" body2="left_driver"/>
    <exclude body1="gripper_base" body2="right_driver"/>
    <exclude body1="gripper_base" body2="left_spring_link"/>
    <exclude body1="gripper_base" body2="right_spring_link"/>
    <exclude body1="right_coupler" body2="right_follower"/>
    <exclude body1="left_coupler" body2="left_follower"/>
  </contact>

  <tendon>
    <fixed name="split">
      <joint joint="right_driver_joint" coef="0.5"/>
      <joint joint="left_driver_joint" coef="0.5"/>
    </fixed>
  </tendon>

  <equality>
    <connect anchor="0 0 0" body1="right_follower" body2="right_coupler" solimp="0.95 0.99 0.001"
        solref="0.005 1"/>
    <connect anchor="0 0 0" body1="left_follower" body2="left_coupler" solimp="0.95 0.99 0.001"
        solref="0.005 1"/>
    <joint joint1="right_driver_joint" joint2="left_driver_joint" polycoef="0 1 0 0 0"
        solimp="0.95 0.99 0.001" solref="0.005 1"/>
  </equality>

  <actuator>
    <position class="size3" name="shoulder_pan" joint="shoulder_pan_joint"/>
    <position class="size3" name="shoulder_lift" joint="shoulder_lift_joint"/>
    <position class="size3_limited" name="elbow" joint="elbow_joint"/>
    <position class="size1" name="wrist_1" joint="wrist_1_joint"/>
    <position class="size1" name="wrist_2" joint="wrist_2_joint"/>
    <position class="size1" name="wrist_3" joint="wrist_3_joint"/>
    <general class="2f85" name="fingers_actuator" tendon="split" forcerange="-5 5"
        ctrlrange="0 255" gainprm="0.3137255 0 0" biasprm="0 -100 -10"/>
  </actuator>

  <keyframe>
    <key name="home" qpos="-1.5708 -1.5708 1.5708 -1.5708 -1.5708 0 0 0 0 0 0 0 0 0" ctrl="-1.5708 -1.5708 1.5708 -1.5708 -1.5708 0 0"/>
  </keyframe>
</mujoco>
