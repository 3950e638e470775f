# Suite `passages` (issue 18): every SC architecture and the goal-aware hybrid (hybrid_goal,
# hybrid_sa.control.goal_aware) over the thesis's worlds, their mirror images (y -> -y: box0 on the right) and
# 24 seeded passage worlds (hybrid_sa.campaigns.passages, seed 18: scripts/make_passage_worlds), physical protocol
# (obstacles block, the CA passes z through) and the thesis's (the *_ghost sims). The user of sim3/sim4
# (re-aimed every 2 s, not attracted) everywhere: the one schedule that is neither held past the goal
# (sim1) nor re-aimed every tick (sim2), and the one under which the passage worlds of the thesis were run. `none` (No Assist) runs too: the
# baseline without SC or CA. Both goals, errors -2..2: 10 trials per (world, architecture).
name: passages
goals: [box0, box1]
errors: [-2, -1, 0, 1, 2]
experiments:
  - sim: thesis_worlds               # sim1 (central, side obstacle), sim3, sim4
    input: sim_periodic
    sc_profile: not_attracted
    worlds: &thesis_worlds
      sim1_central: [none, sc, direct, hybrid, hybrid_goal]
      sim1_side: [none, sc, direct, hybrid, hybrid_goal]
      sim3: [none, sc, direct, hybrid, hybrid_goal]
      sim4: [none, sc, direct, hybrid, hybrid_goal]
  - sim: mirrors                     # sim3 and sim4 reflected y -> -y
    input: sim_periodic
    sc_profile: not_attracted
    worlds: &mirrors
      sim3_mirror: [none, sc, direct, hybrid, hybrid_goal]
      sim4_mirror: [none, sc, direct, hybrid, hybrid_goal]
  - sim: generated                   # one wall, 1-2 gaps >= 0.20 m, random goals behind (seed 18)
    input: sim_periodic
    sc_profile: not_attracted
    worlds: &generated
      gen00: [none, sc, direct, hybrid, hybrid_goal]
      gen01: [none, sc, direct, hybrid, hybrid_goal]
      gen02: [none, sc, direct, hybrid, hybrid_goal]
      gen03: [none, sc, direct, hybrid, hybrid_goal]
      gen04: [none, sc, direct, hybrid, hybrid_goal]
      gen05: [none, sc, direct, hybrid, hybrid_goal]
      gen06: [none, sc, direct, hybrid, hybrid_goal]
      gen07: [none, sc, direct, hybrid, hybrid_goal]
      gen08: [none, sc, direct, hybrid, hybrid_goal]
      gen09: [none, sc, direct, hybrid, hybrid_goal]
      gen10: [none, sc, direct, hybrid, hybrid_goal]
      gen11: [none, sc, direct, hybrid, hybrid_goal]
      gen12: [none, sc, direct, hybrid, hybrid_goal]
      gen13: [none, sc, direct, hybrid, hybrid_goal]
      gen14: [none, sc, direct, hybrid, hybrid_goal]
      gen15: [none, sc, direct, hybrid, hybrid_goal]
      gen16: [none, sc, direct, hybrid, hybrid_goal]
      gen17: [none, sc, direct, hybrid, hybrid_goal]
      gen18: [none, sc, direct, hybrid, hybrid_goal]
      gen19: [none, sc, direct, hybrid, hybrid_goal]
      gen20: [none, sc, direct, hybrid, hybrid_goal]
      gen21: [none, sc, direct, hybrid, hybrid_goal]
      gen22: [none, sc, direct, hybrid, hybrid_goal]
      gen23: [none, sc, direct, hybrid, hybrid_goal]
  # The thesis's protocol (suite `thesis`): obstacles do not block, every overlap counts as a collision,
  # v_ca's z is zero, the gripper starts 8 cm below the targets. Same worlds and users;
  # hybrid_sa.campaigns.passages_report tells the two protocols apart by the _ghost suffix.
  - sim: thesis_worlds_ghost
    input: sim_periodic
    sc_profile: not_attracted
    launch_args: &thesis_protocol {obstacles: ghost, ca_planar: true, start_z: 0.04}
    worlds: *thesis_worlds
  - sim: mirrors_ghost
    input: sim_periodic
    sc_profile: not_attracted
    launch_args: *thesis_protocol
    worlds: *mirrors
  - sim: generated_ghost
    input: sim_periodic
    sc_profile: not_attracted
    launch_args: *thesis_protocol
    worlds: *generated
  - sim: switch_to_box1              # the user aims at box0 and switches to box1 halfway (sim_input.yaml
    input: sim_periodic              # switch_to); success is judged on box1. Not in the statistics: the
    sc_profile: not_attracted        # `goal` column is the first goal
    ablation_of: thesis_worlds
    goals: [box0]
    launch_args: {switch_to: box1}
    worlds:
      sim1_central: [hybrid, hybrid_goal]
      sim3: [hybrid, hybrid_goal]
      sim4: [hybrid, hybrid_goal]
  - sim: switch_to_box0
    input: sim_periodic
    sc_profile: not_attracted
    ablation_of: thesis_worlds
    goals: [box1]
    launch_args: {switch_to: box0}
    worlds:
      sim1_central: [hybrid, hybrid_goal]
      sim3: [hybrid, hybrid_goal]
      sim4: [hybrid, hybrid_goal]
