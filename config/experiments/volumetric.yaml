# Planar vs volumetric CA (issue 19) with obstacles that block (every contact of a link with an obstacle
# or a cube counted) and the thesis's heights (grasp centre starting at 0.04, the targets 8 cm higher):
# the users control z (sim_input z_control, eq. 3.6Z: they aim at the grasp target in 3D, as the users of
# thesis 3.6.2), re-aimed every 2 s; direct ("SC to CA"), hybrid and hybrid_goal (the goal-aware hybrid of
# issue 18) with the thesis's planar CA (v_ca's z is zero: "it cannot move on that axis", 3.4) or the
# volumetric one (3D cost from the OctoMap,
# (v_x, v_y, v_z) sampled, the arm's links checked). Worlds: the thesis sims 1 and 3 and the
# three made for z and the arm (config/worlds/): wall_over (pass over a wall), forearm_post (an obstacle
# only the forearm meets, on the way to box1), cube_top (3.6.2's goal collisions: the cubes on pedestals).
# Each experiment: every goal and error index below. Run with `run_experiments volumetric`; a reduced run
# with --only error_index=0 (see docs/benchmarks.md, "Volumetric CA").
name: volumetric
launch_args:                         # sim.launch arguments of every trial
  user_z: true                       # the simulated user controls z (3.6.2)
  start_z: 0.04                      # [m] the thesis's start height (suite thesis): the targets are 8 cm up
goals: [box0, box1]
errors: [-2, -1, 0, 1, 2]
experiments:
  - sim: z_planar
    input: sim_periodic
    sc_profile: not_attracted
    launch_args: {ca_mode: planar, ca_planar: true}
    worlds: &worlds
      sim1_central: [direct, hybrid, hybrid_goal]
      sim3: [direct, hybrid, hybrid_goal]
      wall_over: [direct, hybrid, hybrid_goal]
      forearm_post: [direct, hybrid, hybrid_goal]
      cube_top: [direct, hybrid, hybrid_goal]
  - sim: z_volumetric
    input: sim_periodic
    sc_profile: not_attracted
    launch_args: {ca_mode: volumetric}
    worlds: *worlds
