# Outcome of a PickRequest: success when the object really rose with the gripper.
Header header
string goal_id
bool success
string message
