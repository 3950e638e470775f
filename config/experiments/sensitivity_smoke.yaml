# A tiny Morris screening for tests and a quick end-to-end check of `run_experiments sensitivity`
# (and for the per-trial time of the cost estimate): two factors, r = 2 trajectories, so 6 points, each
# the thesis suite's Hybrid trial in sim3 for box1 at error 0 (6 trials). The passage width exercises
# the derived worlds (hybrid_sa.campaigns.derived_worlds). Its indices say nothing: two trajectories of one trial.
#   make experiments ARGS="sensitivity sensitivity_smoke --jobs 1 --pool local"
name: sensitivity_smoke
method: morris
suite: thesis
only: {sim: [sim3], arch: [hybrid], goal: [box1], error_index: [0]}
trajectories: 2
levels: 4
seed: 31
factors:
  passage_w:
    keys: [geometry/passage_width]
    uniform: [0.16, 0.26]
    why: as morris.yaml
  t_max:
    keys: [ca/t_max]
    uniform: [0.5, 1.5]
    why: as morris.yaml
