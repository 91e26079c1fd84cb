<!-- The PSM (curved scissors) alone: RCM at the origin, floor 0.3 m below, a 100 x 100 mm marker
     of a sheet's size 0.12 m below the RCM. -->
<mujoco model="psm scene">
  <!-- = psm_scissor.xml, inlined: including it (a nested include) breaks the relative
       tool-model path in MuJoCo 4.0.1 -->
  <asset>
    <model name="tool" file="tool_scissor.xml"/>
  </asset>
  <include file="psm.xml"/>

  <option timestep="0.002" integrator="implicitfast"/>

  <statistic center="-0.15 0 0.05" extent="0.7"/>

  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <global azimuth="-120" elevation="-20"/>
  </visual>

  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.3 0.5 0.7" rgb2="0 0 0" width="512"
             height="3072"/>
    <texture type="2d" name="groundplane" builtin="checker" mark="edge" rgb1="0.2 0.3 0.4"
             rgb2="0.1 0.2 0.3" markrgb="0.8 0.8 0.8" width="300" height="300"/>
    <material name="groundplane" texture="groundplane" texuniform="true" texrepeat="5 5"
              reflectance="0.2"/>
  </asset>

  <worldbody>
    <light pos="0 0 1.5" dir="0 0 -1" directional="true"/>
    <geom name="floor" pos="0 0 -0.3" size="0 0 0.05" type="plane" material="groundplane"/>
    <geom name="pedestal" type="box" pos="-0.57 0 -0.195" size="0.04 0.04 0.105"
          rgba="0.3 0.3 0.32 1"
          contype="0" conaffinity="0"/>
    <geom name="sheet_marker" type="box" pos="0 0 -0.12" size="0.05 0.05 0.0002"
          rgba="0.95 0.95 0.9 0.5"
          contype="0" conaffinity="0"/>
    <camera name="side" pos="-0.2 -1.4 0.1" xyaxes="1 0 0 0 0.1 1"/>
    <camera name="tool" pos="0.12 -0.2 -0.02" xyaxes="0.857 0.514 0 -0.19 0.32 0.93"/>
  </worldbody>

</mujoco>
