# Morris screening (SALib) of every value chapter 3 rests on and the thesis does not give (the
# `unstated` rows of thesis_findings.yaml), plus the start height, the success radius, the passages'
# width, the CA's look-ahead and sample counts, and the user's speed and error (issue 31). Each range
# is justified from the thesis's text or from physics (never from results): `why`.
# Not varied, with the reason: the obstacle height, cube side and table distances (read off Fig. 3.4's
# layout, not free values); the SC profile of sim3/sim4 (a per-experiment choice of the suite, not a
# node value; suite `physical` and the ablations cover it); sim1's input rate (the held command gives the
# same 60 Hz sequence at 10 Hz); the physical suite's start height (this study runs suite `thesis`).
# Each point runs one trial per (sim, architecture, world) of the thesis suite, 16 trials: box0 at error
# +2 epsilon, the protocol's largest error, turned away from the other goal (box0 is at +y): in sim3/sim4
# it aims the command at the wall beside the passage (the passages' findings), in sim1/sim2 past the
# obstacle's side; its size varies with epsilon (3.5-10.5 deg: 7-21 deg). Chosen for cost (issue 31: a
# screening of r >= 10 in 2 hours here): the thesis's 10 trials a cell (2 goals x 5 errors) would be 10 x
# this. The error turned towards the other goal, and box1, are not screened. Failures/timeouts findings
# are judged on counts scaled to that subset (hybrid_sa.campaigns.sensitivity.subset_findings): one trial a cell
# stands for the cell's ten.
# Cost: 32 factors, r = 10: 330 points x 16 trials; `run_experiments sensitivity morris --list` prints
# the estimate; `--limit N` runs the first N points, i.e. N / 33 trajectories, and the analysis uses the
# whole trajectories.
#   make experiments ARGS="sensitivity morris --jobs 2"
name: morris
method: morris
suite: thesis
only: {sim: [sim1, sim2, sim3, sim4], goal: [box0], error_index: [2]}
trajectories: 10
levels: 4
seed: 31
factors:
  # --- the simulated user and the trial ---
  v_o:
    keys: [sim_input/speed]
    uniform: [0.05, 0.15]
    why: "eq. 3.5-3.6's base speed, not given: 0.05 m/s covers the ~0.56 m to a cube in 11 s, half the 20 s limit (3.4); 0.15 m/s keeps the command inside the CA's sampled +-0.2 m/s with a margin"
  epsilon:
    keys: [sim_input/epsilon_deg]
    uniform: [3.5, 10.5]
    why: "eq. 3.4's epsilon, stated 7 deg: half to 1.5 x it; 2 epsilon stays under eq. 3.3's bound (half the angle between the goals, 3.5 x 7 deg)"
  success_r:
    keys: [trial_supervisor/success_radius]
    uniform: [0.01, 0.035]
    why: "'a certain threshold' (3.4): from 1 cm (a grasp the fingers close on) to half the 7 cm cube's side (the grasp centre still over the top face); the thesis's users got 3 cm (3.6.2)"
  pick_offset:
    keys: [trial_supervisor/pick_offset, goal_detector/pick_offset, sim_input/pick_offset]
    uniform: [0.02, 0.08]
    why: "'pick pose on top of them' (3.1): the grasp centre from 2 cm above the top face (finger tips, 2 cm below it, touching) to 8 cm (the tips 6 cm above: still a pose to descend from)"
  start_z:
    keys: [launch/start_z]
    uniform: [0.04, 0.09]
    why: "'just above the table' (3.1): finger tips (2 cm below the grasp centre) from 2 cm above the table (the workspace's floor) to the cubes' top face (7 cm)"
  passage_w:
    keys: [geometry/passage_width]
    uniform: [0.16, 0.26]
    why: "'just big enough for the gripper to pass with the collision avoidance, a precise straight path' (3.5, Fig. 3.13): from the CA's footprint at the largest inscribed radius below (2 x 0.08) to our footprint plus 6 cm a side (twice our 3 cm); wider needs no precise path"
  # --- shared control (2.1-2.2) ---
  aa_linear:
    keys: [sc/profiles/always_attracted/linear]
    log_uniform: [1.5, 3.4]
    why: "Huber slope of [18]'s reference implementation, 2.25: x 2/3 .. x 1.5; stays above the not-attracted slopes ('a lower alpha', 2.2)"
  aa_delta:
    keys: [sc/profiles/always_attracted/delta]
    uniform: [0.05, 0.10]
    why: "[18]'s 0.07 m switch distance, -2/+3 cm: within a cube's size (7 cm) of the target"
  aa_constant:
    keys: [sc/profiles/always_attracted/constant]
    uniform: [0.1, 0.3]
    why: "[18]'s 0.2: half to 1.5 x"
  na_linear:
    keys: [sc/profiles/not_attracted/linear]
    uniform: [0.75, 1.5]
    why: "'a lower alpha than the original' (2.2): half [18]'s 2.25 .. 2/3 of it (ours 1.5, the top: below every always-attracted slope)"
  na_delta:
    keys: [sc/profiles/not_attracted/delta]
    uniform: [0.07, 0.14]
    why: "ours 0.10: from [18]'s 0.07 to twice it (a lower cost reaches farther)"
  na_constant:
    keys: [sc/profiles/not_attracted/constant]
    uniform: [0.05, 0.2]
    why: "ours 0.1, lower than [18]'s 0.2 as 2.2's lower cost; up to it"
  m_far:
    keys: [sc/profiles/not_attracted/m_far]
    uniform: [1.0, 4.0]
    why: "2.2's gain far from the target: >= 1 (no less help than [18]), <= m_close's lowest (2.2: m_far < m_close)"
  m_close:
    keys: [sc/profiles/not_attracted/m_close]
    uniform: [4.0, 12.0]
    why: "2.2's gain near the target: above m_far's highest, up to 12 (at 12 / 40 the assistance near the target still stays below the user's speed)"
  cost_mult:
    keys: [sc/robot_cost_multiplier]
    log_uniform: [20.0, 80.0]
    why: "[18]'s 40: half to twice"
  apply_time:
    keys: [sc/apply_time]
    uniform: [0.05, 0.2]
    why: "T^u of eq. 2.10, [18]'s 0.1 s: half to twice (3 to 12 control ticks)"
  max_prob:
    keys: [sc/max_prob]
    uniform: [0.9, 0.999]
    why: "[18]'s cap 0.99: from 0.9 (the other goal keeps a tenth) to 0.999"
  near_dist:
    keys: [sc/near_distance]
    uniform: [0.01, 0.03]
    why: "ours 2 cm (assistance fades at the target): from 1 cm to the largest success radius above"
  # --- collision avoidance (2.3) ---
  inscribed_r:
    keys: [ca/inscribed_radius]
    uniform: [0.06, 0.08]
    why: "the gripper's 0.055 m radius (palm and fingers) plus 0.5-2.5 cm; the 1 cm grid puts a point up to 0.7 cm from its cell's centre"
  inflation_r:
    keys: [ca/inflation_radius]
    uniform: [0.10, 0.20]
    why: "graded cost out to this: from inscribed + 2 cm to about the passage half-widths plus the inscribed radius"
  cost_scaling:
    keys: [ca/cost_scaling_factor]
    log_uniform: [5.0, 20.0]
    why: "costmap_2d's default 10 /m: half to twice"
  v_range:
    keys: [ca/v_min, ca/v_max]
    values:
      - {ca/v_min: [-0.15, -0.15], ca/v_max: [0.15, 0.15]}
      - {ca/v_min: [-0.2, -0.2], ca/v_max: [0.2, 0.2]}
      - {ca/v_min: [-0.3, -0.3], ca/v_max: [0.3, 0.3]}
    why: "eq. 2.25's sampled range must cover the commands (v_o <= 0.15 m/s above): 0.15 (just), ours 0.2, 0.3"
  samples:
    keys: [ca/samples]
    values: [[11, 11], [15, 15], [21, 21], [25, 25], [31, 31]]
    why: "eq. 2.25's samples per axis, odd (v = 0, the stop, included): velocity steps of 0.04 .. 0.013 m/s at +-0.2"
  t_max:
    keys: [ca/t_max]
    uniform: [0.5, 1.5]
    why: "the look-ahead, not given: 0.5 s (5 cm at 0.1 m/s, under the inscribed radius) to 1.5 s (15 cm, the wall's thickness plus the inflation)"
  t_samples:
    keys: [ca/t_samples]
    integers: [10, 30]
    why: "points per trajectory: at most 1.5 cm apart at 0.2 m/s over 1 s with 10 (the grid's scale) .. 30"
  c_scale:
    keys: [ca/c_scale]
    log_uniform: [0.5, 2.0]
    why: "eq. 2.28's weight of the cell costs, ours 1: half to twice"
  u_scale:
    keys: [ca/u_scale]
    log_uniform: [3000.0, 30000.0]
    why: "eq. 2.28's weight of the distance to the user's path, ours 1e4: the same order of magnitude as the cell costs (0-252 per point x 20 points) against 1-10 cm gaps, a decade around ours"
  resolution:
    keys: [octomap/resolution]
    uniform: [0.01, 0.02]
    why: "the costmap's grid, the design's 1-2 cm"
  # --- blend (2.4) ---
  k:
    keys: [blend/k]
    uniform: [5.0, 20.0]
    why: "eq. 2.30's slope, ours 10: half to twice"
  alpha_thresh:
    keys: [blend/alpha_thresh]
    uniform: [0.5, 1.1]
    why: "eq. 2.30's angle of full intervention, ours 45 deg: 29-63 deg (between the MYO's 8 directions, 45 deg, +-18)"
  h:
    keys: [blend/h]
    uniform: [0.3, 0.7]
    why: "w_ca = 0.5 at h x alpha_thresh: ours 0.5, +-0.2"
  stop_angle:
    keys: [blend/stop_angle]
    uniform: [1.2, 3.1416]
    why: "alpha for a CA stop: full intervention (ours pi) down to just above the largest alpha_thresh (1.1 rad): always w_ca ~ 1"
