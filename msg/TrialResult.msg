# Outcome of one trial (thesis 3.2-3.6); the experiment runner writes one trials.csv row from it.
Header header
string sim
string world
string arch
string input
string goal
int32 error_index
bool success
float64 time_s
int32 collisions
int32 direction_changes
float64 final_distance_m
string reason
