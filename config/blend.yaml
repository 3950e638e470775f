# Blend node (thesis 2.4, eq. 2.29-2.32; scripts/blend): v_out = w_sc v_sc + w_ca v_ca.
# Generated from hybrid_sa.protocol.param_schema.SCHEMAS['blend'] by `make params`: edit the schema (each key's
# type, default, range, unit and meaning), not this file.
k: 10.0                       # [1/rad] slope of the sigmoid of eq. 2.30
alpha_thresh: 0.7854          # [rad] angle of full intervention (eq. 2.30; 0.7854: 45 deg): above it w_ca is ~1
                              #   (0.993 at k 10, h 0.5)
h: 0.5                        # w_ca = w_sc = 0.5 at alpha = h * alpha_thresh
stop_angle: 3.1416            # [rad] alpha when v_ca is zero but v_in is not: the CA stopping a moving user (no
                              #   safe trajectory, or no map yet) is full intervention (w_ca ~1); 0 would hand the
                              #   robot to the shared control exactly then (the plain eq. 2.29 reading)
max_speed: 0.5                # [m/s] a faster or non-finite input gives a zero output that tick
timeout: 0.25                 # [s] wall time: a tick (ur/gripper_pose) whose v_sc or v_ca has not come by then
                              #   (lockstep: this long after its v_in) gets a zero command; below the simulator's
                              #   lockstep_timeout, so the zero, not its own fallback, ends the tick
dead_grace: 0.03              # [s] wall time: the same while that input is known dead (missed a tick, nothing
                              #   since): the trial runs on at ~30 ticks/s with the robot stopped
user_timeout: 0.8             # [s] wall time, lockstep: a tick whose v_in has not come (the user paused, e.g.
                              #   held between two trials) waits this long before its zero and marks nothing dead;
                              #   then SC and CA get timeout (dead_grace) from v_in on. Below the simulator's
                              #   lockstep_timeout; long, so a resumed user is not cut off (determinism)
frame_id: base_link           # frame of blend/cmd_vel
input_frames: [base_link, world, ""]  # accepted frames of v_sc, v_ca and v_in (world == base_link here)
