<!--
  dVRK-like Patient Side Manipulator (PSM): shared arm and EndoWrist.

  Not loadable by itself: it is <include>d by psm_scissor.xml / psm_grasper.xml, which declare the
  model asset "tool" (tool_scissor.xml or tool_grasper.xml) that is attached at the wrist with the
  prefix "tool_".

  Frame: the model origin is the remote centre of motion (RCM, site "rcm"); z up; the outer yaw
  axis is +x (the arm's base lies along -x); the outer pitch axis is y; at zero pose the tool shaft
  points down (-z) through the RCM and insertion moves the tool down along it. Units: m, rad, kg.
  The parallelogram is modelled by its effect: yaw and pitch hinges whose axes intersect at the
  RCM, so the shaft passes through the RCM exactly. Dimensions: approximate, after the dVRK PSM
  DH parameters (JHU sawIntuitiveResearchKit: kinematic/psm.json, MONOPOLAR_CURVED_SCISSORS_400179).
-->
<mujoco>
  <compiler angle="radian" autolimits="true"/>

  <asset>
    <material name="psm_white" rgba="0.92 0.92 0.9 1"/>
    <material name="psm_grey" rgba="0.45 0.47 0.5 1"/>
    <material name="psm_black" rgba="0.08 0.08 0.09 1"/>
    <material name="psm_steel" rgba="0.72 0.73 0.76 1"/>
    <material name="psm_glass" rgba="0.6 0.62 0.65 0.45"/>
  </asset>

  <default>
    <default class="psm">
      <geom type="capsule" contype="0" conaffinity="0" group="2" density="0" material="psm_white"/>
      <site group="5" rgba="1 0.2 0.2 1" size="0.002"/>
      <joint type="hinge" solreflimit="0.01 1"/>
      <!-- Servos: ctrlrange = joint range, critically damped; kp gives ~90-140 rad/s with the
           armature (reflected motor inertia). Stable up to dt 5 ms (Euler) / 10 ms (implicitfast,
           discrete). Gravity is compensated (gravcomp), as on the real arm. -->
      <position inheritrange="1" dampratio="1"/>
      <default class="outer">
        <joint armature="0.05" damping="0.5"/>
        <position kp="3000"/>
      </default>
      <default class="insertion">
        <joint type="slide" armature="0.5" damping="2"/>
        <position kp="10000"/>
      </default>
      <default class="instrument">
        <joint armature="0.001" damping="0.002"/>
        <position kp="8"/>
      </default>
      <default class="wrist">
        <joint armature="0.0002" damping="0.0005"/>
        <position kp="2"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="base" childclass="psm">
      <inertial pos="-0.55 0 0" mass="5" diaginertia="0.03 0.03 0.03"/>
      <site name="rcm" size="0.003"/>
      <geom name="mount" type="box" pos="-0.57 0 0" size="0.05 0.07 0.09" material="psm_grey"/>
      <geom name="yaw_motor" type="cylinder" fromto="-0.52 0 0 -0.44 0 0" size="0.045"/>

      <body name="yaw_link" gravcomp="1">
        <inertial pos="-0.25 -0.05 0.12" mass="2.0" diaginertia="0.02 0.04 0.03"/>
        <joint name="yaw" class="outer" axis="1 0 0" range="-1.588 1.588"/>
        <geom name="yaw_spindle" type="cylinder" fromto="-0.44 0 0 -0.37 0 0" size="0.035"/>
        <geom name="yaw_strut" fromto="-0.37 0 0 -0.312 -0.07 0.18" size="0.014"/>
        <geom name="arc_1" fromto="-0.312 -0.07 0.18 -0.18 -0.07 0.312" size="0.012"/>
        <geom name="arc_2" fromto="-0.18 -0.07 0.312 0 -0.07 0.36" size="0.012"/>
        <geom name="arc_3" fromto="0 -0.07 0.36 0.18 -0.07 0.312" size="0.012"/>
        <geom name="arc_4" fromto="0.18 -0.07 0.312 0.312 -0.07 0.18" size="0.012"/>

        <body name="pitch_link" gravcomp="1">
          <inertial pos="0 -0.04 0.3" mass="1.2" diaginertia="0.015 0.015 0.002"/>
          <joint name="pitch" class="outer" axis="0 1 0" range="-0.925 0.925"/>
          <geom name="carriage" type="box" pos="0 -0.058 0.36" size="0.03 0.012 0.03"
                material="psm_grey"/>
          <geom name="rail" type="box" pos="0 -0.04 0.31" size="0.012 0.01 0.19"/>
          <geom name="cannula_mount" type="box" pos="0 -0.022 0.115" size="0.008 0.02 0.008"/>
          <geom name="cannula" type="cylinder" fromto="0 0 -0.015 0 0 0.12" size="0.0055"
                material="psm_glass"/>

          <body name="insertion_link" pos="0 0 0.0156" gravcomp="1">
            <inertial pos="0 -0.01 0.45" mass="0.5" diaginertia="0.0004 0.0004 0.0003"/>
            <joint name="insertion" class="insertion" axis="0 0 -1" range="0 0.24"/>
            <geom name="backend" type="box" pos="0 0 0.4512" size="0.025 0.02 0.035"
                  material="psm_black"/>
            <geom name="adapter" type="box" pos="0 -0.028 0.45" size="0.015 0.01 0.025"
                  material="psm_grey"/>

            <body name="shaft" gravcomp="1">
              <inertial pos="0 0 0.21" mass="0.08" diaginertia="0.0012 0.0012 1e-6"/>
              <joint name="roll" class="instrument" axis="0 0 1" range="-4.538 4.538"/>
              <geom name="shaft" type="cylinder" fromto="0 0 0.004 0 0 0.4162" size="0.0042"
                    material="psm_black"/>

              <body name="wrist_pitch_link" gravcomp="1">
                <inertial pos="0 0 -0.004" mass="0.004" diaginertia="6e-8 6e-8 2e-8"/>
                <joint name="wrist_pitch" class="wrist" axis="0 1 0" range="-1.396 1.396"/>
                <geom name="wrist_pitch_pin" type="cylinder" fromto="0 -0.0042 0 0 0.0042 0"
                      size="0.0016" material="psm_steel"/>
                <geom name="clevis" fromto="0 0 -0.001 0 0 -0.008" size="0.0032"
                      material="psm_steel"/>

                <body name="wrist_yaw_link" pos="0 0 -0.0091" gravcomp="1">
                  <inertial pos="0 0 0" mass="0.002" diaginertia="2e-8 2e-8 2e-8"/>
                  <joint name="wrist_yaw" class="wrist" axis="1 0 0" range="-1.396 1.396"/>
                  <geom name="wrist_yaw_pin" type="cylinder" fromto="-0.0032 0 0 0.0032 0 0"
                        size="0.0016" material="psm_steel"/>
                  <attach model="tool" prefix="tool_"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position name="yaw" class="outer" joint="yaw"/>
    <position name="pitch" class="outer" joint="pitch"/>
    <position name="insertion" class="insertion" joint="insertion"/>
    <position name="roll" class="instrument" joint="roll"/>
    <position name="wrist_pitch" class="wrist" joint="wrist_pitch"/>
    <position name="wrist_yaw" class="wrist" joint="wrist_yaw"/>
    <position name="jaw" class="wrist" tendon="tool_jaw"/>
  </actuator>

  <keyframe>
    <!-- tool pointing down at 0.12 m insertion, jaws open 0.6 rad -->
    <key name="home" qpos="0 0 0.12 0 0 0 0.3 0.3" ctrl="0 0 0.12 0 0 0 0.6"/>
  </keyframe>
</mujoco>
