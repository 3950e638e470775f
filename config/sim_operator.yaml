# Simulated operator node (scripts/sim_operator; hybrid_sa.inputs.sim_operator): publishes myo/imu (sensor_msgs/Imu,
# orientation only) and myo/gesture (std_msgs/String) as a MYO driver would, from a model of a person watching the
# gripper (ur/gripper_pose) and the goal. sim.launch operator:=<profile>.
# Generated from hybrid_sa.protocol.param_schema.SCHEMAS['sim_operator'] by `make params`: edit the schema (each
# key's type, default, range, unit and meaning), not this file.
profile: steady               # config/operators/<profile>.yaml, or a path to a .yaml
seed: 0                       # seed of the operator's random draws (aim, misjudgement, tremor phase)
imu_rate: 50.0                # [Hz] IMU messages per second of ROS time (the MYO: 50 Hz)
frame_id: myo                 # header.frame_id of the Imu messages
world: myo1                   # config/worlds/<world>.yaml: the scene it sees (goals, obstacles)
goal: box0                    # the goal id it reaches for
planar: false                 # true: it commands no z (3.6.1)
start_double_tap: false       # true: it double-taps first (for myo_control's start_active false)
neutral_rpy_deg: [0.0, 0.0, 30.0]  # [deg] the armband's orientation at rest in its own reference frame (roll,
                                   #   pitch, yaw)
