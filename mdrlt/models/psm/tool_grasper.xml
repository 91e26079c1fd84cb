<!--
  Grasper-like jaw set for the PSM (cf. dVRK needle drivers / ProGrasp forceps), simplified to two
  flat jaws that meet face to face. Model origin = the wrist-yaw axis; the jaws point along -z
  and hinge about the x axis. Attached by psm_grasper.xml with the prefix "tool_" (bodies/joints
  tool_jaw_1 and tool_jaw_2, tendon tool_jaw = total opening, site tool_tip).
  Loadable alone for inspection.
-->
<mujoco model="tool_grasper">
  <compiler angle="radian" autolimits="true"/>

  <asset>
    <material name="jaw_steel" rgba="0.62 0.63 0.66 1"/>
  </asset>

  <default>
    <default class="jaw">
      <joint type="hinge" range="0 0.698" armature="0.0002" damping="0.0005"/>
      <!-- own collision layer (bit 2): off against ordinary contype=1 geoms and the arm -->
      <geom type="box" contype="2" conaffinity="2" group="2" material="jaw_steel" density="0"/>
      <site group="5" rgba="1 0.2 0.2 1" size="0.001"/>
    </default>
  </default>

  <worldbody>
    <body name="jaw_1" childclass="jaw" gravcomp="1">
      <inertial pos="0 0.0008 -0.005" mass="0.002" diaginertia="1.8e-8 1.8e-8 2e-9"/>
      <joint name="jaw_1" axis="1 0 0"/>
      <geom name="jaw_1" pos="0 0.0008 -0.0052" size="0.0016 0.0008 0.0048"/>
      <geom name="pad_1" type="capsule" fromto="-0.0012 0.0001 -0.0098 0.0012 0.0001 -0.0098"
            size="0.0003"/>
    </body>
    <body name="jaw_2" childclass="jaw" gravcomp="1">
      <inertial pos="0 -0.0008 -0.005" mass="0.002" diaginertia="1.8e-8 1.8e-8 2e-9"/>
      <joint name="jaw_2" axis="-1 0 0"/>
      <geom name="jaw_2" pos="0 -0.0008 -0.0052" size="0.0016 0.0008 0.0048"/>
      <geom name="pad_2" type="capsule" fromto="-0.0012 -0.0001 -0.0098 0.0012 -0.0001 -0.0098"
            size="0.0003"/>
    </body>
    <!-- z axis out of the tool (along the closed jaws), x along the jaw hinge -->
    <site name="tip" class="jaw" pos="0 0 -0.0102" quat="0 1 0 0"/>
  </worldbody>

  <contact>
    <exclude body1="jaw_1" body2="jaw_2"/>
  </contact>

  <tendon>
    <fixed name="jaw" range="0 1.396">
      <joint joint="jaw_1" coef="1"/>
      <joint joint="jaw_2" coef="1"/>
    </fixed>
  </tendon>

  <equality>
    <joint name="jaw_sym" joint1="jaw_1" joint2="jaw_2"/>
  </equality>
</mujoco>
