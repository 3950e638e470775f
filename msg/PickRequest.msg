# Autonomous grasp of goal_id at target (threshold eq. 2.24 or an explicit pick).
Header header
string goal_id
geometry_msgs/Pose target
