# A tiny study for study.test: part 1 (3.6.1, myo1, planar, ended by the fist) with No Assist and
# Hybrid, box0 once each: two trials of the real graph with the simulated operator.
version: 1
participant_pattern: "^(sim-)?P[0-9]{2,3}$"
simulated_prefix: "sim-"
seed: 17
trials_per_goal: 1
operator_profiles: [steady]
min_trials_for_tests: 3
wall_timeout: 90.0
parts:
  1: {section: "3.6.1", world: myo1, archs: [none, hybrid], goals: [box0], planar: true, end_at_radius: false}
findings:
  - {part: 1, figure: "3.21", measure: direction_changes, rule: lowest, arch: hybrid, claim: "Hybrid needs the fewest direction changes"}
  - {part: all, figure: "3.28", measure: time_s, rule: highest, arch: none, claim: "No Assist takes the most time"}
