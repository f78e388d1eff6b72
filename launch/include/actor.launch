<!-- One actor: a simulator and an agent in namespace actor_<index>. -->
<launch>
  <arg name="index"/>
  <arg name="count" default="1"/>
  <arg name="task"/>
  <arg name="task_config" default=""/>  <!-- the task's settings file ('' = none) -->
  <arg name="variant"/>
  <arg name="seed"/>
  <arg name="sim"/>
  <arg name="mode"/>
  <arg name="agent_mode"/>
  <arg name="checkpoint"/>
  <arg name="overrides"/>
  <arg name="output"/>
  <arg name="key_file"/>
  <arg name="selection" default=""/>   <!-- eval: pick among L samples by ucb | mean | cvar -->
  <arg name="risk_level" default=""/>
  <arg name="obs_dim" default=""/>     <!-- a simulator outside the core: its sizes -->
  <arg name="act_dim" default=""/>
  <!-- Preloaded into both nodes: sockets bound to any address are bound to the node's ROS address
       (train.launch; docs/security.md, "Listening sockets"); none or '' = not preloaded. -->
  <arg name="bind_shim" default="$(find e2dc)/libe2dc_bind_to_ros_ip.so"/>
  <!-- A video of this simulator's episodes (sim_node's record; '' = none). -->
  <arg name="record" default=""/>

  <group ns="actor_$(arg index)">
    <env name="LD_PRELOAD" value="$(eval ('' if bind_shim == 'none' else bind_shim + ' ') +
        optenv('LD_PRELOAD', ''))"/>
    <node if="$(eval sim == 'mujoco')" name="sim" pkg="e2dc" type="sim_node"
          output="$(arg output)" respawn="true" respawn_delay="1">
      <rosparam if="$(eval task_config != '')" command="load" file="$(arg task_config)"/>
      <rosparam command="load" file="$(find e2dc)/config/ros.yaml"/>
      <rosparam if="$(eval overrides != '')" command="load" file="$(arg overrides)"/>
      <param name="sim_mode" value="$(arg mode)"/>
      <param name="seed" value="$(eval int(seed) * 1000 + int(index))"/>
      <param if="$(eval record != '')" name="record" value="$(arg record)"/>
    </node>
    <node if="$(eval sim == 'python')" name="sim" pkg="e2dc" type="cartpole_sim.py"
          output="$(arg output)" respawn="true" respawn_delay="1">
      <rosparam command="load" file="$(find e2dc)/config/ros.yaml"/>
      <rosparam if="$(eval overrides != '')" command="load" file="$(arg overrides)"/>
      <param name="sim_mode" value="$(arg mode)"/>
      <param name="seed" value="$(eval int(seed) * 1000 + int(index))"/>
    </node>
    <node name="agent" pkg="e2dc" type="agent_node" output="$(arg output)" respawn="true" respawn_delay="1">
      <rosparam command="load" file="$(find e2dc)/config/variants/$(arg variant).yaml"/>
      <rosparam if="$(eval task_config != '')" command="load" file="$(arg task_config)"/>
      <rosparam command="load" file="$(find e2dc)/config/ros.yaml"/>
      <rosparam if="$(eval overrides != '')" command="load" file="$(arg overrides)"/>
      <param if="$(eval obs_dim != '')" name="obs_dim" value="$(arg obs_dim)"/>
      <param if="$(eval act_dim != '')" name="act_dim" value="$(arg act_dim)"/>
      <param name="seed" value="$(arg seed)"/>
      <param name="actor_index" value="$(arg index)"/>
      <param name="agent_mode" value="$(arg agent_mode)"/>
      <param name="checkpoint" value="$(arg checkpoint)"/>
      <param name="key_file" value="$(arg key_file)"/>
      <param if="$(eval selection != '')" name="selection" value="$(arg selection)"/>
      <param if="$(eval selection != '' and agent_mode == 'eval')" name="eval_candidates"
             value="true"/>
      <param if="$(eval risk_level != '')" name="risk_level" value="$(arg risk_level)"/>
      <param name="throttle" value="$(eval agent_mode == 'train' and mode == 'lockstep')"/>
    </node>
  </group>
</launch>
