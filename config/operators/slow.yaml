# A slow, cautious operator (hybrid_sa.inputs.sim_operator; units and ranges: param_schema.OPERATOR_PROFILE).
description: cautious and slow to react, small arm movements, keeps far from obstacles
reaction_delay_s: 0.45
prediction: 0.6
perception_error_m: 0.01
aim_error_deg: 7.0
aim_period_s: 3.0
gain_deg_per_m: 900.0
max_deflection_deg: 25.0
arm_frequency_hz: 1.0
arm_damping: 0.9
max_arm_speed_deg_s: 60.0
tremor_deg: 1.0
tremor_hz: 7.0
fine_radius_m: 0.10
clearance_m: 0.12
satisfied_radius_m: 0.025
dwell_s: 1.0
give_up_s: 120.0
