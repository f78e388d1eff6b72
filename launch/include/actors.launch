<!-- `count` actors with indices index, index+1, ...: roslaunch has no loops, so this file starts
     one actor and includes itself for the rest. -->
<launch>
  <arg name="index"/>
  <arg name="count"/>
  <arg name="task"/>
  <arg name="variant"/>
  <arg name="seed"/>
  <arg name="sim"/>
  <arg name="mode"/>
  <arg name="agent_mode"/>
  <arg name="checkpoint"/>
  <arg name="overrides"/>
  <arg name="output"/>
  <arg name="key_file"/>
  <arg name="selection" default=""/>
  <arg name="risk_level" default=""/>

  <group if="$(eval int(count) > 0)">
    <include file="$(find e2dc)/launch/include/actor.launch" pass_all_args="true"/>
    <include file="$(find e2dc)/launch/include/actors.launch">
      <arg name="index" value="$(eval int(index) + 1)"/>
      <arg name="count" value="$(eval int(count) - 1)"/>
      <arg name="task" value="$(arg task)"/>
      <arg name="variant" value="$(arg variant)"/>
      <arg name="seed" value="$(arg seed)"/>
      <arg name="sim" value="$(arg sim)"/>
      <arg name="mode" value="$(arg mode)"/>
      <arg name="agent_mode" value="$(arg agent_mode)"/>
      <arg name="checkpoint" value="$(arg checkpoint)"/>
      <arg name="overrides" value="$(arg overrides)"/>
      <arg name="output" value="$(arg output)"/>
      <arg name="key_file" value="$(arg key_file)"/>
      <arg name="selection" value="$(arg selection)"/>
      <arg name="risk_level" value="$(arg risk_level)"/>
    </include>
  </group>
</launch>
