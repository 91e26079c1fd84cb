<!-- dVRK-like PSM with the grasper jaw set. Load this file (or attach it with a prefix). -->
<mujoco model="psm_grasper">
  <asset>
    <model name="tool" file="tool_grasper.xml"/>
  </asset>
  <include file="psm.xml"/>
</mujoco>
