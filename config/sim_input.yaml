# Simulated user (thesis 3.2, eq. 3.1-3.6; scripts/sim_input). The user aims from the gripper at the chosen goal's
# position in the table plane (ground truth from the world YAML, not the detector), adds the error i*epsilon and
# commands the base speed along it, no z component. One user/cmd_vel per ur/gripper_pose tick, stamped with the tick
# (lockstep). Input rates of the thesis, for the record: sim_once was published at 10 Hz (200 commands in 20 s) and
# sim_tick at 60 Hz (1200 commands). Here every tick carries the held or re-aimed command, which is the same command
# sequence at the 60 Hz control tick.
# Generated from hybrid_sa.protocol.param_schema.SCHEMAS['sim_input'] by `make params`: edit the schema (each key's
# type, default, range, unit and meaning), not this file.
world: sim1_central           # config/worlds/<world>.yaml, where the goal positions come from
goal: box0                    # goal id the user reaches for
error_index: 0                # i of eq. 3.4; positive turns the command counter-clockwise (+y side)
mode: sim_once                # sim_once | sim_tick | sim_periodic: when the user re-aims
epsilon_deg: 7.0              # [deg] epsilon of eq. 3.4 (thesis: 7 deg; eq. 3.3 bounds 2*epsilon)
speed: 0.1                    # [m/s] base speed v_o of eq. 3.5-3.6; the thesis gives no value: 0.1 m/s covers the
                              #   ~0.56 m from the start to a cube in ~6 s of the 20 s limit
period: 2.0                   # [s] sim time; sim_periodic: re-aim every period (sim3/sim4: 2 s, thesis 3.5)
switch_to: ""                 # a goal id: halfway to `goal` (half its planar distance at the first tick) the user
                              #   re-aims at this goal and keeps to it (issue 18); empty: no switch
z_control: false              # true: the user also controls z, aiming at the grasp target in 3D (eq. 3.6Z, thesis
                              #   3.6.2's users; hybrid_sa.inputs.sim_input); false: no z component (chapter 3's
                              #   sims)
pick_offset: 0.05             # [m] z_control: target = top face centre raised by this (as trial_supervisor's
                              #   pick_offset)
start_stamp: 0.0              # [s] sim time; ticks before it are not answered (the launch's trial; the next
                              #   trials of a launch come through ~start, hybrid_sa/StartTrial)
