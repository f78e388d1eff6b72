<!-- RViz with the package's configuration (config/rviz/e2dc.rviz, walker.rviz for the Box2D
     walkers): actor_<actor>'s robot from its tf frames and scene markers, the lidar rays when
     published, the camera orbiting actor_0/base (the configuration names that frame); beside it
     the quantile image of that actor's agent. Needs a display (DISPLAY). -->
<launch>
  <arg name="actor" default="0"/>
  <arg name="task" default=""/>  <!-- the Box2D walkers get a camera for their 2-D scene -->
  <arg name="config" default="$(eval find('e2dc') + '/config/rviz/' +
      ('walker' if task.startswith('bipedal_walker') else 'e2dc') + '.rviz')"/>
  <node name="rviz" pkg="rviz" type="rviz" output="log"
        args="-d $(arg config) -f world">
    <remap from="/actor_0/scene_markers" to="/actor_$(arg actor)/scene_markers"/>
    <remap from="/actor_0/scene_rays" to="/actor_$(arg actor)/scene_rays"/>
  </node>
  <node name="quantile_image" pkg="e2dc" type="quantile_image_node.py" output="log">
    <remap from="quantiles" to="/actor_$(arg actor)/quantiles"/>
  </node>
</launch>
