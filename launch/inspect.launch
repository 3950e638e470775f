<!-- Re-watch a recorded trial in rviz: roslaunch hybrid_sa inspect.launch bag:=results/bags/X.bag
     rosbag play publishes the bag's time on /clock (use_sim_time); the visualization node redraws
     the markers and trail from the recorded topics (see sim.launch's record list). A bag that
     recorded /clock too would give two clocks (time jumping back, rviz clearing its tf buffer):
     rosbag filter in.bag out.bag "topic != '/clock'" first. -->
<launch>
  <arg name="bag" doc="path of the .bag to replay"/>
  <arg name="rate" default="1.0" doc="playback speed"/>
  <arg name="start" default="0" doc="start this many seconds into the bag"/>
  <arg name="duration" default="" doc="play only this many seconds (from start); empty: all"/>
  <arg name="loop" default="false" doc="replay again and again"/>
  <arg name="delay" default="3" doc="wall seconds before playing (rviz starts meanwhile)"/>
  <arg name="v_out" default="/blend/cmd_vel" doc="the recorded final command: /blend/cmd_vel (hybrid),
       /ca/cmd_vel (direct), /sc/cmd_vel (sc), /user/cmd_vel (none)"/>
  <arg name="config" default="$(find hybrid_sa)/config/hybrid_sa.rviz" doc="rviz configuration"/>
  <arg name="rviz_args" default="" doc="extra rviz arguments"/>
  <arg name="bag_path" value="$(eval bag if bag.startswith('/') else env('PWD') + '/' + bag)"/>
  <arg name="loop_flag" value="$(eval '-l' if loop else '')"/>
  <arg name="duration_flag" value="$(eval '-u ' + str(duration) if str(duration) else '')"/>
  <include file="$(find hybrid_sa)/launch/address_check.launch"><arg name="launch" value="inspect.launch"/></include>
  <param name="use_sim_time" value="true"/>
  <param name="robot_description" command="rosrun hybrid_sa robot_description"/>
  <node pkg="rosbag" type="play" name="play" output="screen"
        args="--clock -d $(arg delay) -r $(arg rate) -s $(arg start) $(arg loop_flag) $(arg duration_flag) $(arg bag_path)"/>
  <include file="$(find hybrid_sa)/launch/rviz.launch">
    <arg name="v_out" value="$(arg v_out)"/>
    <arg name="config" value="$(arg config)"/>
    <arg name="rviz_args" value="$(arg rviz_args)"/>
  </include>
</launch>
