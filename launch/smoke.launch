<!-- Smoke graph: proves the ROS plumbing (sim time, parameters from config/, tick-stamped relay). -->
<launch>
  <include file="$(find hybrid_sa)/launch/address_check.launch"><arg name="launch" value="smoke.launch"/></include>
  <param name="use_sim_time" value="true"/>
  <param name="lockstep" value="true"/>
  <node pkg="hybrid_sa" type="smoke_tick_source" name="smoke_tick_source" required="true">
    <rosparam file="$(find hybrid_sa)/config/smoke.yaml" command="load"/>
  </node>
  <node pkg="hybrid_sa" type="smoke_relay" name="smoke_relay" required="true">
    <rosparam file="$(find hybrid_sa)/config/smoke.yaml" command="load"/>
  </node>
</launch>
