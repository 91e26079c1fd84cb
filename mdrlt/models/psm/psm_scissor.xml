<!-- dVRK-like PSM with the scissor jaw set. Load this file (or attach it with a prefix). -->
<mujoco model="psm_scissor">
  <asset>
    <model name="tool" file="tool_scissor.xml"/>
  </asset>
  <include file="psm.xml"/>
</mujoco>
