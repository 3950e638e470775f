# The simulated experiments of thesis chapter 3 (3.4-3.5): 160 trials.
# Each experiment: its input schedule (config/sim_input.yaml), the SC profile (config/sc.yaml) and,
# per world (config/worlds/), the architectures it ran; every one for each goal and error index
# (e = i * 7 deg, eq. 3.4). Trials run with `run_experiments thesis` (see its --help).
name: thesis
goals: [box0, box1]
errors: [-2, -1, 0, 1, 2]
experiments:
  - sim: sim1                        # one command aimed at the start and held (thesis: 10 Hz)
    input: sim_once
    sc_profile: always_attracted     # "always attracted": the goals pull with the last command
    worlds:
      sim1_central: [sc, direct, hybrid]
      sim1_side: [direct, hybrid]    # Fig. 3.6: the side obstacle ran without SC Only
  - sim: sim2                        # re-aimed every tick, 60 Hz, 1200 commands
    input: sim_tick
    sc_profile: not_attracted        # thesis 3.4: "always attracted" disabled
    worlds:
      sim1_central: [sc, direct, hybrid]
      sim1_side: [direct, hybrid]
  - sim: sim3                        # re-aimed every 2 s; narrow central passage
    input: sim_periodic
    sc_profile: not_attracted        # the thesis does not say; sim3/sim4 refine sim2's user
    worlds:
      sim3: [sc, direct, hybrid]
  - sim: sim4                        # re-aimed every 2 s; two narrow side passages
    input: sim_periodic
    sc_profile: not_attracted
    worlds:
      sim4: [sc, direct, hybrid]
