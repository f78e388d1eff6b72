<!-- Train E2DC with ROS: `actors` simulator + agent pairs (namespaces actor_<i>) feeding one learner.
     roslaunch e2dc train.launch [task:=cartpole] [variant:=e2dc] [seed:=0] [actors:=1]
         [sim:=mujoco|python|external] [obs_dim:=N act_dim:=M] [task_config:=/path/task.yaml]
         [mode:=lockstep|realtime] [checkpoint:=auto|/path/learner.ckpt|'']
         [resume:=false|true|latest] [learner:=true] [first_actor:=0] [overrides:=/path/extra.yaml]
         [rviz:=true] [ros_ip:=ADDRESS] [bind_shim:=/path/libe2dc_bind_to_ros_ip.so|none]
     Checkpoints by default: $ROS_HOME/e2dc/checkpoints/<task>-<variant>-seed<seed>-<start>.ckpt
     (else ~/.ros/...), the newest checkpoint_keep runs of each kept; resume:=latest continues the
     newest. Every node respawns: a learner started again resumes this launch's newest checkpoint.
     Actors on another machine (same ROS_MASTER_URI): there run
         roslaunch e2dc train.launch learner:=false first_actor:=4 actors:=4 ...
     with the same task, variant and seed. -->
<launch>
  <arg name="task" default="cartpole"/>        <!-- config/tasks/<task>.yaml and the core task -->
  <arg name="variant" default="e2dc"/>         <!-- config/variants/<variant>.yaml -->
  <arg name="seed" default="0"/>               <!-- networks (shared); simulators use seed*1000+i -->
  <arg name="actors" default="1"/>             <!-- simulator + agent pairs started here -->
  <arg name="first_actor" default="0"/>        <!-- index of the first of them (namespaces) -->
  <!-- mujoco: sim_node (any registered task); python: cartpole_sim.py; external: none, your own
       simulator publishes on actor_<i>/observation (docs/simulators.md): give obs_dim and
       act_dim, and your task's settings with task_config (none by default) -->
  <arg name="sim" default="mujoco"/>
  <arg name="obs_dim" default=""/>             <!-- an external simulator's observation size -->
  <arg name="act_dim" default=""/>             <!-- and action size -->
  <!-- The task's settings file, loaded after the variant's: config/tasks/<task>.yaml, none for an
       external simulator; another file for a task of another package (docs/simulators.md). -->
  <arg name="task_config" default="$(eval '' if sim == 'external' else
      find('e2dc') + '/config/tasks/' + task + '.yaml')"/>
  <arg name="mode" default="lockstep"/>        <!-- simulator mode: lockstep or realtime -->
  <arg name="learner" default="true"/>         <!-- start the learner here -->
  <!-- learner checkpoint: auto = a new path per run under $ROS_HOME/e2dc/checkpoints; a path;
       or '' = none -->
  <arg name="checkpoint" default="auto"/>
  <!-- start the learner from the checkpoint (latest = true: with checkpoint auto, the newest run
       of this task, variant and seed) -->
  <arg name="resume" default="false"/>
  <arg name="overwrite" default="false"/>      <!-- replace an existing checkpoint (resume:=false) -->
  <arg name="overrides" default=""/>           <!-- a flat YAML loaded last into every node -->
  <arg name="output" default="screen"/>        <!-- node output: screen or log -->
  <!-- The stack's shared secret: weight pushes and transitions are signed with it (created, mode
       0600, when absent; copy it to every machine of a multi-machine run). auto =
       $ROS_HOME/e2dc.key, else ~/.ros/e2dc.key; '' = unauthenticated. -->
  <arg name="key_file" default="auto"/>
  <!-- Loopback unless the environment (or ros_ip) names an address: every node advertises
       127.0.0.1 and, through bind_shim, listens there only (docs/security.md, "Listening
       sockets"). -->
  <arg name="ros_ip" default="$(optenv ROS_IP 127.0.0.1)"/>
  <env name="ROS_IP" value="$(arg ros_ip)"/>
  <!-- Preloaded into every node: a socket bound to any address is bound to the node's ROS
       address instead. Found in the package's lib folder of the devel or install space; none (or
       '') = not preloaded: the nodes' XML-RPC servers then listen on every interface. -->
  <arg name="bind_shim" default="$(find e2dc)/libe2dc_bind_to_ros_ip.so"/>
  <!-- RViz showing the first actor's robot and its quantile image (launch/include/rviz.launch) -->
  <arg name="rviz" default="false"/>
  <env name="LD_PRELOAD" value="$(eval ('' if bind_shim == 'none' else bind_shim + ' ') +
      optenv('LD_PRELOAD', ''))"/>

  <!-- The learner uses every core (threads: auto) at nice 10, so the simulators and agents on
       this machine preempt it and stay responsive (make bench measures the decision latency).
       It respawns like the other nodes: started again with this launch's launch_id, it resumes
       the newest checkpoint this launch wrote; the agents keep their weights meanwhile (in
       lockstep their throttle holds them until it is back) and take its weights at once. -->
  <node if="$(arg learner)" name="learner" pkg="e2dc" type="learner_node" output="$(arg output)"
        respawn="true" respawn_delay="2" launch-prefix="nice -n 10">
    <rosparam command="load" file="$(find e2dc)/config/variants/$(arg variant).yaml"/>
    <rosparam if="$(eval task_config != '')" command="load" file="$(arg task_config)"/>
    <rosparam command="load" file="$(find e2dc)/config/ros.yaml"/>
    <rosparam if="$(eval overrides != '')" command="load" file="$(arg overrides)"/>
    <param if="$(eval obs_dim != '')" name="obs_dim" value="$(arg obs_dim)"/>
    <param if="$(eval act_dim != '')" name="act_dim" value="$(arg act_dim)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="checkpoint" value="$(arg checkpoint)"/>
    <param name="resume" value="$(eval 'true' if resume == 'latest' else resume)"/>
    <param name="launch_id" value="$(anon run)"/>
    <param name="overwrite" value="$(arg overwrite)"/>
    <param name="key_file" value="$(arg key_file)"/>
  </node>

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
    <arg name="agent_mode" value="train"/>
    <arg name="checkpoint" value=""/>
    <arg name="overrides" value="$(arg overrides)"/>
    <arg name="output" value="$(arg output)"/>
    <arg name="key_file" value="$(arg key_file)"/>
    <arg name="bind_shim" value="$(arg bind_shim)"/>
  </include>
  <include if="$(arg rviz)" file="$(find e2dc)/launch/include/rviz.launch">
    <arg name="actor" value="$(arg first_actor)"/>
    <arg name="task" value="$(arg task)"/>
  </include>
</launch>
