# An erratic operator (hybrid_sa.inputs.sim_operator; units and ranges: param_schema.OPERATOR_PROFILE):
# large aiming errors re-drawn often, under-damped quick arm, visible tremor, little anticipation.
description: impatient and imprecise, overshoots, large tremor, misjudges depth
reaction_delay_s: 0.3
prediction: 0.3
perception_error_m: 0.02
aim_error_deg: 15.0
aim_period_s: 1.0
gain_deg_per_m: 1200.0
max_deflection_deg: 50.0
arm_frequency_hz: 2.5
arm_damping: 0.4
max_arm_speed_deg_s: 200.0
tremor_deg: 3.0
tremor_hz: 10.0
fine_radius_m: 0.05
clearance_m: 0.08
satisfied_radius_m: 0.03
dwell_s: 0.3
give_up_s: 90.0
