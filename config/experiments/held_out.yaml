# Suite `held_out` (issue 29): hybrid_goal on worlds it met only after its design froze (274a7d1; see
# hybrid_sa.control.goal_aware's docstring). held00-held11 are passage worlds of the same rule and ranges as
# gen00-gen23, drawn with a seed chosen before any trial ran on them (29, the issue's number):
#   rosrun hybrid_sa make_passage_worlds --seed 29 --count 12 --prefix held
# Physical protocol (obstacles block, the CA passes z through), the passages suite's user (re-aimed
# every 2 s, not attracted), beside the two hybrids it is compared with. Both goals, errors -2..2: 10
# trials per (world, architecture). python3 -m hybrid_sa.campaigns.passages_report reports it (its held-out tables).
name: held_out
goals: [box0, box1]
errors: [-2, -1, 0, 1, 2]
experiments:
  - sim: held_out
    input: sim_periodic
    sc_profile: not_attracted
    worlds:
      held00: [direct, hybrid, hybrid_goal]
      held01: [direct, hybrid, hybrid_goal]
      held02: [direct, hybrid, hybrid_goal]
      held03: [direct, hybrid, hybrid_goal]
      held04: [direct, hybrid, hybrid_goal]
      held05: [direct, hybrid, hybrid_goal]
      held06: [direct, hybrid, hybrid_goal]
      held07: [direct, hybrid, hybrid_goal]
      held08: [direct, hybrid, hybrid_goal]
      held09: [direct, hybrid, hybrid_goal]
      held10: [direct, hybrid, hybrid_goal]
      held11: [direct, hybrid, hybrid_goal]
