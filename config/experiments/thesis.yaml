# The simulated experiments of thesis chapter 3 (3.4-3.5) under the thesis's own protocol (docs/architecture.md
# "Two protocols"): obstacles do not stop the robot, every overlap counts as a collision ("results not
# affected by obstacles", 3.5); the CA is planar, v_ca's z is zero (2.3, 3.4: "it cannot move on that
# axis"); the gripper starts just above the table (3.1, Fig. 3.1) with the targets on top of the cubes
# (z 0.12: the pick pose 5 cm above the top face, pick_offset of trial_supervisor.yaml / goal_detector.yaml), so the SC has
# to raise it by 8 cm. 160 trials, plus 20 of the ablation below. Same worlds, users, SC, CA and blend
# as suite `physical`: the two suites differ only in launch_args.
# Each experiment: its input schedule (config/sim_input.yaml), the SC profile (config/sc.yaml) and,
# per world (config/worlds/), the architectures it ran; every one for each goal and error index
# (e = i * 7 deg, eq. 3.4). launch_args (suite-wide, or per experiment) are sim.launch arguments given
# to every trial; an experiment with ablation_of is reported beside that sim, not in its statistics.
# Trials run with `run_experiments thesis` (see its --help); the physical protocol: suite `physical`.
name: thesis
launch_args:                         # sim.launch arguments of every trial
  obstacles: ghost                   # the robot passes through obstacles, overlaps counted
  ca_planar: true                    # v_ca's z = 0: in direct nothing moves z, in hybrid w_sc * v_sc_z
  start_z: 0.04                      # [m] grasp centre at the start: finger tips 2 cm above the table
goals: [box0, box1]
errors: [-2, -1, 0, 1, 2]
experiments:
  - sim: sim1                        # one command aimed at the start and held (thesis: 10 Hz)
    input: sim_once
    sc_profile: always_attracted     # "always attracted": the goals pull with the last command
    worlds:
      sim1_central: [sc, direct, hybrid]
      sim1_side: [direct, hybrid]    # Fig. 3.6: the side obstacle ran without SC Only
  - sim: sim2                        # re-aimed every tick, 60 Hz, 1200 commands
    input: sim_tick
    sc_profile: not_attracted        # thesis 3.4: "always attracted" disabled
    worlds:
      sim1_central: [sc, direct, hybrid]
      sim1_side: [direct, hybrid]
  - sim: sim3                        # re-aimed every 2 s; narrow central passage
    input: sim_periodic
    sc_profile: not_attracted        # the thesis does not say; sim3/sim4 refine sim2's user
    worlds:
      sim3: [sc, direct, hybrid]
  - sim: sim4                        # re-aimed every 2 s; two narrow side passages
    input: sim_periodic
    sc_profile: not_attracted
    worlds:
      sim4: [sc, direct, hybrid]
  - sim: sim3_ca_vsc                 # ablation: Hybrid with the CA fed v_sc instead of v_in (the
    ablation_of: sim3                # sim3/sim4 trade-off of issue 14: what the CA follows decides
    input: sim_periodic              # which passage geometry the hybrid gets through)
    sc_profile: not_attracted
    launch_args: {ca_input: v_sc}
    worlds:
      sim3: [hybrid]
  - sim: sim4_ca_vsc
    ablation_of: sim4
    input: sim_periodic
    sc_profile: not_attracted
    launch_args: {ca_input: v_sc}
    worlds:
      sim4: [hybrid]
