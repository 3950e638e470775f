# IMU replay (scripts/imu_replay): plays a CSV recording (format: src/hybrid_sa/inputs/imu_recording.py) on myo/imu
# and myo/gesture, as a MYO driver would, timed in ROS time (sim time in the graph).
# Generated from hybrid_sa.protocol.param_schema.SCHEMAS['imu_replay'] by `make params`: edit the schema (each key's
# type, default, range, unit and meaning), not this file.
file: myo_demo                # a recording: a path, or a name under config/recordings/ (.csv optional)
rate: 1.0                     # playback speed: 2.0 plays twice as fast
start_delay: 1.0              # [s] ROS time after the clock starts before the first sample
loop: false                   # true: play again and again
loop_pause: 1.0               # [s] between two plays when looping
frame_id: myo                 # header.frame_id of the Imu messages
