<!--
  Curved-scissors-like jaw set for the PSM (cf. dVRK MONOPOLAR_CURVED_SCISSORS_400179), simplified
  to two straight blades. Model origin = the wrist-yaw axis; the blades point along -z and hinge
  about the x axis. Attached by psm_scissor.xml with the prefix "tool_" (bodies/joints
  tool_jaw_1 and tool_jaw_2, tendon tool_jaw = total opening, site tool_tip).
  Loadable alone for inspection.
-->
<mujoco model="tool_scissor">
  <compiler angle="radian" autolimits="true"/>

  <asset>
    <material name="blade_steel" rgba="0.8 0.81 0.84 1"/>
  </asset>

  <default>
    <default class="jaw">
      <joint type="hinge" range="0 0.698" armature="0.0002" damping="0.0005"/>
      <!-- own collision layer (bit 2): off against ordinary contype=1 geoms and the arm -->
      <geom type="box" contype="2" conaffinity="2" group="2" material="blade_steel" density="0"/>
      <site group="5" rgba="1 0.2 0.2 1" size="0.001"/>
    </default>
  </default>

  <worldbody>
    <body name="jaw_1" childclass="jaw" gravcomp="1">
      <inertial pos="0 0 -0.005" mass="0.0015" diaginertia="1.3e-8 1.3e-8 1e-9"/>
      <joint name="jaw_1" axis="1 0 0"/>
      <geom name="blade_1" pos="0.00045 0.0004 -0.0052" size="0.0004 0.0009 0.005"/>
      <geom name="edge_1" type="capsule" fromto="0.00045 0 -0.0003 0.00045 0 -0.0100"
            size="0.0003"/>
    </body>
    <body name="jaw_2" childclass="jaw" gravcomp="1">
      <inertial pos="0 0 -0.005" mass="0.0015" diaginertia="1.3e-8 1.3e-8 1e-9"/>
      <joint name="jaw_2" axis="-1 0 0"/>
      <geom name="blade_2" pos="-0.00045 -0.0004 -0.0052" size="0.0004 0.0009 0.005"/>
      <geom name="edge_2" type="capsule" fromto="-0.00045 0 -0.0003 -0.00045 0 -0.0100"
            size="0.0003"/>
    </body>
    <!-- z axis out of the tool (along the closed blades), x along the jaw hinge -->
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
