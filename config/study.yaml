# The human study of thesis 3.6 (run_experiments study <participant>; hybrid_sa.campaigns.study). Each part is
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
# Every finding of thesis 3.6 (3.6.1, 3.6.2 and the text of Fig. 3.19-3.28), for and against Hybrid,
# checked against the data by hybrid_sa.campaigns.study_report.check_finding. A finding selects the trials of its
# `part` (or all parts) and, with `goal`, of that goal only; then its `rule` compares `arch`'s mean of
# `measure` (arch "all": every trial of the selection):
#   lowest / highest: below / above every other architecture's mean (a tie is neither);
#   only_nonzero: the only one above zero; zero / nonzero: its mean is / is not zero;
#   every: each of its trials has a non-zero value (success: every trial reached the target);
#   most_zero: more than half of its trials have zero (success: most ended short of the target);
#   lower_than: its mean below `other`'s ("slightly faster" is this: the thesis gives no margin);
#   close: the two means within `tolerance` of the larger one ("similar", "the same timings": the
#     thesis gives no number; 0.2 decided here);
#   goal_spread_below: the spread of its per-goal means (largest minus smallest) below `other`'s
#     ("less influenced by the obstacles, similar timings between different goals");
#   intercept_below: the intercept of its least-squares line of `measure` against time (Fig. 3.28)
#     below `other`'s.
# Measures: time_s, direction_changes (of v_in), success (final distance within 3 cm), and the
# collisions split by what was touched (each trial's collisions_by): collisions (every contact, any
# link with an obstacle or a goal cube), obstacle_collisions (any link with an obstacle), cube_collisions
# (any link with a goal cube: "with the goal"), gripper_obstacle_collisions (the gripper with an
# obstacle). The thesis does not say which contacts it counts, so a finding on collisions,
# obstacle_collisions or gripper_obstacle_collisions is judged both ways too, on every contact and
# on obstacles only. A measure the trials do not have (`note` says why) is reported "not measured".
# Verdicts: reproduced / not reproduced; "holds by construction of the protocol" where the rule holds
# and the finding declares `by_construction` {outcome: holds, why} (why the protocol makes it
# inevitable); a finding the protocol makes impossible ({outcome: fails, why}) is "not reproduced"
# with that reason; data that contradict the declaration get the data's verdict and the declaration
# beside it, to be looked into; "not run" without the trials; "not measured" without the measure. Passages the findings below leave out (no comparison
# or number in them): 3.6.2 "in the No Assist case required many corrections" (part 3) and "The
# collision with the object are counted ... showing the limitation of the collision avoidance" (part 2,
# judged by the goal and obstacle findings of Fig. 3.22).
findings:
  # 3.6.1, part 1 (myo1, planar, ended by the user's decision)
  - {part: 1, figure: "3.19", measure: success, rule: most_zero, arch: all, claim: "The user ended most of his tasks before reaching the correct pose"}
  - {part: 1, figure: "3.19", measure: collisions, rule: zero, arch: none, claim: "No Assist: the user avoids the obstacle himself"}
  - {part: 1, figure: "3.19", goal: box0, measure: collisions, rule: nonzero, arch: sc, claim: "SC Only collides with the obstacle heading for box0"}
  - {part: 1, figure: "3.19", goal: box1, measure: collisions, rule: zero, arch: sc, claim: "SC Only: no collision in the other tests (box1)"}
  - {part: 1, figure: "3.19", measure: gripper_obstacle_collisions, rule: zero, arch: direct, claim: "SC to CA: the obstacle is correctly avoided",
     by_construction: {outcome: holds, why: &ca_last "SC to CA sends the CA's command only, and the CA sends only commands whose planar look-ahead keeps the gripper point off the costmap's inscribed cells (0.07 m around an obstacle; the gripper's planar radius is 0.055 m, config/ca.yaml), so its gripper cannot run into an obstacle the costmap holds"}}
  - {part: 1, figure: "3.19", measure: path_direction_changes, rule: lower_than, arch: hybrid, other: direct, claim: "SC to CA's path jumps between directions; Hybrid's is smoother",
     note: "the gripper path's direction changes are not a column of trials.csv (direction_changes counts the user's v_in)"}
  - {part: 1, figure: "3.19", measure: collisions, rule: zero, arch: hybrid, claim: "Hybrid avoids the collision"}
  - {part: 1, figure: "3.20", measure: time_s, rule: highest, arch: none, claim: "No Assist is the slowest"}
  - {part: 1, figure: "3.20", measure: time_s, rule: lowest, arch: sc, claim: "SC Only is the fastest"}
  - {part: 1, figure: "3.20", measure: collisions, rule: only_nonzero, arch: sc, claim: "SC Only is the only configuration that collides"}
  - {part: 1, figure: "3.20", measure: time_s, rule: close, arch: direct, other: hybrid, tolerance: 0.2, claim: "SC to CA and Hybrid achieve similar timings"}
  - {part: 1, figure: "3.20", measure: time_s, rule: lower_than, arch: direct, other: hybrid, claim: "SC to CA is slightly faster than Hybrid"}
  - {part: 1, figure: "3.21", measure: direction_changes, rule: lowest, arch: hybrid, claim: "Hybrid needs the fewest direction changes"}
  - {part: 1, figure: "3.21", measure: time_s, rule: close, arch: hybrid, other: none, tolerance: 0.2, claim: "Hybrid keeps a time close to No Assist's"}
  # 3.6.2, part 2 (myo2, 3D, success within 3 cm; SC Only dropped)
  - {part: 2, figure: "3.22", measure: direction_changes, rule: highest, arch: none, claim: "No Assist's paths have the most direction changes"}
  - {part: 2, figure: "3.22", measure: collisions, rule: nonzero, arch: none, claim: "No Assist sometimes collides with the object (elevation control)"}
  - {part: 2, figure: "3.22", measure: direction_changes, rule: lower_than, arch: direct, other: none, claim: "SC to CA needs far fewer direction changes than No Assist"}
  - {part: 2, figure: "3.22", measure: gripper_obstacle_collisions, rule: zero, arch: direct, claim: "SC to CA avoids the obstacle",
     by_construction: {outcome: holds, why: *ca_last}}
  - {part: 2, figure: "3.22", measure: cube_collisions, rule: highest, arch: direct, claim: "SC to CA has many collisions with the goal"}
  - {part: 2, figure: "3.22", measure: success, rule: every, arch: hybrid, claim: "Hybrid reaches the correct target"}
  - {part: 2, figure: "3.23", measure: time_s, rule: lowest, arch: hybrid, claim: "Hybrid is the fastest"}
  - {part: 2, figure: "3.24", measure: direction_changes, rule: lowest, arch: hybrid, claim: "Hybrid needs the fewest direction changes"}
  # 3.6.2, third set, part 3 (myo3: the sim4 workspace, a second user)
  - {part: 3, figure: "3.25", measure: success, rule: every, arch: hybrid, claim: "Hybrid manages to reach the target"}
  - {part: 3, figure: "3.25", measure: collisions, rule: zero, arch: hybrid, claim: "Hybrid reaches the target without collisions"}
  - {part: 3, figure: "3.25", measure: collisions, rule: lower_than, arch: hybrid, other: direct, claim: "SC to CA collides (twice), Hybrid less"}
  - {part: 3, figure: "3.26", measure: time_s, rule: close, arch: none, other: hybrid, tolerance: 0.2, claim: "No Assist and Hybrid have similar times"}
  - {part: 3, figure: "3.26", goal: box1, measure: time_s, rule: lowest, arch: direct, claim: "SC to CA is the fastest for box1"}
  - {part: 3, figure: "3.26", goal: box0, measure: time_s, rule: highest, arch: direct, claim: "SC to CA is the slowest for box0"}
  - {part: 3, figure: "3.26", measure: time_s, rule: goal_spread_below, arch: none, other: direct, claim: "No Assist is less influenced by the obstacle than SC to CA (similar times for both goals)"}
  - {part: 3, figure: "3.26", measure: time_s, rule: goal_spread_below, arch: hybrid, other: direct, claim: "Hybrid is less influenced by the obstacle than SC to CA (similar times for both goals)"}
  - {part: 3, figure: "3.27", measure: direction_changes, rule: lowest, arch: direct, claim: "SC to CA needs the fewest direction changes"}
  - {part: 3, figure: "3.27", measure: gripper_obstacle_collisions, rule: nonzero, arch: direct, claim: "SC to CA had two collisions with the obstacle",
     by_construction: {outcome: fails, why: *ca_last}}
  # Fig. 3.28, every part together
  - {part: all, figure: "3.28", measure: time_s, rule: highest, arch: none, claim: "No Assist takes the most time"}
  - {part: all, figure: "3.28", measure: direction_changes, rule: highest, arch: none, claim: "No Assist needs the most commands"}
  - {part: all, figure: "3.28", measure: direction_changes, rule: lower_than, arch: direct, other: sc, claim: "SC to CA is better than SC Only (fewer commands)"}
  - {part: all, figure: "3.28", measure: direction_changes, rule: lower_than, arch: hybrid, other: sc, claim: "Hybrid is better than SC Only (fewer commands)"}
  - {part: all, figure: "3.28", measure: time_s, rule: close, arch: direct, other: sc, tolerance: 0.2, claim: "SC to CA has the same timings as SC Only"}
  - {part: all, figure: "3.28", measure: time_s, rule: close, arch: hybrid, other: sc, tolerance: 0.2, claim: "Hybrid has the same timings as SC Only"}
  - {part: all, figure: "3.28", measure: direction_changes, rule: intercept_below, arch: hybrid, other: direct, claim: "Hybrid's regression line has the (slightly) lower intercept"}
  - {part: all, figure: "3.28", measure: time_s, rule: lower_than, arch: hybrid, other: direct, claim: "Hybrid is faster than SC to CA"}
  - {part: all, figure: "3.28", measure: direction_changes, rule: lower_than, arch: hybrid, other: direct, claim: "Hybrid needs fewer commands than SC to CA"}
