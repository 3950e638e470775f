# A square (side in metres, centre in header.frame_id) the CA marks free before inflation (a goal).
Header header
geometry_msgs/Point center
float64 side
