# Parameters of the smoke graph's test fixtures (smoke_graph.py): a sim-time tick source and a velocity relay.
tick_rate: 60.0        # Hz of sim time, the control tick (docs/architecture.md)
real_time_factor: 1.0  # sim seconds per wall second
max_speed: 0.5         # m/s; faster or non-finite commands are replaced by zero
input_frames: [base_link, world, ""]  # accepted frames of user/cmd_vel
input_timeout: 0.25    # s sim; free-run: a user/cmd_vel further than this from the tick is missing (zero)
