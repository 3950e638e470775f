# Keyboard teleop (scripts/keyboard_teleop): a terminal's keys -> user/cmd_vel (base_link) and user/pick. Run it in
# a terminal of its own (rosrun hybrid_sa keyboard_teleop) or from sim.launch input:=keyboard (output="screen": it
# reads the launching terminal). Directions are those of a user standing behind the robot: up/w away from the robot
# (+x), left/a to its left (+y).
# Generated from hybrid_sa.protocol.param_schema.SCHEMAS['keyboard_teleop'] by `make params`: edit the schema (each
# key's type, default, range, unit and meaning), not this file.
speed: 0.15                   # [m/s] per axis (as the MYO's v_o; a diagonal is speed*sqrt(2) in the plane)
hold_time: 0.0                # [s] 0: a key latches its axis until the opposite key steps it back (+v -> 0 -> -v)
                              #   or stop; > 0: an axis returns to 0 this many seconds after its key was last
                              #   pressed (hold the key)
keys:                         # key names per action: letters, space, enter, up, down, left, right, page_up,
                              #   page_down, ...
  "+x": [w, up]               # away from the robot
  "-x": [s, down]             # towards the robot
  "+y": [a, left]             # to the robot's left
  "-y": [d, right]            # to the robot's right
  "+z": [r, page_up]          # up
  "-z": [f, page_down]        # down
  pick: [p, enter]            # user/pick (std_msgs/Empty): the user's "pick"/"done" (trial supervisor, SC)
  stop: [space, x]            # all axes to zero
  quit: [q]                   # shuts the node down (Ctrl-C works too)
tick_rate: 60.0               # [Hz] free-run (lockstep false) publishing rate; in lockstep one per
                              #   ur/gripper_pose
max_speed: 0.5                # [m/s] a command above it (a misconfigured speed) is replaced by zero
