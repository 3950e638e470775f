# Sensitivity of chapter 3's findings to the values the thesis does not give (the "unstated" list of
# thesis_findings.yaml): each point draws every value below at random (seeded) and runs the thesis
# suite's 160 trials of sim1-sim4 (the ablations left out) through the real node graph.
# Ranges: plausible values around ours, each kept inside what its role needs (m_far < m_close as
# thesis 2.2 requires; the CA's gripper radius leaves sim3/sim4's 0.20 m passages passable).
# Sized for about an hour on the 2-core machine with --jobs 2 (8 points x 160 trials at ~2.8 s a
# trial; docs/sweeps.md):
#   make experiments ARGS="sweep sensitivity --jobs 2"
name: sensitivity
suite: thesis
only: {sim: [sim1, sim2, sim3, sim4]}
sampling: random
samples: 8
seed: 16
parameters:
  sim_input/speed: {uniform: [0.07, 0.14]}                   # user's base speed v_o [m/s] (ours 0.1)
  sc/profiles/not_attracted/m_far: {uniform: [1.0, 4.0]}     # SC gain far from the target (ours 2)
  sc/profiles/not_attracted/m_close: {uniform: [4.0, 12.0]}  # SC gain near the target (ours 8)
  sc/robot_cost_multiplier: {log_uniform: [20.0, 80.0]}      # assistance = -grad Q / this (ours 40)
  ca/u_scale: {log_uniform: [3000.0, 30000.0]}               # eq. 2.28's weight of the user's trajectory (ours 1e4)
  ca/inscribed_radius: {uniform: [0.06, 0.08]}               # [m] gripper radius in the plane (ours 0.07)
  ca/t_max: {uniform: [0.6, 1.5]}                            # [s] CA look-ahead (ours 1)
  blend/k: {uniform: [5.0, 20.0]}                            # slope of eq. 2.30's sigmoid (ours 10)
  blend/alpha_thresh: {uniform: [0.5, 1.1]}                  # [rad] full intervention (ours 0.785)
  blend/h: {uniform: [0.3, 0.7]}                             # w_ca = 0.5 at h * alpha_thresh (ours 0.5)
