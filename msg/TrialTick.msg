# The trial supervisor's verdict on one control tick (trial_supervisor -> ur_control, trial/tick).
Header header   # stamp: the tick's (its ur/gripper_pose's)
bool ended      # true: this tick ends the trial; the simulator does not step after it (until ~reset)
