<?xml version="1.0"?>
<package format="3">
  <name>hybrid_sa</name>
  <version>0.1.0</version>
  <description>
    Hybrid shared-autonomy architecture for robot teleoperation with a wearable interface:
    MaxEnt goal prediction and assistance, costmap-based collision avoidance and their blend,
    on a simulated UR10 (PyBullet), with perception from a simulated RGB-D camera.
  </description>
  <maintainer email="hybrid_sa@example.org">hybrid_sa developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <buildtool_depend condition="$ROS_PYTHON_VERSION == 3">python3-setuptools</buildtool_depend>

  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>std_srvs</depend>

  <exec_depend>message_runtime</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>message_filters</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-apriltag</exec_depend>
  <exec_depend>python3-pil</exec_depend>
  <exec_depend>rviz</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>xvfb</test_depend>
</package>
