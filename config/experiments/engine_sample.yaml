# The engines' equality sample (make engine-check, CI; hybrid_sa.campaigns.engine_check): every
# architecture, sims 1-4 under both protocols, a generated passage world, the volumetric CA and the live map
# with a moving obstacle, a few goals and error indices each. The same trials as suites thesis, physical,
# passages, volumetric and dynamic.
name: engine_sample
experiments:
  - sim: thesis_sim1                 # suite thesis: ghost obstacles, planar CA, the thesis's start height
    input: sim_once
    sc_profile: always_attracted
    launch_args: {obstacles: ghost, ca_planar: true, start_z: 0.04}
    goals: [box0]
    errors: [1]
    worlds:
      sim1_central: [sc, direct, hybrid]
  - sim: thesis_sim2
    input: sim_tick
    sc_profile: not_attracted
    launch_args: {obstacles: ghost, ca_planar: true, start_z: 0.04}
    goals: [box1]
    errors: [-1]
    worlds:
      sim1_side: [direct, hybrid]
  - sim: thesis_sim34
    input: sim_periodic
    sc_profile: not_attracted
    launch_args: {obstacles: ghost, ca_planar: true, start_z: 0.04}
    goals: [box0, box1]              # two trials per launch: the world reset between them
    errors: [2]
    worlds:
      sim3: [hybrid]
      sim4: [direct]
  - sim: physical_sim1               # suite physical: blocking obstacles, z passed through
    input: sim_once
    sc_profile: always_attracted
    goals: [box1]
    errors: [0]
    worlds:
      sim1_central: [hybrid]
  - sim: physical_sim34
    input: sim_periodic
    sc_profile: not_attracted
    goals: [box0]
    errors: [-2]
    worlds:
      sim3: [sc, direct]
      sim4: [hybrid]
  - sim: generated                   # suite passages
    input: sim_periodic
    sc_profile: not_attracted
    goals: [box1]
    errors: [1]
    worlds:
      gen05: [none, hybrid_goal]
  - sim: z_volumetric                # suite volumetric
    input: sim_periodic
    sc_profile: not_attracted
    launch_args: {user_z: true, start_z: 0.04, ca_mode: volumetric}
    goals: [box0]
    errors: [0]
    worlds:
      sim1_central: [hybrid_goal]
  - sim: dyn_live                    # suite dynamic: the live map, a block sliding across the way out of the gap
    input: sim_periodic
    sc_profile: not_attracted
    launch_args: {map: live}
    goals: [box0]
    errors: [0]
    worlds:
      dyn_slide10: [hybrid]
