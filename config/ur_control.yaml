# Simulated UR10 + gripper + RGB-D camera (scripts/ur_control; hybrid_sa.sim). Thesis 3.1.
# Generated from hybrid_sa.protocol.param_schema.SCHEMAS['ur_control'] by `make params`: edit the schema (each key's
# type, default, range, unit and meaning), not this file.
world: sim1_central           # config/worlds/<world>.yaml, or a path to a .yaml
gui: false                    # PyBullet GUI window instead of DIRECT
tick_rate: 60.0               # [Hz] control tick: one ur/gripper_pose, one ur/cmd_vel per tick (thesis: 60 Hz)
substeps: 4                   # physics steps per tick (4: 240 Hz)
start_time: 1.0               # [s] sim time of the first /clock (ROS treats time 0 as "unset")
lockstep_timeout: 1.0         # [s] wall time; lockstep: no ur/cmd_vel for the tick within this -> zero command
                              #   (counted, logged)
wait_for_trial: false         # true (sim.launch): each tick also waits (up to lockstep_timeout) for the trial
                              #   supervisor's verdict on trial/tick; the tick that ends the trial is the last one:
                              #   no step, no tick, no /clock until ~reset (the next trial) or shutdown
stale_command: 0.25           # [s] sim time; free-run: a command older than this is replaced by zero
max_speed: 0.5                # [m/s] commands faster than this (or NaN/inf) are replaced by zero
obstacles: blocking           # blocking: the world's obstacles stop the arm (real physics); ghost: the robot
                              #   passes through them and every overlap of a robot link with one is still published
                              #   on ur/contacts (thesis 3.5; docs/architecture.md "Two protocols"). Goal cubes and
                              #   the table are physical in both modes
start_z: 0.0                  # [m] 0, or 0.04..0.80: grasp-centre height at each trial's start, replacing the z
                              #   of the world's robot.gripper_start (0: keep it). Thesis protocol: 0.04, finger
                              #   tips 2 cm above the table ("just above the table", 3.1)
wait_for: []                  # latched topics that must publish once before the control ticks start: every node's
                              #   readiness (sim.launch: /goals, /octomap/projected_map, and /ca/costmap, /sc/belief
                              #   when CA, SC run). After a ~reset to another world they must publish again (same
                              #   world: no wait)
wait_timeout: 60.0            # [s] wall time; not all of them by then: the trial did not run (trial/not_run, this
                              #   node exits 1; hybrid_sa.protocol.readiness: sim time stands still meanwhile)
camera:                       # the RGB-D camera
  start_frames: 1             # frames rendered and published (latched) with the gripper parked
  rate: 0.0                   # [Hz] sim time; frames during the trial (0: none; one costs ~0.15 s wall)
  map_ack: ""                 # lockstep, map:=live: the tick after a frame waits for its map's acknowledgement on
                              #   this topic (std_msgs/Header; sim.launch: /ca/map_taken when a CA runs), so the CA
                              #   has the map before any tick may use it however long the insertion takes
                              #   (live_map.MapAcks); empty: no wait
  map_timeout: 30.0           # [s] wall time the tick after a frame waits for its map_ack at most; then the tick
                              #   goes on (the map is late: ca's max_map_age)
arm:                          # the UR10 and its gripper
  damping: 0.05               # lambda_max of the damped least squares near singularities
  singular_threshold: 0.05    # sigma_min below which damping sets in
  position_gain: 10.0         # [1/s] pull onto the integrated Cartesian reference
  orientation_gain: 10.0      # [1/s] pull back to pointing down
  max_reference_error: 0.02   # [m] the reference stays this close to a blocked gripper
  joint_speed_fraction: 0.5   # fraction of the URDF joint speed limits (UR10: 2.16/2.16/3.15/3.2/3.2/3.2 rad/s)
  finger_force: 15.0          # [N] force of fingers b and c (finger a: twice, it faces both)
  finger_speed: 0.1           # [m/s] finger closing speed
  finger_friction: 1.0        # lateral friction of the fingers
objects:                      # the goal cubes
  cube_mass: 0.1              # [kg] mass of a goal cube
  cube_friction: 0.8          # lateral friction of a cube
pick:                         # the autonomous pick of a sc/pick request
  speed: 0.1                  # [m/s] autonomous approach, descent and lift
  gain: 4.0                   # [1/s] proportional approach to each waypoint
  tolerance: 0.003            # [m] waypoint reached
  lift: 0.1                   # [m] lift after closing (success: the cube rose at least lift - 2 cm)
  close_time: 1.0             # [s] sim time of the fingers closing
  phase_timeout: 8.0          # [s] sim time; a phase that does not reach its waypoint fails the pick
