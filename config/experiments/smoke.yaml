# A few short trials for tests and a quick end-to-end check: one per SC architecture in
# sim1_central, the user re-aimed every 2 s, error 0, towards box1 (3 trials).
name: smoke
experiments:
  - sim: smoke
    input: sim_periodic
    sc_profile: not_attracted
    goals: [box1]
    errors: [0]
    worlds:
      sim1_central: [sc, direct, hybrid]
