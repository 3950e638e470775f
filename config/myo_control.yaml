# MYO control node (thesis 3.3, eq. 3.7-3.11): orientation of the armband -> user/cmd_vel. Inputs: myo/imu
# (sensor_msgs/Imu, only .orientation is used) and myo/gesture (std_msgs/String, the pose name as ros_myo's
# myo_raw/myo_gest_str publishes it: REST, FIST, WAVE_IN, WAVE_OUT, FINGERS_SPREAD, THUMB_TO_PINKY, UNKNOWN;
# DOUBLE_TAP is accepted too, THUMB_TO_PINKY is the same firmware pose, the SDK's double tap). With ros_myo: remap
# myo/imu:=/myo_raw/myo_imu and myo/gesture:=/myo_raw/myo_gest_str.
# Generated from hybrid_sa.protocol.param_schema.SCHEMAS['myo_control'] by `make params`: edit the schema (each
# key's type, default, range, unit and meaning), not this file.
threshold_deg: 15.0           # [deg] gamma_t of eq. 3.10, per angle
speed: 0.15                   # [m/s] v_o of eq. 3.10, per axis (a diagonal is v_o*sqrt(2) in the plane)
axis_map: ["-pitch", yaw, roll]  # the angle driving each of (x, y, z) of base_link (eq. 3.8-3.9): roll, pitch or
                                 #   yaw of q_arm (fixed axes x-y-z of the armband's reference frame), "-" in front
                                 #   flips the sign, "none" disables the axis. The default suits a user standing
                                 #   behind the robot, looking along +x: raising the arm (negative pitch) moves away
                                 #   from the robot, swinging it left (positive yaw) moves left (+y), rolling the
                                 #   forearm (positive roll) moves up
planar: false                 # true: no z (the first MYO experiment, 3.6.1)
start_active: true            # control is on from the first orientation; a double tap toggles it
stale_timeout: 0.5            # [s] ROS time without an IMU message -> zero command
tick_rate: 60.0               # [Hz] free-run (lockstep false) publishing rate; in lockstep one per
                              #   ur/gripper_pose
max_speed: 0.5                # [m/s] a command above it (a misconfigured speed) is replaced by zero
imu_frames: [myo, myo_raw]    # accepted frame_ids of myo/imu (the armband's reference; imu_replay sends "myo"):
                              #   another frame is another IMU, whose orientation axis_map does not describe
