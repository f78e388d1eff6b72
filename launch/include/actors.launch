<!-- `count` actors with indices index, index+1, ...: roslaunch has no loops, so this file starts
     one actor and includes itself for the rest. train.launch and eval.launch include it whatever
     the count, so it checks their `sim` here. -->
<launch>
  <arg name="index"/>
  <arg name="count"/>
  <arg name="task"/>
  <arg name="task_config" default=""/>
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
  <arg name="obs_dim" default=""/>
  <arg name="act_dim" default=""/>
  <arg name="bind_shim" default="$(find e2dc)/libe2dc_bind_to_ros_ip.so"/>  <!-- actor.launch -->
  <arg name="record" default=""/>  <!-- the first actor's simulator records a video (actor.launch) -->
  <!-- sim: mujoco (sim_node), python (cartpole_sim.py) or external (none: one of your own, which
       publishes on actor_<i>/observation). Anything else stops roslaunch with this message. -->
  <arg name="sim_checked" value="$(eval sim in ('mujoco', 'python', 'external') or int(
      'sim:=' + sim + ' is not one of mujoco, python, external'))"/>
  <arg name="dims_checked" value="$(eval sim != 'external' or (obs_dim != '' and act_dim != '')
      or int('sim:=external needs obs_dim:=N and act_dim:=M, the sizes of your simulator'))"/>

  <group if="$(eval int(count) > 0)">
    <include file="$(find e2dc)/launch/include/actor.launch" pass_all_args="true"/>
    <include file="$(find e2dc)/launch/include/actors.launch">
      <arg name="index" value="$(eval int(index) + 1)"/>
      <arg name="count" value="$(eval int(count) - 1)"/>
      <arg name="task" value="$(arg task)"/>
      <arg name="task_config" value="$(arg task_config)"/>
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
      <arg name="obs_dim" value="$(arg obs_dim)"/>
      <arg name="act_dim" value="$(arg act_dim)"/>
      <arg name="bind_shim" value="$(arg bind_shim)"/>
      <arg name="record" value=""/>
    </include>
  </group>
</launch>
