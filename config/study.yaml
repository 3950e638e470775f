# The human study of thesis 3.6 (run_experiments study <participant>; hybrid_sa.study). Each part is
# a block of trials in one world: every architecture, each goal trials_per_goal times. The order of
# the architectures (a balanced Latin square row) and of the goals within each architecture (shuffled)
# comes from the participant's seed and is written into the study folder before the first trial.
version: 1                   # the study folder format; a folder of another version is refused
participant_pattern: "^(sim-)?P[0-9]{2,3}$"   # P01 ... P999; sim-P01: a simulated participant
simulated_prefix: "sim-"     # these run with the simulated operator (config/operators/)
seed: 17                     # the study's seed; a participant's seed is derived from it and the id
trials_per_goal: 3           # the thesis does not say how many; its figures show a few per goal
operator_profiles: [steady, slow, erratic]   # sim-P01 steady, sim-P02 slow, sim-P03 erratic, sim-P04 steady, ...
min_trials_for_tests: 3      # trials per architecture below which no significance test is run
wall_timeout: 3600.0         # [s wall] a trial's launch is stopped after this long (a person takes its time)
parts:
  1:                         # 3.6.1: planar control, ended by the user's decision (the fist)
    section: "3.6.1"
    world: myo1
    archs: [none, sc, direct, hybrid]
    goals: [box0, box1]
    planar: true
    end_at_radius: false
  2:                         # 3.6.2: full 3D, success within 3 cm of the target (SC Only dropped)
    section: "3.6.2"
    world: myo2
    archs: [none, direct, hybrid]
    goals: [box0, box1]
    planar: false
    end_at_radius: true
  3:                         # 3.6.2, third set: the sim4 workspace, a second user
    section: "3.6.2"
    world: myo3
    archs: [none, direct, hybrid]
    goals: [box0, box1]
    planar: false
    end_at_radius: true
# The thesis's findings of 3.6, compared with the data by rule (hybrid_sa.study_report): lowest /
# highest: the architecture's mean is the lowest / highest of the part; only_nonzero: the only one
# with any; zero: none at all; lower_than: its mean below `other`'s.
findings:
  - {part: 1, figure: "3.20", measure: time_s, rule: highest, arch: none, claim: "No Assist is the slowest"}
  - {part: 1, figure: "3.20", measure: time_s, rule: lowest, arch: sc, claim: "SC Only is the fastest"}
  - {part: 1, figure: "3.20", measure: collisions, rule: only_nonzero, arch: sc, claim: "SC Only is the only configuration that collides"}
  - {part: 1, figure: "3.21", measure: direction_changes, rule: lowest, arch: hybrid, claim: "Hybrid needs the fewest direction changes"}
  - {part: 2, figure: "3.23", measure: time_s, rule: lowest, arch: hybrid, claim: "Hybrid is the fastest"}
  - {part: 2, figure: "3.24", measure: direction_changes, rule: lowest, arch: hybrid, claim: "Hybrid needs the fewest direction changes"}
  - {part: 3, figure: "3.25", measure: collisions, rule: zero, arch: hybrid, claim: "Hybrid reaches the target without collisions"}
  - {part: 3, figure: "3.25", measure: collisions, rule: lower_than, arch: hybrid, other: direct, claim: "SC to CA collides (twice), Hybrid less"}
  - {part: 3, figure: "3.27", measure: direction_changes, rule: lowest, arch: direct, claim: "SC to CA needs the fewest direction changes"}
  - {part: all, figure: "3.28", measure: time_s, rule: highest, arch: none, claim: "No Assist takes the most time"}
  - {part: all, figure: "3.28", measure: direction_changes, rule: highest, arch: none, claim: "No Assist needs the most commands"}
  - {part: all, figure: "3.28", measure: time_s, rule: lower_than, arch: hybrid, other: direct, claim: "Hybrid is faster than SC to CA"}
  - {part: all, figure: "3.28", measure: direction_changes, rule: lower_than, arch: hybrid, other: direct, claim: "Hybrid needs fewer commands than SC to CA"}
