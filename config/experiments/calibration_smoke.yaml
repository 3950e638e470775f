# A tiny calibration for tests and a quick end-to-end check of `run_experiments calibrate`: two
# factors of sensitivity_smoke, 2 Optuna trials of sim3's Hybrid trial for box1 at error 0, the best
# validated at error -2 and in the mirrored sim3 (2 more trials). Its "region" means nothing.
name: calibration_smoke
suite: thesis
factors_from: sensitivity_smoke
search: {sim: [sim3], arch: [hybrid], goal: [box1], error_index: [0]}
validate:
  other_error: {only: {sim: [sim3], arch: [hybrid], goal: [box1], error_index: [-2]}}
  mirrored: {only: {sim: [sim3], arch: [hybrid], goal: [box1], error_index: [0]}, worlds: {sim3: sim3_mirror}}
trials: 2
parallel: 2
top: 1
seed: 31
objective: {findings: ["sim3 failures, Hybrid"]}
