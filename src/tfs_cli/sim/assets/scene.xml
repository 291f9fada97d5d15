<!-- The robot cell's world: physics options, visual quality, floor, table, lights.
     The arm (xarm7.xml) and gripper (gripper.xml) are attached to it with MjSpec;
     attach() drops the children's <option>, so every option lives here. -->
<mujoco model="tfs_cell">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.0016666666666666668" integrator="implicitfast" cone="elliptic"
          impratio="10"/>
  <visual>
    <quality shadowsize="0" offsamples="0" numslices="24" numstacks="12"/>
    <global offwidth="1280" offheight="960"/>
    <headlight ambient="0.45 0.45 0.45" diffuse="0.5 0.5 0.5" specular="0.1 0.1 0.1"/>
  </visual>
  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.55 0.65 0.8" rgb2="0.95 0.95 0.97" width="64" height="64"/>
    <material name="floor" rgba="0.78 0.78 0.76 1"/>
    <material name="table" rgba="0.55 0.42 0.3 1"/>
  </asset>
  <worldbody>
    <light name="key" pos="0.6 -0.8 1.8" dir="-0.3 0.4 -1" diffuse="0.5 0.5 0.5" castshadow="false"/>
    <geom name="floor" type="plane" size="2 2 1" material="floor" pos="0 0 -0.75"/>
    <!-- table top at z = 0, robot base at the origin -->
    <geom name="table" type="box" size="0.6 0.5 0.02" pos="0.45 0 -0.02" material="table"/>
    <site name="arm_mount" pos="0 0 0" group="4"/>
    <camera name="overview" pos="1.45 -1.05 1.0" xyaxes="0.6 0.8 0 -0.34 0.26 0.9"/>
  </worldbody>
</mujoco>
