<!-- Wrist F/T sensor body and a Robotiq 2F-85-like parallel gripper.
     `ft` is a jointless body between the arm flange and the gripper; its site carries MuJoCo's
     force/torque sensors (the wrench link7 applies to everything below it, in the site frame).
     Two prismatic fingers (0 to 42.5 mm each, 85 mm stroke) are coupled by an equality and
     driven together by one position actuator on the tendon q_left + q_right = width; its force
     limit is the grip force. Each finger carries a 22 x 37.5 mm compliant pad whose inner face
     holds a 35 x 20 taxel plate (MuJoCo's tactile sensor). The tool centre point `tcp` sits at
     the pads' centre, 0.19 m below the flange. -->
<mujoco model="gripper">
  <compiler angle="radian" autolimits="true"/>
  <default>
    <default class="gripper">
      <geom contype="2" conaffinity="1" group="1" density="0" rgba="0.18 0.18 0.2 1"/>
      <joint type="slide" axis="0 1 0" range="0 0.0425" damping="2" armature="0.01"/>
      <default class="pad">
        <geom type="box" size="0.011 0.004 0.01875" condim="4" friction="1.0 0.01 0.0001"
              solref="-1000 -60" solimp="0.99 0.99 0.001" priority="1" rgba="0.25 0.55 0.85 1"/>
      </default>
      <default class="plate">
        <geom type="mesh" mesh="taxel_plate" contype="0" conaffinity="0" group="3" rgba="1 1 1 0.3"/>
      </default>
    </default>
  </default>
  <asset>
    <!-- 35 rows along the pad length (37.5 mm), 20 columns across it (22 mm) -->
    <mesh name="taxel_plate" builtin="plate" params="35 20" scale="0.01875 0.011 0.0005"/>
  </asset>
  <worldbody>
    <body name="ft" childclass="gripper">
      <geom name="ft_housing" type="cylinder" fromto="0 0 0 0 0 0.035" size="0.04" mass="0.25"
            rgba="0.6 0.6 0.62 1"/>
      <site name="ft" pos="0 0 0" group="4"/>
      <body name="gripper_base" pos="0 0 0.035">
        <geom name="housing" type="box" pos="0 0 0.045" size="0.02 0.045 0.04" mass="0.65"/>
        <geom name="camera_mount" type="box" pos="0.055 0 0.008" size="0.035 0.02 0.008" mass="0.07"
              rgba="0.3 0.3 0.32 1"/>
        <camera name="wrist" pos="0.085 0 0.03" xyaxes="0 1 0 0.862 0 0.506" fovy="58"/>
        <site name="tcp" pos="0 0 0.155" size="0.004" rgba="1 0.2 0.2 1" group="4"/>
        <body name="left_finger" pos="0 0 0.155">
          <joint name="left_finger"/>
          <geom name="left_link" type="box" pos="0 0.014 -0.025" size="0.011 0.006 0.045" mass="0.08"/>
          <geom name="left_pad" class="pad" pos="0 0.004 0" mass="0.01"/>
          <geom name="left_plate" class="plate" pos="0 -0.0005 0" xyaxes="0 0 -1 1 0 0"/>
        </body>
        <body name="right_finger" pos="0 0 0.155">
          <joint name="right_finger" axis="0 -1 0"/>
          <geom name="right_link" type="box" pos="0 -0.014 -0.025" size="0.011 0.006 0.045" mass="0.08"/>
          <geom name="right_pad" class="pad" pos="0 -0.004 0" mass="0.01"/>
          <geom name="right_plate" class="plate" pos="0 0.0005 0" xyaxes="0 0 -1 -1 0 0"/>
        </body>
      </body>
    </body>
  </worldbody>
  <tendon>
    <fixed name="width"><joint joint="left_finger" coef="1"/><joint joint="right_finger" coef="1"/></fixed>
  </tendon>
  <equality>
    <joint name="finger_coupling" joint1="right_finger" joint2="left_finger" polycoef="0 1 0 0 0"/>
  </equality>
  <actuator>
    <position name="gripper" tendon="width" kp="3000" kv="40" ctrlrange="0 0.085" forcerange="-60 60"/>
  </actuator>
  <sensor>
    <force name="ft_force" site="ft"/>
    <torque name="ft_torque" site="ft"/>
    <tactile name="left_tactile" geom="left_plate" mesh="taxel_plate"/>
    <tactile name="right_tactile" geom="right_plate" mesh="taxel_plate"/>
  </sensor>
</mujoco>
