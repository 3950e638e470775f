# Suite `dynamic` (issue 33, item 4; a DRAFT: not run yet, its design open to review): the static map of the
# thesis (map:=static, 2.3.1: the costmap built once from the first cloud) against the live one (map:=live,
# config/maps/live.yaml: a frame every 6th tick, self-filtered, inserted with ray casting, the CA on the newest
# map) in the worlds whose obstacles move, appear or go (config/worlds/dyn_*.yaml; their headers give the
# geometry and timing): a block bouncing across sim3's way out of the gap at 0.05, 0.10, 0.20 m/s, a prism
# appearing on the straight path to box0 at 1.0 s, the same prism removed from it at 1.0 s.
# The passages suite's user (re-aimed every 2 s, not attracted) and physical protocol (obstacles block, the
# CA passes z through). Every SC architecture and the goal-aware hybrid; `none` has no map to compare. sc has
# no CA either: its static and live rows must be equal (the map is no input of it), a check that the live
# machinery leaves a trial alone.
# Goal box0 and error 0 only: the worlds were laid out on the straight path start -> (gap) -> box0 (the slider
# crosses it at 3.0 s, the prism sits on it), which is the error-0 user's path; at other errors (7 and 14 deg)
# the path, and when the gripper meets the obstacle, shift, and box1's path leaves the gap on the other side,
# where the slider waits. Other errors or box1 belong in a later suite, once these rows are understood. And a
# live trial takes ~2 min (in a launch of its own: a reset does not rebuild the live map): 20 live trials here.
# Two experiments that differ only in launch_args (map), so their trial ids differ in the sim column.
name: dynamic
goals: [box0]
errors: [0]
experiments:
  - sim: dyn_static                  # the thesis's map: the first cloud's obstacles, where they were at 0 s
    input: sim_periodic
    sc_profile: not_attracted
    launch_args: {map: static}
    worlds: &dynamic_worlds
      dyn_slide05: [sc, direct, hybrid, hybrid_goal]
      dyn_slide10: [sc, direct, hybrid, hybrid_goal]
      dyn_slide20: [sc, direct, hybrid, hybrid_goal]
      dyn_appear: [sc, direct, hybrid, hybrid_goal]
      dyn_removed: [sc, direct, hybrid, hybrid_goal]
  - sim: dyn_live                    # the live map: frames at 10 Hz, the CA on the newest map
    input: sim_periodic
    sc_profile: not_attracted
    launch_args: {map: live}
    worlds: *dynamic_worlds
