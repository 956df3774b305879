<!--
  Two-link arm in a vertical plane: the true plant of Li, Chen & Sun (2025), Section 5.2.
  The arm moves in the world x-z plane, gravity along -z. Joint angles are measured from the
  horizontal (q1 = 0: link 1 along +x), positive counter-clockwise seen from -y, so both hinge
  axes are -y. Each link: COM at l/2, inertia about the COM normal to the plane I = m l^2 / 4.
  True parameters: m1 = 2 kg, l1 = 0.35 m, m2 = 0.85 kg, l2 = 0.31 m.
  gpnft rewrites masses, lengths, COM and inertia through mujoco.MjSpec from the scenario config
  (true and nominal parameters), following the same conventions; this file is the structure.
-->
<mujoco model="two_link_arm">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.001" gravity="0 0 -9.81" integrator="Euler">
    <flag contact="disable"/>
  </option>
  <default>
    <geom contype="0" conaffinity="0" rgba="0.35 0.55 0.85 1"/>
    <joint type="hinge" axis="0 -1 0" damping="0" armature="0" frictionloss="0"/>
    <motor gear="1" ctrllimited="false"/>
  </default>
  <worldbody>
    <light pos="0 -2 2" dir="0 1 -1"/>
    <geom name="base" type="box" size="0.04 0.04 0.04" pos="0 0.06 0" rgba="0.3 0.3 0.3 1"/>
    <body name="link1" pos="0 0 0">
      <joint name="j1"/>
      <inertial pos="0.175 0 0" mass="2.0" diaginertia="0.0006125 0.06125 0.06125"/>
      <geom name="link1_geom" type="capsule" fromto="0 0 0 0.35 0 0" size="0.02"/>
      <body name="link2" pos="0.35 0 0">
        <joint name="j2"/>
        <inertial pos="0.155 0 0" mass="0.85" diaginertia="0.000204213 0.020421250 0.020421250"/>
        <geom name="link2_geom" type="capsule" fromto="0 0 0 0.31 0 0" size="0.018" rgba="0.85 0.55 0.35 1"/>
        <site name="tip" pos="0.31 0 0" size="0.01"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="j1" joint="j1"/>
    <motor name="j2" joint="j2"/>
  </actuator>
</mujoco>
