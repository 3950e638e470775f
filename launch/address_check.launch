<!-- Included first by every launch file here (docs/security.md): with neither ROS_HOSTNAME nor
     ROS_IP set, the master roslaunch starts, roslaunch's own server and every node would listen on
     all interfaces (an <env> in a launch file reaches its nodes only, never the master), so the
     launch stops before anything starts (exit 1, "Invalid <arg> tag: '<launch>: neither ...'").
     The Makefile and run_sim set ROS_HOSTNAME=localhost when the user set neither. -->
<launch>
  <arg name="launch" doc="the including launch file's name, for the message"/>
  <arg name="address_checked" value="$(eval {}[launch + ': neither ROS_HOSTNAME nor ROS_IP is set: the master and rosout would listen on every interface; export ROS_HOSTNAME=localhost (this machine only) or your address on the lab network (docs/security.md)'] if not (optenv('ROS_HOSTNAME', '') or optenv('ROS_IP', '')) else 'ok')"/>
</launch>
