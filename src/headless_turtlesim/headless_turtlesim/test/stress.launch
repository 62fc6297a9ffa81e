<!-- Several turtles, simulated time as fast as possible, every turtle driven and
     its pose subscribed: used by shutdown.test. -->
<launch>
  <arg name="count" default="10"/>
  <arg name="factor" default="0.0"/>
  <arg name="snapshot" default=""/>
  <param name="/use_sim_time" value="true"/>
  <node pkg="headless_turtlesim" type="turtlesim_node" name="turtlesim">
    <param name="real_time_factor" value="$(arg factor)"/>
    <param name="snapshot_on_exit" value="$(eval snapshot != '')"/>
    <param name="snapshot_path" value="$(arg snapshot)" if="$(eval snapshot != '')"/>
    <rosparam param="random_spawn" subst_value="true">{count: $(arg count), seed: 1}</rosparam>
  </node>
  <node pkg="headless_turtlesim" type="cmd_driver.py" name="driver">
    <param name="count" value="$(arg count)"/>
    <param name="subscribe" value="true"/>
  </node>
</launch>
