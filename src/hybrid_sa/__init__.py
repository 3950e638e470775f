"""hybrid_sa: hybrid shared autonomy (goal prediction + assistance, collision avoidance, blend).

The modules directly under this package are ROS-free (numpy only); rospy lives in hybrid_sa.ros.
"""
