# IMU replay (scripts/imu_replay): plays a CSV recording (format: src/hybrid_sa/inputs/imu_recording.py)
# on myo/imu and myo/gesture, as a MYO driver would, timed in ROS time (sim time in the graph).
file: myo_demo        # a path, or a name under config/recordings/ (.csv optional)
rate: 1.0             # playback speed: 2.0 plays twice as fast
start_delay: 1.0      # s of ROS time after the clock starts before the first sample
loop: false           # true: play again and again
loop_pause: 1.0       # s between two plays when looping
frame_id: myo         # header.frame_id of the Imu messages
