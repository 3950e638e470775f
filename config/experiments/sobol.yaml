# Sobol' indices (SALib; first order and total, with bootstrap intervals) for the factors that matter.
# The factors come from morris.yaml (the same ranges and justifications); `use` names them: the six that
# the Morris screening ranks first overall (docs/results/morris/report.md, "Most influential factors":
# mu* of each output scaled to its largest, averaged over every output), chosen after that screening.
# Each point runs the screening's trials (one a cell: box0 at +2 epsilon, 16 trials).
# N = 16 base samples, no second order: 16 x (6 + 2) = 128 points x 16 trials; `run_experiments
# sensitivity sobol --list` prints the estimate. N = 16 is SALib's smallest useful N here: the
# intervals are wide, and the report gives them.
#   make experiments ARGS="sensitivity sobol --jobs 2"
name: sobol
method: sobol
suite: thesis
only: {sim: [sim1, sim2, sim3, sim4], goal: [box0], error_index: [2]}
base_samples: 16
second_order: false
seed: 31
factors_from: morris
use: [pick_offset, v_o, cost_mult, epsilon, success_r, passage_w]
