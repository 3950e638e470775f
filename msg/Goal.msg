# A graspable goal object (thesis 2.1): an id, its pose and the grasp targets the SC predicts over.
string id
geometry_msgs/Pose pose
geometry_msgs/Pose[] targets
float64 size
