# Calibration (Optuna TPE, seeded; hybrid_sa.calibration): is there a region of the plausible box
# (morris.yaml's factors and ranges) where every chapter-3 finding holds at once? Search on the thesis
# suite's trials at errors -2, 0, +2; validate the 3 best on trials the search never ran: errors -1, +1,
# and sim3/sim4 in their mirrored worlds. Labelled calibration: the shipped defaults stay chosen by
# text and physics. Resumable (results/calibration/optuna.db).
#   make experiments ARGS="calibrate calibration --jobs 2"
name: calibration
suite: thesis
factors_from: morris
search: {sim: [sim1, sim2, sim3, sim4], error_index: [-2, 0, 2]}
validate:
  errors_pm1: {only: {sim: [sim1, sim2, sim3, sim4], error_index: [-1, 1]}}
  mirrored: {only: {sim: [sim3, sim4]}, worlds: {sim3: sim3_mirror, sim4: sim4_mirror}}
trials: 60
parallel: 2
top: 3
seed: 31
objective: {findings: all}
