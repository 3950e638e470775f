# Collision avoidance node (thesis 2.3; scripts/ca_node). Distances in metres, velocities in m/s,
# positions in base_link (== world). Values the thesis does not give were tuned on sim1's obstacle
# (tools: hybrid_sa.avoidance with the map below) so that a user heading straight at the obstacle
# at 0.1-0.2 m/s is turned aside, a user passing clear of it is left alone, and no one stops.

# Static layer (costmap_2d's static layer semantics, hybrid_sa.costmap).
first_map_only: true          # keep the first octomap/projected_map (the thesis's static map)
lethal_threshold: 100         # occupancy >= this -> lethal (254); lower values are scaled to 0..253
track_unknown: true           # unknown (-1) -> 255, which the sampler treats as an obstacle;
                              # false: unknown counts as free space
frames: [world, base_link, ""]  # accepted frame_ids of map, ClearRegion and pose (world == base_link)
clear_margin: 0.03            # m; a ca/clear square is applied only inside the square around a held goal of
                              # half side size/sqrt(2) (an upright cube at any yaw) + this margin; the goal
                              # detector's squares (side = size + 2 of its clear_margin, tags.yaml) fit
wait_for_goals: true          # no costmap (and zero commands) until the goals (topic goals) have come and
                              # each goal's (x, y) lies in a ca/clear square: the first costmap is complete.
                              # false: the map and the squares so far suffice (a square is still applied
                              # only around a goal held from `goals`: clear_margin)

# Inflation layer (costmap_2d's formula).
inscribed_radius: 0.07        # gripper radius in the plane (0.055: palm + fingers, config/robot) plus
                              # 1.5 cm for the grid (a point is up to res/sqrt(2) from its cell centre)
inflation_radius: 0.15        # graded cost 252*exp(-k (d - inscribed)) out to this distance
cost_scaling_factor: 10.0     # k of the graded cost [1/m] (costmap_2d's default)

# Sampler (eq. 2.25-2.28).
v_min: [-0.2, -0.2]           # (v_x, v_y) range sampled; must cover the commands' speeds
v_max: [0.2, 0.2]
samples: [21, 21]             # samples per axis (odd: includes v = 0, the "stop" trajectory)
t_max: 1.0                    # s, look-ahead of each trajectory
t_samples: 20                 # time points per trajectory, t_step = t_max / t_samples
c_scale: 1.0                  # weight of the cell costs (0..252 each) in eq. 2.28
u_scale: 10000.0              # weight of the distance to the user's trajectory [1/m] in eq. 2.28
escape_inscribed: true        # on an inscribed cell, leave by the quickest safe way instead of freezing

planar: false                 # true: v_ca's z is zero, the thesis's planar CA (2.3, 3.4): in "direct" nothing
                              # then moves z, in "hybrid" only the SC's share w_sc*v_sc. false: the input's z
                              # passes through (physical protocol). docs/architecture.md "Two protocols"
max_speed: 0.5                # m/s; a faster or non-finite input is rejected: zero that tick
input_timeout: 0.25           # s; free-run: a user/cmd_vel further than this from the pose tick is missing:
                              # zero that tick (a dead input node stops the gripper within this + one tick)
frame_id: base_link           # frame of ca/cmd_vel
debug_markers: false          # publish ca/trajectories (MarkerArray: surviving, discarded and chosen)
debug_marker_stride: 4        # draw every n-th sampled trajectory (all 442 is heavy for rviz)
