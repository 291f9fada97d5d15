<!-- UFactory xArm7: published link offsets, joint axes (local z), limits, masses, damping and
     armature; primitive collision geometry; torque actuators. The gripper attaches at the
     `flange` site of link7. Arm geoms (contype 2, conaffinity 1) do not collide with each
     other, only with the world and objects. -->
<mujoco model="xarm7">
  <compiler angle="radian" autolimits="true"/>
  <default>
    <default class="arm">
      <joint axis="0 0 1" armature="0.1"/>
      <geom type="capsule" contype="2" conaffinity="1" group="1" rgba="0.92 0.92 0.94 1"
            density="0"/>
      <default class="big"><joint damping="10" range="-6.2832 6.2832"/>
        <motor ctrlrange="-50 50"/></default>
      <default class="mid"><joint damping="5" range="-6.2832 6.2832"/>
        <motor ctrlrange="-30 30"/></default>
      <default class="small"><joint damping="2" range="-6.2832 6.2832"/>
        <motor ctrlrange="-20 20"/></default>
    </default>
  </default>
  <worldbody>
    <body name="link_base" pos="0 0 0.12" childclass="arm">
      <geom name="base" type="cylinder" fromto="0 0 -0.12 0 0 0.05" size="0.065" mass="2.7"/>
      <body name="link1" pos="0 0 0.267">
        <joint name="joint1" class="big"/>
        <geom name="link1" fromto="0 0 -0.15 0 0 0" size="0.05" mass="2.382"/>
        <body name="link2" quat="0.70710678 -0.70710678 0 0">
          <joint name="joint2" class="big" range="-2.059 2.0944"/>
          <geom name="link2" fromto="0 0 0 0 -0.293 0" size="0.046" mass="1.869"/>
          <body name="link3" pos="0 -0.293 0" quat="0.70710678 0.70710678 0 0">
            <joint name="joint3" class="mid"/>
            <geom name="link3" fromto="0 0 -0.05 0.0525 0 0" size="0.043" mass="1.638"/>
            <body name="link4" pos="0.0525 0 0" quat="0.70710678 0.70710678 0 0">
              <joint name="joint4" class="mid" range="-0.19198 3.927"/>
              <geom name="link4" fromto="0 0 0 0.0775 -0.3425 0" size="0.04" mass="1.727"/>
              <body name="link5" pos="0.0775 -0.3425 0" quat="0.70710678 0.70710678 0 0">
                <joint name="joint5" class="mid"/>
                <geom name="link5" type="sphere" size="0.042" mass="1.32"/>
                <body name="link6" quat="0.70710678 0.70710678 0 0">
                  <joint name="joint6" class="small" range="-1.69297 3.14159"/>
                  <geom name="link6" fromto="0 0 0 0.076 0.097 0" size="0.038" mass="1.325"/>
                  <body name="link7" pos="0.076 0.097 0" quat="0.70710678 -0.70710678 0 0">
                    <joint name="joint7" class="small"/>
                    <geom name="link7" type="cylinder" fromto="0 0 -0.03 0 0 0" size="0.037"
                          mass="0.17"/>
                    <site name="flange" pos="0 0 0" group="4"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="joint1" joint="joint1" class="big"/>
    <motor name="joint2" joint="joint2" class="big"/>
    <motor name="joint3" joint="joint3" class="mid"/>
    <motor name="joint4" joint="joint4" class="mid"/>
    <motor name="joint5" joint="joint5" class="mid"/>
    <motor name="joint6" joint="joint6" class="small"/>
    <motor name="joint7" joint="joint7" class="small"/>
  </actuator>
</mujoco>
