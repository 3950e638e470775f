<!-- Smoke graph: proves the ROS plumbing (sim time, parameters from config/, tick-stamped relay). -->
<launch>
  <!-- Loopback by default (README "Security"): each node's servers bind 127.0.0.1 unless the user
       chose an address (ROS_HOSTNAME or ROS_IP); the master is the caller's (make exports localhost). -->
  <env name="ROS_HOSTNAME" value="$(eval optenv('ROS_HOSTNAME', '') or optenv('ROS_IP', '') or 'localhost')"/>
  <param name="use_sim_time" value="true"/>
  <param name="lockstep" value="true"/>
  <node pkg="hybrid_sa" type="smoke_tick_source" name="smoke_tick_source" required="true">
    <rosparam file="$(find hybrid_sa)/config/smoke.yaml" command="load"/>
  </node>
  <node pkg="hybrid_sa" type="smoke_relay" name="smoke_relay" required="true">
    <rosparam file="$(find hybrid_sa)/config/smoke.yaml" command="load"/>
  </node>
</launch>
