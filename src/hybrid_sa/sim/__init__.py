"""PyBullet simulation of thesis 3.1 (ROS-free): world building, UR10 + gripper control, RGB-D camera, tags."""
