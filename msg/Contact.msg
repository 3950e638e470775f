# A robot link (body_a) touching another body (body_b) at position (world frame).
Header header
string body_a
string body_b
geometry_msgs/Point position
