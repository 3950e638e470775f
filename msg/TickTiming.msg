# How long the graph took to answer one control tick, as the simulator (ur_control) saw it.
Header header             # stamp: the tick (that of its ur/gripper_pose)
float64 command_latency   # [s wall] from just before ur/gripper_pose was published to the receipt of
                          # ur/cmd_vel stamped with the tick (lockstep: the command it steps with)
