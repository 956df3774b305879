<!--
  3-DoF chaser spacecraft of Li, Chen & Sun (2025), Section 5.1: a 300 kg point mass on three
  slide joints along the local-vertical/local-horizontal axes (x radial, y along-track,
  z cross-track), relative to a target at the origin. No gravity: the Clohessy-Wiltshire terms
  -(C e' + g) are applied by gpnft each step through xfrc_applied on the chaser body.
  Positions are metres; the target marker sits at the origin.
-->
<mujoco model="chaser">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.01" gravity="0 0 0" integrator="Euler">
    <flag contact="disable"/>
  </option>
  <default>
    <geom contype="0" conaffinity="0"/>
    <joint type="slide" damping="0" armature="0" frictionloss="0" limited="false"/>
    <motor gear="1" ctrllimited="false"/>
  </default>
  <worldbody>
    <light pos="0 0 300" dir="0 0 -1"/>
    <body name="target" pos="0 0 0">
      <geom name="target_geom" type="box" size="2 2 2" rgba="0.8 0.8 0.8 1"/>
      <site name="target_marker" pos="0 0 0" size="0.5" rgba="1 0.2 0.2 1"/>
    </body>
    <body name="chaser" pos="0 0 0">
      <joint name="x" axis="1 0 0"/>
      <joint name="y" axis="0 1 0"/>
      <joint name="z" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="300" diaginertia="100 100 100"/>
      <geom name="chaser_geom" type="box" size="1 1 1" rgba="0.3 0.6 0.9 1"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="x" joint="x"/>
    <motor name="y" joint="y"/>
    <motor name="z" joint="z"/>
  </actuator>
</mujoco>
