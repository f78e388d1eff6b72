<!-- Evaluate a learner checkpoint: the deterministic policy tanh(mu) on `actors` simulators, no
     learner; or, with selection:=cvar|mean|ucb, the best of L policy samples by that rule (a
     risk-averse deployment: selection:=cvar risk_level:=0.1). Each agent logs every episode's return.
     roslaunch e2dc eval.launch checkpoint:=/path/learner.ckpt [task:=cartpole] [variant:=e2dc]
         [seed:=0] [actors:=1] [sim:=mujoco|python|external] [obs_dim:=N act_dim:=M]
         [task_config:=/path/task.yaml] [mode:=lockstep|realtime]
         [selection:=cvar] [risk_level:=0.25] [rviz:=true] [ros_ip:=ADDRESS] [bind_shim:=PATH|none]
     The agent reads <checkpoint>.weights (written beside every learner checkpoint), or the whole
     checkpoint when there is none. -->
<launch>
  <arg name="checkpoint"/>
  <arg name="task" default="cartpole"/>
  <arg name="variant" default="e2dc"/>
  <arg name="seed" default="0"/>
  <arg name="actors" default="1"/>
  <arg name="first_actor" default="0"/>
  <arg name="sim" default="mujoco"/>           <!-- mujoco, python or external (train.launch) -->
  <arg name="obs_dim" default=""/>             <!-- an external simulator's sizes -->
  <arg name="act_dim" default=""/>
  <arg name="task_config" default="$(eval '' if sim == 'external' else
      find('e2dc') + '/config/tasks/' + task + '.yaml')"/>  <!-- as train.launch's -->
  <arg name="mode" default="lockstep"/>
  <arg name="overrides" default=""/>
  <arg name="output" default="screen"/>
  <!-- The stack's shared secret: weight pushes and transitions are signed with it (created, mode
       0600, when absent; copy it to every machine of a multi-machine run). auto =
       $ROS_HOME/e2dc.key, else ~/.ros/e2dc.key; '' = unauthenticated. -->
  <arg name="key_file" default="auto"/>
  <!-- Loopback unless the environment (or ros_ip) names an address, and each node listens on
       that address only (bind_shim, as train.launch's; docs/security.md). -->
  <arg name="ros_ip" default="$(optenv ROS_IP 127.0.0.1)"/>
  <env name="ROS_IP" value="$(arg ros_ip)"/>
  <arg name="bind_shim" default="$(find e2dc)/libe2dc_bind_to_ros_ip.so"/>
  <!-- RViz showing the first actor's robot and its quantile image (launch/include/rviz.launch) -->
  <arg name="rviz" default="false"/>
  <env name="LD_PRELOAD" value="$(eval ('' if bind_shim == 'none' else bind_shim + ' ') +
      optenv('LD_PRELOAD', ''))"/>
  <arg name="selection" default=""/>   <!-- '': tanh(mu); ucb | mean | cvar: best of L samples -->
  <arg name="risk_level" default=""/>  <!-- cvar's level ('': the setting's, 0.25) -->

  <include file="$(find e2dc)/launch/include/actors.launch">
    <arg name="index" value="$(arg first_actor)"/>
    <arg name="count" value="$(arg actors)"/>
    <arg name="task" value="$(arg task)"/>
    <arg name="task_config" value="$(arg task_config)"/>
    <arg name="variant" value="$(arg variant)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="sim" value="$(arg sim)"/>
    <arg name="obs_dim" value="$(arg obs_dim)"/>
    <arg name="act_dim" value="$(arg act_dim)"/>
    <arg name="mode" value="$(arg mode)"/>
    <arg name="agent_mode" value="eval"/>
    <arg name="checkpoint" value="$(arg checkpoint)"/>
    <arg name="overrides" value="$(arg overrides)"/>
    <arg name="output" value="$(arg output)"/>
    <arg name="key_file" value="$(arg key_file)"/>
    <arg name="selection" value="$(arg selection)"/>
    <arg name="risk_level" value="$(arg risk_level)"/>
    <arg name="bind_shim" value="$(arg bind_shim)"/>
  </include>
  <include if="$(arg rviz)" file="$(find e2dc)/launch/include/rviz.launch">
    <arg name="actor" value="$(arg first_actor)"/>
    <arg name="task" value="$(arg task)"/>
  </include>
</launch>
