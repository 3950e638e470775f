# A steady, practised operator (the MYO study's simulated participant; hybrid_sa.inputs.sim_operator).
# Units and ranges: param_schema.OPERATOR_PROFILE. None of these values comes from the thesis (it
# reports no human model): they are ordinary human-motor figures, chosen once and not tuned.
description: practised and calm, anticipates well, small aiming error
reaction_delay_s: 0.25      # visuomotor reaction time of an attentive adult, ~0.2-0.3 s
prediction: 0.8             # anticipates most of the gripper's motion over its delay
perception_error_m: 0.005   # misjudges the gripper-goal offset by ~5 mm per axis
aim_error_deg: 5.0          # std of its aiming error
aim_period_s: 2.0           # it re-aims (a new error) every 2 s
gain_deg_per_m: 1000.0      # 1.5 cm of error per axis tilts the arm past the MYO's 15 deg threshold
max_deflection_deg: 35.0    # comfortable arm tilt
arm_frequency_hz: 2.0       # arm response
arm_damping: 0.7            # ~5 % overshoot
max_arm_speed_deg_s: 120.0
tremor_deg: 0.5             # physiological tremor: fractions of a degree at 8-12 Hz
tremor_hz: 9.0
fine_radius_m: 0.08        # within 8 cm of the goal it moves in short pulses and waits to see each
clearance_m: 0.10           # keeps the gripper centre 10 cm from an obstacle (its palm is 5.5 cm in radius)
satisfied_radius_m: 0.02    # fists when it believes the gripper within 2 cm ...
dwell_s: 0.5                # ... for half a second
give_up_s: 90.0
