# Visualization node (scripts/visualization): markers and the gripper trail for rviz (config/hybrid_sa.rviz).
# Inputs: goals, sc/belief, ur/gripper_pose, and the velocities below.
# Generated from hybrid_sa.protocol.param_schema.SCHEMAS['visualization'] by `make params`: edit the schema (each
# key's type, default, range, unit and meaning), not this file.
rate: 20.0                    # [Hz] ROS time; markers and trail at most this often (driven by ur/gripper_pose)
arrow_seconds: 2.0            # [s] an arrow ends where this long of its velocity would take the gripper (2 s: 0.1
                              #   m/s -> 20 cm)
arrow_shaft: 0.008            # [m] shaft diameter (head: twice as wide)
stale: 0.5                    # [s] a velocity older than this (relative to the pose) is not drawn
belief_size_gain: 0.5         # a goal's cube grows by this fraction at p(g) = 1 (colour shows p(g) too)
label_height: 0.04            # [m] text size of the goal labels and velocity names
frames: [world, base_link, ""]  # accepted frame_ids of goals, gripper pose and velocities (others not drawn)
goal_publishers: [goal_detector, play]  # goals drawn only from these nodes (inspect.launch's rosbag is "play")
velocities:                   # one arrow per topic: name, topic (relative names; launch files remap v_out per
                              #   architecture), color (RGB)
  - {name: v_in, topic: user/cmd_vel, color: [1.0, 1.0, 1.0]}
  - {name: v_sc, topic: sc/cmd_vel, color: [0.2, 0.8, 0.2]}
  - {name: v_ca, topic: ca/cmd_vel, color: [1.0, 0.75, 0.0]}
  - {name: v_out, topic: ur/cmd_vel, color: [0.9, 0.1, 0.6]}
trail:                        # the gripper's trail
  min_step: 0.003             # [m] between trail points
  max_points: 5000            # oldest points dropped beyond this
  jump: 0.2                   # [m] in one pose: a reset, the trail starts over
