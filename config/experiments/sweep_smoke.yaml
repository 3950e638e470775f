# A two-point sweep for tests and a quick end-to-end check of `run_experiments sweep`: the smoke
# suite's Hybrid trial (sim1_central, box1, error 0) at two speeds of the simulated user (2 trials).
name: sweep_smoke
suite: smoke
only: {arch: [hybrid]}
sampling: grid
parameters:
  sim_input/speed: [0.1, 0.14]       # v_o of eq. 3.5-3.6 [m/s]: a faster user ends the trial sooner
