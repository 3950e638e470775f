# Collision avoidance node (thesis 2.3; scripts/ca). Distances in metres, velocities in m/s, positions in base_link
# (== world). Values the thesis does not give were tuned on sim1's obstacle (tools: hybrid_sa.control.avoidance with
# the map below) so that a user heading straight at the obstacle at 0.1-0.2 m/s is turned aside, a user passing
# clear of it is left alone, and no one stops.
# Generated from hybrid_sa.protocol.param_schema.SCHEMAS['ca'] by `make params`: edit the schema (each key's type,
# default, range, unit and meaning), not this file.
# Static layer (costmap_2d's static layer semantics, hybrid_sa.control.costmap).
first_map_only: true          # keep the first octomap/projected_map (the thesis's static map)
max_map_age: 0.5              # [s] sim time; first_map_only false (map:=live): a costmap from a frame older than
                              #   this at the tick is stale: zero command (10 Hz frames: 5 missed)
map_latency: 0.1              # [s] sim time; a live map captured at t is used from the first tick at or after t +
                              #   this (both engines alike: the graph's lockstep simulator holds that tick for it)
lethal_threshold: 100         # occupancy >= this is lethal (254); lower values are scaled to 0..253
track_unknown: true           # unknown (-1) is 255, which the sampler treats as an obstacle; false: unknown
                              #   counts as free space
frames: [world, base_link, ""]  # accepted frame_ids of map, ClearRegion and pose (world == base_link)
goal_publishers: [goal_detector]  # the only nodes whose goals (and ca/clear squares) are taken (their caller id;
                                  #   relative names resolve in this node's namespace): in ROS 1 any process can
                                  #   publish
clear_margin: 0.03            # [m] a ca/clear square is applied only inside the square around a held goal of half
                              #   side size/sqrt(2) (an upright cube at any yaw) + this margin; the goal detector's
                              #   squares (side = size + 2 of its clear_margin) fit; a square never frees an
                              #   occupied region the goal's footprint does not explain
max_goal_size: 0.1            # [m] a goals message with a larger (or negative, non-finite) size is ignored: a
                              #   goal as large as an obstacle would explain it (the cubes are 0.07, config/worlds)
wait_for_goals: true          # no costmap (and zero commands) until the goals (topic goals) have come and each
                              #   goal's (x, y) lies in a ca/clear square: the first costmap is complete. false: the
                              #   map and the squares so far suffice (a square is still applied only around a goal
                              #   held from `goals`: clear_margin)
# Inflation layer (costmap_2d's formula).
inscribed_radius: 0.07        # [m] gripper radius in the plane (0.055: palm + fingers, config/robot) plus 1.5 cm
                              #   for the grid (a point is up to res/sqrt(2) from its cell centre)
inflation_radius: 0.15        # [m] graded cost 252*exp(-k (d - inscribed)) out to this distance
cost_scaling_factor: 10.0     # [1/m] k of the graded cost (costmap_2d's default)
# Sampler (eq. 2.25-2.28).
v_min: [-0.2, -0.2]           # [m/s] lower (v_x, v_y) of the sampled velocities; the range must cover the
                              #   commands' speeds
v_max: [0.2, 0.2]             # [m/s] upper (v_x, v_y) of the sampled velocities
samples: [21, 21]             # samples per axis (odd: includes v = 0, the "stop" trajectory)
t_max: 1.0                    # [s] look-ahead of each trajectory
t_samples: 20                 # time points per trajectory, t_step = t_max / t_samples
c_scale: 1.0                  # weight of the cell costs (0..252 each) in eq. 2.28
u_scale: 10000.0              # [1/m] weight of the distance to the user's trajectory in eq. 2.28
escape_inscribed: true        # on an inscribed cell, leave by the quickest safe way instead of freezing
ca_mode: planar               # planar: the thesis's CA on the 2D costmap (eq. 2.25-2.28); volumetric: 3D cost
                              #   from the OctoMap's leaves, (v_x, v_y, v_z) sampled, the arm's links checked
                              #   (hybrid_sa.control.volumetric, eq. 2.25V-2.28V; `planar` below does not apply)
volumetric:                   # ca_mode volumetric
  resolution: 0.01            # [m] 3D cost voxel (the OctoMap's resolution)
  min_z: 0.02                 # [m] z-range of the 3D map, lower end: the octomap's occupancy_min_z (the table top
                              #   below it)
  max_z: 0.5                  # [m] z-range of the 3D map, upper end: the octomap's occupancy_max_z (the parked
                              #   gripper above it)
  v_min: [-0.2, -0.2, -0.2]   # [m/s] lower (v_x, v_y, v_z) of the sampled velocities
  v_max: [0.2, 0.2, 0.2]      # [m/s] upper (v_x, v_y, v_z) of the sampled velocities
  samples: [9, 9, 9]          # samples per axis (odd: v = 0 included); 9: 729 candidates + v_in
  t_max: 1.0                  # [s] look-ahead of each trajectory (as the planar sampler)
  t_samples: 20               # time points per trajectory
  arm_check: true             # check the arm's links (spheres from robot_description) along the predicted motion
  arm_links: [forearm_link, wrist_1_link, wrist_2_link, wrist_3_link, gripper_palm]
                              # links approximated by spheres; the fingers are the gripper point's inscribed
                              #   sphere; base, shoulder and upper arm stay near the base (in the map: the camera
                              #   sees them), never over the table
  tip_link: gripper           # the URDF link of the commanded gripper frame
  arm_padding: 0.02           # [m] a sphere must keep this beyond its radius from every lethal voxel
  arm_time_stride: 2          # check the arm every n-th time point of the look-ahead
  arm_batch: 64               # candidates arm-checked at a time, in order of eq. 2.28's cost
  damping: 0.05               # lambda_max of the simulator's damped least squares (as ur_control's arm.damping)
  singular_threshold: 0.05    # sigma_min below which damping sets in (as ur_control's arm.singular_threshold)
planar: false                 # true: v_ca's z is zero, the thesis's planar CA (2.3, 3.4): in "direct" nothing
                              #   then moves z, in "hybrid" only the SC's share w_sc*v_sc. false: the input's z
                              #   passes through (physical protocol). docs/architecture.md "Two protocols"
max_speed: 0.5                # [m/s] a faster or non-finite input is rejected: zero that tick
input_timeout: 0.25           # [s] free-run: a user/cmd_vel further than this from the pose tick is missing: zero
                              #   that tick (a dead input node stops the gripper within this + one tick)
frame_id: base_link           # frame of ca/cmd_vel
goal_aware: false             # true (arch:=hybrid_goal): among the safe candidates the SC's belief chooses the
                              #   side of an obstacle by the geodesic distance to the goal the user aims at
                              #   (hybrid_sa.control.goal_aware, eq. G.1-G.6); false: the thesis's eq. 2.28 alone
belief_wait: 0.2              # [s] wall time; goal_aware, lockstep: a tick waits this long for the sc/belief of
                              #   the previous tick (published with it, on another connection), then uses the latest
belief_max_age: 0.5           # [s] goal_aware, free-run: an sc/belief older than this counts as none (no goal
                              #   term)
debug_markers: false          # publish ca/trajectories (MarkerArray: surviving, discarded and chosen)
debug_marker_stride: 4        # draw every n-th sampled trajectory (all of them is heavy for rviz)
