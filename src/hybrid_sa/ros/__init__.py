"""rospy adapters of the ROS-free core: conversions, parameters, logging, tick synchronisation."""
