# Trial supervisor (thesis 3.4: success radius, 20 s limit; scripts/trial_supervisor).
# Generated from hybrid_sa.protocol.param_schema.SCHEMAS['trial_supervisor'] by `make params`: edit the schema (each
# key's type, default, range, unit and meaning), not this file.
world: sim1_central           # config/worlds/<world>.yaml: goal targets and collision bodies
goal: box0                    # the chosen goal of the trial
switch_to: ""                 # a goal id: the simulated user switches to it halfway (sim_input's switch_to),
                              #   success is judged on it; empty: the chosen goal
success_radius: 0.02          # [m] success when the gripper centre is this close to the goal's target
time_limit: 20.0              # [s] sim time; failure when not reached by then (thesis: 200 x 10 Hz); 0: none
# Human mode (thesis 3.6; sim.launch sets end_on_user_pick true, success_radius 0.03 and time_limit 0 for input myo
# / keyboard): the user ends the trial with user/pick (std_msgs/Empty: the MYO's fist, the teleop's pick key),
# decided at the first tick at or after it: reason "user_pick", a success only when the gripper is within
# success_radius then. One trial per launch (no trials, no hold); its files never overwrite an earlier run's
# (<trial_name>-2, -3, ...).
end_on_user_pick: false       # true: user/pick ends the trial
end_at_radius: true           # false: reaching success_radius ends nothing, only the user does (3.6.1)
pick_offset: 0.05             # [m] target = centre of the cube's top face raised by this (world.goal_target)
direction_change_deg: 30.0    # [deg] a direction change of v_in: consecutive non-zero commands more than this
                              #   apart (below the 45 deg between the MYO's eight directions)
contact_gap: 0.1              # [s] a pair's contacts closer than this in time are one collision episode
gripper_links: [gripper, finger, palm]  # link-name parts that make a contact the gripper's, else the arm's
stall_timeout: 30.0           # [s] wall time; no tick for this long after the first one: end as "stalled"
results_dir: ""               # where <trial_name>.csv (time series) and <trial_name>.json go; empty: none
trial_name: ""                # file stem; empty: <world>_<arch>_<input>_<goal>_<error_index>
# Labels copied into the TrialResult and the row of trials.csv (the launch passes them).
sim: ""                       # label
arch: ""                      # label
input: ""                     # label
error_index: 0                # label: i of eq. 3.4
trials: ""                    # several trials in one launch (the runner's --batch): "goal:error_index
                              #   goal:error_index ..."; empty: the one trial of goal/error_index
# Between the trials of a launch the supervisor uses these services.
user_node: /sim_input         # the simulated user's node: its ~hold (std_srvs/SetBool) and ~start
                              #   (hybrid_sa/StartTrial: goal, error, T)
sim_reset: /ur_control/reset  # the simulator's reset service (hybrid_sa/ResetWorld); its reply's resume is the
                              #   first tick after the reset, T
sc_reset: /sc/reset           # the SC's reset service (std_srvs/Trigger), called when it exists (architectures
                              #   with SC)
# Provenance (hybrid_sa.protocol.provenance), written into every trial's JSON and beside the bag.
provenance: ""                # a record file (run_experiments: results/<suite>/provenance/<id>.json); empty:
                              #   collect one at start
launch: ""                    # the launch and its arguments, for a record collected here (sim.launch sets it)
# Ending and recording (sim.launch sets them).
end_launch: false             # true: after the last trial, end the launch (SIGINT to its roslaunch: no "REQUIRED
                              #   process has died" banner); false: only this node ends (tests: the graph runs on)
status_file: ""               # JSON written at the end: {"ran", "problem", "trials"} (scripts/run_sim's exit
                              #   status); empty: none
bag_dir: ""                   # one bag per trial, <bag_dir>/<trial name>.bag (created where missing); empty: none
bag_topics: [tf, tf_static, joint_states, ur/gripper_pose, user/cmd_vel, sc/cmd_vel, sc/belief, ca/cmd_vel,
             ca/costmap, blend/cmd_vel, blend/weights, goals, octomap/projected_map, ur/contacts,
             camera/color/image_raw, camera/color/camera_info, user/pick, myo/imu, myo/gesture, ca/status,
             blend/status, sc/status, ur_control/status, octomap/status, goal_detector/status, sim_input/status,
             myo_control/status, keyboard_teleop/status]
                              # topics recorded into each trial's bag (+ trial/result); relative names (sim.launch
                              #   remaps myo/*)
input_frames: [world, base_link, ""]  # accepted frame_ids of ur/gripper_pose and the recorded velocities; another
                                      #   is not recorded (rate-limited warning): the metrics are in world
