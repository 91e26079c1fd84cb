<!-- The cutting scene: a gauze sheet (2-D flex) in the plane z = 0, lower-left corner at the
     origin, a kinematic scissor and gripper, pinch-point slots, lights and cameras.
     mdrlt.sim.scene fills the template fields from SheetConfig / SimConfig. Units: SI. -->
<mujoco model="mdrlt_cutting">
  <compiler autolimits="true"/>
  <option timestep="${timestep}" integrator="discrete" solver="Newton" tolerance="1e-6"
          gravity="0 0 ${gravity}"/>
  <visual>
    <global offwidth="1280" offheight="960"/>
    <quality offsamples="4" shadowsize="2048"/>
    <headlight ambient="0.3 0.3 0.3" diffuse="0.35 0.35 0.35" specular="0.05 0.05 0.05"/>
  </visual>

  <asset>
    <!-- gauze: a fine open weave of off-white cotton threads (a cross per tile), matte -->
    <texture name="gauze" type="2d" builtin="flat" mark="cross" rgb1="0.78 0.76 0.71"
             markrgb="0.97 0.96 0.93" width="4" height="4"/>
    <material name="gauze" texture="gauze" texrepeat="64 64" specular="0.02" shininess="0.02"/>
    <material name="cut" rgba="0 0 0 0"/>
    <!-- the table under the sheet: a plain surgical-green drape, so holes in the gauze stand
         out (plain: a little cheaper for software GL) -->
    <material name="floor" rgba="0.15 0.34 0.34 1" specular="0.05"/>
    <material name="steel" rgba="0.7 0.72 0.75 1" specular="0.8" shininess="0.8"/>
    <material name="grasper" rgba="0.25 0.45 0.8 1" specular="0.5"/>
  </asset>

  <default>
    <geom contype="0" conaffinity="0"/>
    <default class="visual"><geom group="1" mass="0"/></default>
  </default>

  <worldbody>
    <!-- no shadows: cut (transparent) triangles would still cast them -->
    <light name="key" pos="${cx} ${cy} 0.5" dir="0 0 -1" castshadow="false" diffuse="0.55 0.55 0.52"
           specular="0.1 0.1 0.1" cutoff="30"/>
    <light name="fill" pos="${cx} -0.3 0.3" dir="0 1 -0.8" castshadow="false" diffuse="0.2 0.2 0.22"
           specular="0 0 0"/>
    <camera name="top" pos="${cx} ${cy} ${cam_top_z}" xyaxes="1 0 0 0 1 0" fovy="45"/>
    <camera name="oblique" mode="targetbody" target="sheet_centre" pos="${cx} ${cam_obl_y} ${cam_obl_z}"/>
    <body name="sheet_centre" pos="${cx} ${cy} 0"/>
    <geom name="floor" type="plane" pos="${cx} ${cy} -0.2" size="0.4 0.4 0.1" material="floor"/>

    <flexcomp name="gauze" type="grid" dim="2" count="${nx} ${ny} 1" spacing="${dx} ${dy} ${dx}"
              pos="${cx} ${cy} 0" mass="${mass}" radius="${radius}" material="gauze">
      <elasticity young="${young}" poisson="${poisson}" thickness="${thickness}"
                  damping="${elastic_damping}" elastic2d="stretch"/>
      <contact contype="0" conaffinity="0" selfcollide="none"/>
      ${pins}
    </flexcomp>

    <!-- Where idle pinch slots point: a weightless, still body with one slide joint. -->
    <body name="pinch_park" pos="${cx} ${cy} -0.3" gravcomp="1">
      <joint name="pinch_park" type="slide" axis="0 0 1" damping="1"/>
      <geom type="sphere" size="0.001" mass="0.001" class="visual" rgba="0 0 0 0"/>
    </body>

    <body name="scissor" mocap="true" pos="${cx} ${cy} 0.05">
      <site name="scissor_tip" size="0.0008" rgba="1 0.2 0.2 1"/>
      <geom class="visual" type="box" size="0.0006 0.006 0.0003" pos="0 0.006 0.0015" euler="0 0 0.12" material="steel"/>
      <geom class="visual" type="box" size="0.0006 0.006 0.0003" pos="0 0.006 0.0015" euler="0 0 -0.12" material="steel"/>
      <geom class="visual" type="capsule" size="0.0015" fromto="0 0.012 0.0015 0 0.06 0.05" material="steel"/>
    </body>
    <body name="gripper" mocap="true" pos="${cx} ${cy} -0.3">
      <site name="gripper_tip" size="0.0008" rgba="0.2 0.4 1 1"/>
      <geom class="visual" type="box" size="0.0012 0.0008 0.003" pos="0.0012 0 0.003" material="grasper"/>
      <geom class="visual" type="box" size="0.0012 0.0008 0.003" pos="-0.0012 0 0.003" material="grasper"/>
      <geom class="visual" type="capsule" size="0.0015" fromto="0 0 0.006 0 -0.05 0.06" material="grasper"/>
    </body>
    ${weld_bodies}
  </worldbody>

  <equality>${welds}</equality>
  <actuator>${servos}</actuator>
</mujoco>
