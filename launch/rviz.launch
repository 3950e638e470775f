<!-- rviz with config/hybrid_sa.rviz and the visualization node that feeds it (goals by p(g),
     velocity arrows, gripper trail). Included by sim.launch (rviz:=true) and inspect.launch.
     robot_description: the simulator sets it in live runs; inspect.launch sets it for bags. -->
<launch>
  <arg name="v_out" default="/blend/cmd_vel" doc="the final command of the architecture (sim.launch: its ur_input)"/>
  <arg name="config" default="$(find hybrid_sa)/config/hybrid_sa.rviz"/>
  <arg name="rviz_args" default="" doc="extra rviz arguments"/>
  <node pkg="hybrid_sa" type="visualization" name="visualization">
    <rosparam file="$(find hybrid_sa)/config/visualization.yaml" command="load"/>
    <remap from="ur/cmd_vel" to="$(arg v_out)"/>
  </node>
  <node pkg="rviz" type="rviz" name="rviz" args="-d $(arg config) $(arg rviz_args)"/>
</launch>
