# Sobol' indices (SALib; first order and total, with bootstrap intervals) for the factors that
# matter. The factors come from morris.yaml (the same ranges and justifications); `use` names them.
# The list below is a placeholder chosen before any Morris result (the values the README's sweep
# and issue 31 suspect); replace it with the factors Morris ranks first (results/morris/report.md).
# N = 64 base samples, no second order: 64 x (6 + 2) = 512 points, each the thesis suite's sim1-sim4
# trials at errors -2, 0, +2 (96): `run_experiments sensitivity sobol --list` prints the estimate.
#   make experiments ARGS="sensitivity sobol --jobs 2"
name: sobol
method: sobol
suite: thesis
only: {sim: [sim1, sim2, sim3, sim4], error_index: [-2, 0, 2]}
base_samples: 64
second_order: false
seed: 31
factors_from: morris
use: [v_o, inscribed_r, t_max, passage_w, start_z, success_r]
