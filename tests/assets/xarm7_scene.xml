<!--
  xarm7_scene: the xArm7 with its gripper loaded through a scene, as MuJoCo Menagerie publishes its arms.

  Source: MuJoCo Menagerie, ufactory_xarm7/scene.xml (google-deepmind/mujoco_menagerie, BSD-3-Clause),
  copied: the <include> of the robot file, the headlight, haze and camera angles, the skybox and checker
  ground textures, the directional light, the floor plane and the pedestal cylinder. Added the way
  Menagerie's manipulation scenes do (e.g. franka_emika_panda/mjx_single_cube.xml): a table, a loose
  cube with a free joint, and a mocap body welded to the hand (the target a teleoperation or IK demo
  drags). The robot file is tests/assets/xarm7_hand.xml (its 'home' keyframe: MuJoCo fills the cube's
  entries with its qpos0).
-->
<mujoco model="xarm7 scene">
  <include file="xarm7_hand.xml"/>

  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <rgba haze="0.15 0.25 0.35 1"/>
    <global azimuth="150" elevation="-20"/>
  </visual>

  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.3 0.5 0.7" rgb2="0 0 0" width="512" height="3072"/>
    <texture type="2d" name="groundplane" builtin="checker" mark="edge" rgb1="0.2 0.3 0.4" rgb2="0.1 0.2 0.3"
      markrgb="0.8 0.8 0.8" width="300" height="300"/>
    <material name="groundplane" texture="groundplane" texuniform="true" texrepeat="5 5" reflectance="0.2"/>
  </asset>

  <worldbody>
    <light pos="0 0 1.5" dir="0 0 -1" directional="true"/>
    <geom name="floor" size="0 0 0.05" type="plane" material="groundplane"/>
    <geom type="cylinder" size=".06 .06" pos="0 0 .06" rgba="1 1 1 1"/>
    <body name="table" pos="0.55 0 0">
      <geom name="table_top" type="box" size="0.25 0.4 0.02" pos="0 0 0.38" rgba="0.55 0.4 0.3 1"/>
      <geom name="table_leg" type="cylinder" size="0.03 0.18" pos="0 0 0.18" rgba="0.3 0.3 0.3 1"/>
    </body>
    <body name="cube" pos="0.5 0 0.43">
      <freejoint name="cube_joint"/>
      <geom name="cube" type="box" size="0.025 0.025 0.025" rgba="0.8 0.2 0.2 1" mass="0.1"/>
    </body>
    <body name="target" mocap="true" pos="0.3 0 0.5">
      <geom type="sphere" size="0.02" contype="0" conaffinity="0" rgba="0.2 0.8 0.2 0.5"/>
    </body>
  </worldbody>

  <equality>
    <weld name="hand_to_target" body1="target" body2="xarm_gripper_base_link" solref="0.02 1"/>
  </equality>

  <sensor>
    <framepos name="cube_pos" objtype="body" objname="cube"/>
  </sensor>
</mujoco>
