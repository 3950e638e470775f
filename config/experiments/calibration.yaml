# Calibration (Optuna TPE, seeded; hybrid_sa.campaigns.calibration): is there a region of the plausible box
# (morris.yaml's factors and ranges) where every chapter-3 finding holds at once? Searched on the Morris
# screening's trials (one a cell: box0 at error +2; counts scaled to that subset), the 3 best validated on
# trials the search never ran: the other goal at the mirrored error (box1, -2), the same goal with the
# error turned inwards (box0, -2), errors -1 and +1 for both goals, and sim3/sim4's search trials in their
# mirrored worlds. Labelled calibration: the shipped defaults stay chosen by text and physics.
# Cost: 24 x 16 search trials + 3 x 102 validation trials (`--list` prints the estimate). Resumable
# (results/calibration/optuna.db).
#   make experiments ARGS="calibrate calibration --jobs 2"
name: calibration
suite: thesis
factors_from: morris
search: {sim: [sim1, sim2, sim3, sim4], goal: [box0], error_index: [2]}
validate:
  other_goal: {only: {sim: [sim1, sim2, sim3, sim4], goal: [box1], error_index: [-2]}}
  inward_error: {only: {sim: [sim1, sim2, sim3, sim4], goal: [box0], error_index: [-2]}}
  errors_pm1: {only: {sim: [sim1, sim2, sim3, sim4], error_index: [-1, 1]}}
  mirrored: {only: {sim: [sim3, sim4], goal: [box0], error_index: [2]}, worlds: {sim3: sim3_mirror, sim4: sim4_mirror}}
trials: 24
parallel: 2
top: 3
seed: 31
objective: {findings: all}
